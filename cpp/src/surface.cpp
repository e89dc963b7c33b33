#include "drumseg/surface.hpp"

#include <cmath>

#include "drumseg/numerics.hpp"

namespace drumseg {

namespace {

// Solve G(y) = y + (s-1) softplus(y) = T for s >= 1. G is convex and increasing
// (G' = 1 + (s-1) sigmoid(y) in [1, s]); Newton started right of the root
// (y = min(T, T/s) >= root, since G(y) >= y and G(y) >= s y) converges monotonically.
double solve_convex(double s, double T, int* iterations) {
    double y = std::fmin(T, T / s);
    int it = 0;
    for (; it < 100; ++it) {
        const double G = y + (s - 1.0) * softplus(y) - T;
        const double dG = 1.0 + (s - 1.0) * sigmoid(y);
        const double step = G / dG;
        y -= step;
        if (!(std::fabs(step) > 4e-16 * (1.0 + std::fabs(y)))) break;
    }
    if (iterations) *iterations += it + 1;
    return y;
}

}  // namespace

double surface_logit(double s, double y0, double t, int* iterations) {
    // pred8 in y = logit(u): ln u - s ln(1-u) = y + (s-1) softplus(y), and
    // ln C1 = G(y0), so G(y(t)) = y0 + (s-1)(softplus(y0) - t).
    if (s >= 1.0) return solve_convex(s, y0 + (s - 1.0) * (softplus(y0) - t), iterations);
    // Species beta obeys the same law with 1/s (phi_b = (u_b/s) / (1 + (1/s - 1) u_b)).
    const double sb = 1.0 / s;
    const double yb0 = -y0;
    return -solve_convex(sb, yb0 + (sb - 1.0) * (softplus(yb0) - t), iterations);
}

}  // namespace drumseg

// ---- bed integrals -------------------------------------------------------------

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include <algorithm>

#include "drumseg/status.hpp"
#include "drumseg/species.hpp"

