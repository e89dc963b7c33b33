// The loading condition (MODEL.md section 4) solved for u0 when the drum is not half full:
// a root solve on logit(u0) of the minority's relative excess in the circulating bed, each
// evaluation one deposition half with the bed integrals: safeguarded Newton where the half
// carries the loading's sensitivity to u0 (the explicit steppers), else bracketed Brent.
#pragma once

#include <cmath>
#include <cstddef>

#include "drumseg/closure.hpp"
#include "drumseg/fill.hpp"
#include "drumseg/paths.hpp"
#include "drumseg/status.hpp"

namespace drumseg {

// The loading condition (MODEL.md section 4) as a function of logit(u0):
// the relative excess of the minority species in the circulating bed.
struct Shooting {
    SpeciesPath* path;
    const Closure* closure;
    const Fill* fill;
    double Phi;
    std::size_t nfev = 0;
    int status = STATUS_OK;
    // The two latest evaluations: gsl_root_fsolver_set evaluates the bracket's ends again,
    // which the bracket search has just done; and the latest one is the root's residual.
    double y_last[2] = {NAN, NAN}, f_last[2] = {NAN, NAN};
    HalfResult r_last{};  // the latest evaluation's half (at y_last[0])
    double slope_last = NAN;     // df/dy0 at y_last[0] from the half's sensitivity (NaN without)
    // df/dy0 at the root: the sensitivity there (Newton), else the slope across Brent's bracket
    // (wide: not swamped by the ODE's noise).
    double bracket_slope = NAN;
    int evaluations = 0;         // deposition halves integrated
};

// Root of the loading excess on y0 = logit(u0) from logit(Phi): Newton with the half's sensitivity
// where there is one, else shoot_brent; a status (status.hpp).
int shoot_u0(Shooting& sh, double rtol, double* u0);
// Bracketed Brent solve on y0 = logit(u0), starting around logit(Phi); a status (status.hpp).
int shoot_brent(Shooting& sh, double rtol, double* u0);

// |d f / d(u0 / m)| at the root, m = min(Phi, 1-Phi): how much the relative excess of the
// minority changes per relative change of u0, from the slope across the root's bracket.
double loading_sensitivity(const Shooting& sh, double Phi);

// Below this an ODE tolerance is not met in double precision.
constexpr double MIN_ODE_RTOL = 1e-14;

}  // namespace drumseg
