// The metrics of a point (MODEL.md section 7) from the deposition half's bed integrals, and
// the checks a success must pass: written once, used by the point solver and the variance table.
#pragma once

#include "drumseg/fill.hpp"

namespace drumseg {

struct Metrics {
    double u0 = 0.0, index = 0.0, lacey = 1.0, phi_core = 0.0, phi_wall = 0.0;
    double asymmetry = 0.0, loading_residual = 0.0;
};

// index = sqrt(bed variance / (Phi (1-Phi))), the bed variance = int (phi - Phi)^2 dA / area_bed
// = 2 M2 / area_bed (the dead core, at Phi, included). NaN stays NaN.
double index_of_variance(double variance, double Phi);
double bed_variance(double M2, const Fill& fill);

// Mean composition of the circulating bed minus Phi, from the minority's integral (M1 of
// alpha for Phi <= 1/2, M1c of beta above: 1 - Phi carries the digits there).
double loading_residual(double M1, double M1c, double Phi, const Fill& fill);

// STATUS_CONSERVATION unless the loading identity (MODEL.md section 4) holds to 1000 rtol of
// the trace species' inventory min(Phi, 1-Phi): the guard against an integration or
// quadrature that went wrong without noticing (extreme stiffness, p <= -100, s ~ 1e300).
int check_loading(double loading_residual, double Phi, double rtol);

// STATUS_NOT_FINITE unless u0, index, lacey, phi_core, phi_wall are finite and in [0, 1] and
// asymmetry finite: an index within 1000 rtol above 1 (rounding of a fully segregated bed)
// is set to 1 first, and lacey = 1 - index^2 from it.
int check_metrics(Metrics& m, double rtol);

}  // namespace drumseg
