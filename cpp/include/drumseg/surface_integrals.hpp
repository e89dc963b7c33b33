// Deposition-half integrals M1 (loading, load) and M2 (index) of the surface scene's closed
// form pred8 (surface.hpp): the quadratures of the closed-form path (paths.cpp), no ODE.
#pragma once

#include <gsl/gsl_integration.h>  // its workspace is an anonymous-struct typedef

#include <cstddef>

#include "drumseg/fill.hpp"

namespace drumseg {

// Deposition-half integrals of the pred8 profile (species.hpp defines M1, M2):
// M1 = int phi W e^{-t}/2 dt (loading), M2 = int (phi - Phi)^2 W e^{-t}/2 dt (index).
struct SurfaceIntegrals {
    double M1 = 0.0, M2 = 0.0;
    double M1c = 0.0;       // int (1 - phi) W e^{-t}/2 dt: the loading of beta, to full digits
    int status = 0;         // 0, or STATUS_QUADRATURE_FAILED
    std::size_t nfev = 0;   // integrand evaluations and Newton steps
};

// Computed without any root solve: in y = logit(u) pred8 gives t explicitly,
// t(y) = (y0 - y)/(s-1) + softplus(y0) - softplus(y), so the integrals are
// quadratures in y (adaptive Gauss-Kronrod; y = y0 - v^2 removes the sqrt(t)
// behaviour of W at x = 0), with the tail u -> 0 (phi = 0, phi - Phi = -Phi)
// integrated exactly. For |s - 1| < 1e-3 the map y -> t loses digits; there the
// quadrature runs in t with pred8 solved at each node.
// y0 = logit(u(0)). s == 1 (identical species) is exact: phi = u0 everywhere, with u0
// given exactly when known (else sigmoid(y0)).
SurfaceIntegrals surface_integrals(double s, double y0, const Fill& fill, double Phi, bool want_M1, bool want_M2,
                                   double rtol, gsl_integration_workspace* ws, std::size_t limit,
                                   double u0 = -1.0);

}  // namespace drumseg