namespace drumseg {

namespace {

// int x W(x) dx with W = atan2(x, c): (x^2 + c^2)/2 W(x) - c x / 2.
double weight_antiderivative(double x, double c) { return 0.5 * (x * x + c * c) * std::atan2(x, c) - 0.5 * c * x; }

struct YIntegrand {
    double s, r, y0, sp0, E0, Phi;
    const Fill* fill;
    bool second;  // M2 (else M1)
    std::size_t nfev = 0;
};

// Integrand in v, y = y0 - v^2 (s > 1, species with u decreasing outward):
// h(phi) W(x(t)) e^{-t}/2 |dt/dy| |dy/dv|, |dt/dy| = r + u, |dy/dv| = 2v.
double y_integrand(double v, void* params) {
    auto& P = *static_cast<YIntegrand*>(params);
    ++P.nfev;
    // With E = e^y: u = E/(1+E), phi = s E/(1 + s E) and, since e^{softplus(y)} = 1 + E,
    // e^{-t} = e^{-r v^2} (1+E)/(1+E0): two exponentials per node at half fill.
    const double v2 = v * v;
    const double E = std::exp(P.y0 - v2);
    const double u = E / (1.0 + E);
    const double phi = P.s * E / (1.0 + P.s * E);
    const double e_t = std::exp(-P.r * v2) * (1.0 + E) / (1.0 + P.E0);
    const double h = P.second ? (phi - P.Phi) * (phi - P.Phi) : phi;
    double W = M_PI / 2;
    if (!P.fill->half()) W = P.fill->weight(abs_x_of_t(P.r * v2 + std::log1p((P.E0 - E) / (1.0 + E))));
    return h * W * 0.5 * e_t * (P.r + u) * 2.0 * v;
}

struct TIntegrand {
    double s, y0, Phi;
    const Fill* fill;
    bool second;
    std::size_t nfev = 0;
};

double t_integrand(double t, void* params) {
    auto& P = *static_cast<TIntegrand*>(params);
    int it = 0;
    const double u = sigmoid(surface_logit(P.s, P.y0, t, &it));
    P.nfev += it;
    const double phi = P.s * u / (1.0 + (P.s - 1.0) * u);
    const double h = P.second ? (phi - P.Phi) * (phi - P.Phi) : phi;
    return h * P.fill->weight(abs_x_of_t(t)) * 0.5 * std::exp(-t);
}

int adaptive(gsl_function* F, double a, double b, double epsrel, gsl_integration_workspace* ws, std::size_t limit,
             double* result) {
    double err = 0.0;
    if (!(b > a)) {
        *result = 0.0;
        return GSL_SUCCESS;
    }
    const int st = gsl_integration_qag(F, a, b, 1e-300, std::max(epsrel, 1.2e-14), limit, GSL_INTEG_GAUSS31, ws,
                                       result, &err);
    // A round-off verdict whose error estimate meets the tolerance is a success.
    if (st == GSL_EROUND && err <= std::max(epsrel, 1e-13) * std::fabs(*result)) return GSL_SUCCESS;
    return st;
}

// s >= 1 (callers swap species for s < 1).
SurfaceIntegrals integrals_rougher(double s, double y0, const Fill& fill, double Phi, bool want_M1, bool want_M2,
                                   double rtol, gsl_integration_workspace* ws, std::size_t limit) {
    SurfaceIntegrals out;
    const double eps1 = 0.1 * rtol * std::min(1.0, (1.0 - Phi) / Phi);
    const double eps2 = 0.5 * rtol;
    if (s - 1.0 < 1e-3) {
        TIntegrand P{s, y0, Phi, &fill, false};
        gsl_function F{t_integrand, &P};
        int st = GSL_SUCCESS;
        if (want_M1) st |= adaptive(&F, 0.0, T_WALL, eps1, ws, limit, &out.M1);
        P.second = true;
        if (want_M2) st |= adaptive(&F, 0.0, T_WALL, eps2, ws, limit, &out.M2);
        out.nfev = P.nfev;
        out.status = st == GSL_SUCCESS ? STATUS_OK : STATUS_QUADRATURE_FAILED;
        return out;
    }
    const double r = 1.0 / (s - 1.0);
    int it = 0;
    const double y_wall = surface_logit(s, y0, T_WALL, &it);          // past T_WALL: nothing adds
    const double y_tail = std::log(1e-22 * std::min(1.0, Phi) / s);   // below: phi < 1e-22 Phi
    const double y_lo = std::max(y_wall, std::min(y_tail, y0));
    const double V = std::sqrt(std::max(0.0, y0 - y_lo));
    YIntegrand P{s, r, y0, softplus(y0), std::exp(y0), Phi, &fill, false};
    gsl_function F{y_integrand, &P};
    int st = GSL_SUCCESS;
    if (want_M1) st |= adaptive(&F, 0.0, V, eps1, ws, limit, &out.M1);
    if (want_M2) {
        P.second = true;
        st |= adaptive(&F, 0.0, V, eps2, ws, limit, &out.M2);
        if (y_tail > y_wall) {
            // Tail: phi = 0, so M2 gains Phi^2 int_{x_c}^1 x W dx (exact antiderivative).
            const double y_c = std::min(y_tail, y0);
            const double t_c = r * (y0 - y_c) + P.sp0 - softplus(y_c);
            const double x_c = abs_x_of_t(t_c), c = fill.cot_beta;
            out.M2 += Phi * Phi * (weight_antiderivative(1.0, c) - weight_antiderivative(x_c, c));
        }
    }
    out.nfev = P.nfev + it;
    out.status = st == GSL_SUCCESS ? STATUS_OK : STATUS_QUADRATURE_FAILED;
    return out;
}

}  // namespace

SurfaceIntegrals surface_integrals(double s, double y0, const Fill& fill, double Phi, bool want_M1, bool want_M2,
                                   double rtol, gsl_integration_workspace* ws, std::size_t limit, double u0) {
    if (s == 1.0) {
        if (!(u0 >= 0.0)) u0 = sigmoid(y0);
        SurfaceIntegrals same;
        same.M1 = u0 * fill.area_circ / 2;
        same.M2 = (u0 - Phi) * (u0 - Phi) * fill.area_circ / 2;
        return same;
    }
    if (s >= 1.0) return integrals_rougher(s, y0, fill, Phi, want_M1, want_M2, rtol, ws, limit);
    // Species beta obeys pred8 with 1/s; (phi_b - (1-Phi))^2 = (phi_a - Phi)^2.
    SurfaceIntegrals b = integrals_rougher(1.0 / s, -y0, fill, 1.0 - Phi, want_M1, want_M2, rtol, ws, limit);
    if (want_M1) b.M1 = fill.area_circ / 2 - b.M1;
    return b;
}

}  // namespace drumseg
