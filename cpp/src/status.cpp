#include "drumseg/status.hpp"

namespace drumseg {

const char* status_message(int status) {
    switch (status) {
        case STATUS_OK: return "success";
        case STATUS_CLOSURE_BREAKS:
            return "the closure has no root in [0, 1] on part of the erosion half (model limit, "
                   "MODEL.md section 2): NaN there, valid=False";
        case STATUS_VELOCITY_UNDEFINED:
            return "the closure has no root in [0, 1] on part of the erosion half (model limit, MODEL.md "
                   "section 2): NaN there, valid=False; the composition-dependent velocity, integrated from "
                   "x = -1 through that region, is undefined (v, R NaN)";
        case STATUS_PROFILE_LEAVES:
            return "outside the validity band the closure drives u_alpha out of [0, 1] (it would deposit a "
                   "species absent from the layer; model limit, MODEL.md section 2): NaN from there on, and "
                   "metrics that need the whole deposition half are NaN";
        case STATUS_NMAX: return "ODE step limit nmax reached";
        case STATUS_HMIN: return "ODE step size fell below hmin";
        case STATUS_ODE_FAILED: return "the ODE integration failed";
        case STATUS_SHOOTING_FAILED: return "the loading-condition root solve did not converge";
        case STATUS_QUADRATURE_FAILED: return "the bed quadrature did not reach the tolerance";
        case STATUS_VELOCITY_FAILED: return "the velocity integration failed";
        case STATUS_CONSERVATION:
            return "the loading condition (a conservation identity) is violated by more than 1000 rtol of the "
                   "trace species: the integration is not to be trusted here (extreme parameters)";
        case STATUS_INVALID_INPUT: return "parameters outside the model's ranges";
        default: return "unknown status";
    }
}

}  // namespace drumseg
