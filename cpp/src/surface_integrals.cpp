#include "drumseg/surface_integrals.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "drumseg/numerics.hpp"
#include "drumseg/species.hpp"
#include "drumseg/status.hpp"
#include "drumseg/surface.hpp"

namespace drumseg {

namespace {

// int x W(x) dx with W = atan2(x, c): (x^2 + c^2)/2 W(x) - c x / 2.
double weight_antiderivative(double x, double c) { return 0.5 * (x * x + c * c) * std::atan2(x, c) - 0.5 * c * x; }

// The outer shell of the bed, int_{t_c}^inf W e^{-t}/2 dt = int_{x_c}^1 x W dx, without the
// cancellation of H(1) - H(x_c) when x_c -> 1 (a trace species' whole inventory can sit
// there): exact at half fill, 5-point Gauss-Legendre on the thin shell otherwise.
double shell_integral(const Fill& fill, double t_c) {
    const double e = std::exp(-t_c);  // 1 - x_c^2
    if (fill.half()) return M_PI / 4 * e;
    const double x_c = abs_x_of_t(t_c);
    const double delta = e / (1.0 + x_c);  // 1 - x_c, stably
    if (delta > 0.1) return weight_antiderivative(1.0, fill.cot_beta) - weight_antiderivative(x_c, fill.cot_beta);
    static const double node[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                   0.9061798459386640};
    static const double wt[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                                 0.2369268850561891};
    double sum = 0.0;
    for (int k = 0; k < 5; ++k) {
        const double x = 1.0 - 0.5 * delta * (1.0 - node[k]);
        sum += wt[k] * x * fill.weight(x);
    }
    return 0.5 * delta * sum;
}

// What a quadrature integrates: phi, its complement 1 - phi (the minority's loading when
// alpha is the majority), or the squared deviation (phi - Phi)^2. Complements are formed
// from the minority's own small numbers, never as 1 - (something near 1).
enum Mode { PHI, PHI_COMPLEMENT, DEVIATION };

struct YIntegrand {
    double s, r, y0, sp0, E0, Phi, Phi_c;  // Phi_c = 1 - Phi, exact
    const Fill* fill;
    Mode mode = PHI;
    std::size_t nfev = 0;
};

double integrand_value(Mode mode, double phi, double phi_c, double Phi, double Phi_c) {
    if (mode == PHI) return phi;
    if (mode == PHI_COMPLEMENT) return phi_c;
    const double d = Phi <= 0.5 ? phi - Phi : Phi_c - phi_c;
    return d * d;
}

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
    const double phi = P.s * E / (1.0 + P.s * E), phi_c = 1.0 / (1.0 + P.s * E);
    const double e_t = std::exp(-P.r * v2) * (1.0 + E) / (1.0 + P.E0);
    const double h = integrand_value(P.mode, phi, phi_c, P.Phi, P.Phi_c);
    double W = M_PI / 2;
    if (!P.fill->half()) W = P.fill->weight(abs_x_of_t(P.r * v2 + std::log1p((P.E0 - E) / (1.0 + E))));
    return h * W * 0.5 * e_t * (P.r + u) * 2.0 * v;
}

struct TIntegrand {
    double s, y0, Phi, Phi_c;
    const Fill* fill;
    Mode mode = PHI;
    std::size_t nfev = 0;
};

double t_integrand(double t, void* params) {
    auto& P = *static_cast<TIntegrand*>(params);
    int it = 0;
    const double y = surface_logit(P.s, P.y0, t, &it);
    P.nfev += it;
    const double u = sigmoid(y), u_c = sigmoid(-y);
    const double den = 1.0 + (P.s - 1.0) * u;
    const double h = integrand_value(P.mode, P.s * u / den, u_c / den, P.Phi, P.Phi_c);
    return h * P.fill->weight(abs_x_of_t(t)) * 0.5 * std::exp(-t);
}

int adaptive(gsl_function* F, double a, double b, double epsabs, double epsrel, gsl_integration_workspace* ws,
             std::size_t limit, double* result) {
    double err = 0.0;
    if (!(b > a)) {
        *result = 0.0;
        return GSL_SUCCESS;
    }
    const double rel = std::max(epsrel, 1.2e-14);
    // At least PANELS panels: one GK21 panel's error estimate can be falsely small (surface
    // s = 20.7292, Phi = 0.679749: accepted after 21 nodes, 6.9e-6 off in the index at rtol 1e-8).
    constexpr int PANELS = 4;
    const double h = (b - a) / PANELS;
    int status = GSL_SUCCESS;
    *result = 0.0;
    for (int k = 0; k < PANELS; ++k) {
        const double lo = a + k * h, hi = k + 1 == PANELS ? b : a + (k + 1) * h;
        double part = 0.0;
        const int st = gsl_integration_qag(F, lo, hi, epsabs / PANELS, rel, limit, GSL_INTEG_GAUSS21, ws, &part, &err);
        // A round-off verdict whose error estimate meets the tolerance is a success.
        const bool met = st == GSL_SUCCESS ||
            (st == GSL_EROUND && err <= std::max({epsabs / PANELS, rel * std::fabs(part), 1e-13 * std::fabs(part)}));
        if (!met) status = st;
        *result += part;
    }
    return status;
}

// s >= 1 (callers swap species for s < 1). Phi_c = 1 - Phi exactly. `minority_loading`
// integrates the species that is the minority in the charge: phi if Phi <= 1/2, else 1 - phi
// (returned in M1c; the other of M1, M1c is area_circ/2 minus it).
SurfaceIntegrals integrals_rougher(double s, double y0, const Fill& fill, double Phi, double Phi_c, bool want_M1,
                                   bool want_M2, double rtol, gsl_integration_workspace* ws, std::size_t limit) {
    SurfaceIntegrals out;
    const double minority = std::min(Phi, Phi_c), half_area = fill.area_circ / 2;
    const Mode loading = Phi <= 0.5 ? PHI : PHI_COMPLEMENT;
    // Tolerances: the loading relative to the minority's inventory; the index integral
    // relative, with an absolute floor that keeps the index itself to rtol when it is tiny.
    const double abs1 = 1e-4 * rtol * minority * half_area, rel1 = 0.1 * rtol;
    const double abs2 = 0.25 * rtol * rtol * Phi * Phi_c * half_area, rel2 = 0.5 * rtol;
    double loading_integral = 0.0;
    int st = GSL_SUCCESS;
    if (s - 1.0 < 1e-3) {
        TIntegrand P{s, y0, Phi, Phi_c, &fill};
        gsl_function F{t_integrand, &P};
        P.mode = loading;
        const double t_end = t_bed_end(minority);
        if (want_M1) st |= adaptive(&F, 0.0, t_end, abs1, rel1, ws, limit, &loading_integral);
        P.mode = DEVIATION;
        if (want_M2) st |= adaptive(&F, 0.0, t_end, abs2, rel2, ws, limit, &out.M2);
        out.nfev = P.nfev;
    } else {
        const double r = 1.0 / (s - 1.0);
        int it = 0;
        const double y_wall = surface_logit(s, y0, t_bed_end(minority), &it);  // past it: nothing adds
        const double y_tail = std::log(1e-22 * std::min(1.0, Phi) / s);   // below: phi < 1e-22 Phi
        const double y_lo = std::max(y_wall, std::min(y_tail, y0));
        const double V = std::sqrt(std::max(0.0, y0 - y_lo));
        YIntegrand P{s, r, y0, softplus(y0), std::exp(y0), Phi, Phi_c, &fill};
        gsl_function F{y_integrand, &P};
        P.mode = loading;
        if (want_M1) {
            st |= adaptive(&F, 0.0, V, abs1, rel1, ws, limit, &loading_integral);
            if (loading == PHI_COMPLEMENT && y_tail > y_wall) {
                // Tail: phi = 0, 1 - phi = 1: the complement gains the outer shell.
                const double y_c = std::min(y_tail, y0);
                loading_integral += shell_integral(fill, r * (y0 - y_c) + P.sp0 - softplus(y_c));
            }
        }
        if (want_M2) {
            P.mode = DEVIATION;
            st |= adaptive(&F, 0.0, V, abs2, rel2, ws, limit, &out.M2);
            if (y_tail > y_wall) {
                // Tail: phi = 0, so M2 gains Phi^2 times the outer shell.
                const double y_c = std::min(y_tail, y0);
                out.M2 += Phi * Phi * shell_integral(fill, r * (y0 - y_c) + P.sp0 - softplus(y_c));
            }
        }
        out.nfev = P.nfev + it;
    }
    if (want_M1) {
        if (loading == PHI) out.M1 = loading_integral, out.M1c = half_area - loading_integral;
        else out.M1c = loading_integral, out.M1 = half_area - loading_integral;
    }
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
        same.M1c = (1.0 - u0) * fill.area_circ / 2;
        same.M2 = (u0 - Phi) * (u0 - Phi) * fill.area_circ / 2;
        return same;
    }
    const double Phi_c = 1.0 - Phi;  // exact for Phi >= 1/2 (Sterbenz); as given otherwise
    if (s >= 1.0) return integrals_rougher(s, y0, fill, Phi, Phi_c, want_M1, want_M2, rtol, ws, limit);
    // Species beta obeys pred8 with 1/s; (phi_b - (1-Phi))^2 = (phi_a - Phi)^2, and alpha's
    // loading integrals are beta's complements.
    SurfaceIntegrals b = integrals_rougher(1.0 / s, -y0, fill, Phi_c, Phi, want_M1, want_M2, rtol, ws, limit);
    std::swap(b.M1, b.M1c);
    return b;
}

}  // namespace drumseg
