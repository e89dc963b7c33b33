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
