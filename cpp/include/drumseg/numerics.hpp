// Small numerically careful helpers shared by the core.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <vector>

namespace drumseg {

inline double softplus(double y) { return std::fmax(y, 0.0) + std::log1p(std::exp(-std::fabs(y))); }
inline double sigmoid(double y) {
    if (y >= 0) return 1.0 / (1.0 + std::exp(-y));
    const double e = std::exp(y);
    return e / (1.0 + e);
}
inline double logit(double u) { return std::log(u) - std::log1p(-u); }

// t = -ln(1 - x^2), the regular variable of the species ODE (MODEL.md section 3),
// with 1 - x^2 formed as (1-|x|)(1+|x|) so that x within 1e-15 of +-1 keeps its digits.
inline double t_of_x(double x) {
    const double ax = std::fabs(x);
    if (ax < 0.5) return -std::log1p(-ax * ax);
    return -std::log((1.0 - ax) * (1.0 + ax));
}
// |x| = sqrt(1 - e^{-t}) on either half.
inline double abs_x_of_t(double t) { return std::sqrt(-std::expm1(-t)); }
// q = 2x / (1-x^2) = x / (vR) (pred2), at |x| = sqrt(1 - e^{-t}) on the half `side`.
inline double q_of_t(double t, int side) {
    if (t > 700.0) return side * HUGE_VAL;
    return side * 2.0 * abs_x_of_t(t) * std::exp(t);
}
// q = 2x / (1-x^2) at x itself, 1 - x^2 formed as (1-|x|)(1+|x|).
inline double q_of_x(double x) { return 2.0 * x / ((1.0 - std::fabs(x)) * (1.0 + std::fabs(x))); }

// Index order that sorts v ascending (stable: equal values keep their order).
inline std::vector<std::size_t> argsort(const std::vector<double>& v) {
    std::vector<std::size_t> idx(v.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
    return idx;
}

}  // namespace drumseg
