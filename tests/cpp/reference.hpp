// Independent reference values for the C++ unit tests: written from MODEL.md
// directly (long double, bisection, plain quadrature), sharing no code with the
// core, so that a test compares the core against something it could disagree with.
#pragma once

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include <cmath>
#include <functional>
#include <stdexcept>

namespace ref {

using ld = long double;

// ln u and ln(1-u) at u = 1/(1+e^{-y}), without overflow for any |y|.
inline ld log_u(ld y) { return y < 0 ? y - std::log1p(std::exp(y)) : -std::log1p(std::exp(-y)); }
inline ld log_1mu(ld y) { return y > 0 ? -y - std::log1p(std::exp(-y)) : -std::log1p(std::exp(y)); }
inline ld logistic(ld y) { return y >= 0 ? 1 / (1 + std::exp(-y)) : std::exp(y) / (1 + std::exp(y)); }

// pred8 (MODEL.md section 5) in y = logit(u): ln u - s ln(1-u) = ln u0 - s ln(1-u0) - (s-1) t,
// the left side increasing in y; solved by bisection to the last bit of a long double.
inline ld pred8_lhs(ld s, ld y) { return log_u(y) - s * log_1mu(y); }
inline double pred8_logit(double s, double y0, double t) {
    const ld target = pred8_lhs(s, y0) - (ld(s) - 1) * ld(t);
    ld lo = -1e12L, hi = 1e12L;
    for (int it = 0; it < 400; ++it) {
        const ld mid = 0.5L * (lo + hi);
        if (mid == lo || mid == hi) break;
        (pred8_lhs(s, mid) < target ? lo : hi) = mid;
    }
    return double(0.5L * (lo + hi));
}
inline double pred8_u(double s, double u0, double t) {
    const double y0 = double(std::log(ld(u0)) - std::log1p(-ld(u0)));
    return double(logistic(pred8_logit(s, y0, t)));
}
// phi = s u / (1 + (s-1) u) (pred8).
inline double pred8_phi(double s, double u) { return double(ld(s) * u / (1 + (ld(s) - 1) * u)); }

// x = sqrt(1 - e^{-t}) and t = -ln(1 - x^2), in long double.
inline ld x_of_t(ld t) { return std::sqrt(-std::expm1(-t)); }
inline ld t_of_x(ld x) { return -std::log1p(-x * x); }

// Adaptive Gauss-Kronrod with GSL (the test's own workspace), throwing on failure.
inline double integrate(const std::function<double(double)>& f, double a, double b, double epsabs = 1e-14,
                        double epsrel = 1e-13) {
    gsl_set_error_handler_off();
    gsl_integration_workspace* ws = gsl_integration_workspace_alloc(2000);
    gsl_function F;
    F.function = [](double x, void* p) { return (*static_cast<const std::function<double(double)>*>(p))(x); };
    F.params = const_cast<std::function<double(double)>*>(&f);
    double result = 0, err = 0;
    const int s = gsl_integration_qag(&F, a, b, epsabs, epsrel, 2000, GSL_INTEG_GAUSS61, ws, &result, &err);
    gsl_integration_workspace_free(ws);
    if (s != GSL_SUCCESS && s != GSL_EROUND) throw std::runtime_error("reference quadrature failed");
    return result;
}

// int_0^T g(t) dt as int_0^sqrt(T) g(v^2) 2v dv: the bed weight W(x(t)) behaves like
// sqrt(t) at t = 0 (x ~ sqrt(t)), smooth in v.
inline double integrate_t(const std::function<double(double)>& g, double T = 45.0, double epsabs = 1e-15,
                          double epsrel = 1e-12) {
    return integrate([&g](double v) { return g(v * v) * 2 * v; }, 0.0, std::sqrt(T), epsabs, epsrel);
}

// Fill geometry from MODEL.md section 4: f = (beta - sin beta cos beta)/pi by bisection.
inline double beta_of_fill(double f) {
    ld lo = 0, hi = 3.14159265358979323846264338327950288L;
    for (int it = 0; it < 200; ++it) {
        const ld mid = 0.5L * (lo + hi);
        if (mid == lo || mid == hi) break;
        const ld g = (mid - std::sin(mid) * std::cos(mid)) / 3.14159265358979323846264338327950288L;
        (g < f ? lo : hi) = mid;
    }
    return double(0.5L * (lo + hi));
}

}  // namespace ref
