// Chebyshev series on Lobatto nodes: the coefficients from values at s_j = cos(pi j / n), their
// evaluation (Clenshaw), the derivative series, and the coefficient-tail error estimate that the
// interpolants of a map's Phi axis accept a degree by (phi_interpolant.cpp, fill_interpolant.cpp).
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace drumseg {

// Chebyshev coefficients of the values f_j at the Lobatto points s_j = cos(pi j / n).
inline std::vector<double> lobatto_coefficients(const std::vector<double>& f) {
    const std::size_t n = f.size() - 1;
    // cos(pi m / n) for m = j k mod 2n, so that the argument stays small (one table, not (n+1)^2 cosines)
    std::vector<double> cosines(2 * n);
    for (std::size_t m = 0; m < 2 * n; ++m) cosines[m] = std::cos(M_PI * static_cast<double>(m) / static_cast<double>(n));
    std::vector<double> c(n + 1, 0.0);
    for (std::size_t k = 0; k <= n; ++k) {
        double sum = 0.0;
        for (std::size_t j = 0; j <= n; ++j) {
            const double w = (j == 0 || j == n) ? 0.5 : 1.0;
            sum += w * f[j] * cosines[(j * k) % (2 * n)];
        }
        c[k] = 2.0 * sum / static_cast<double>(n);
    }
    c[0] *= 0.5;
    c[n] *= 0.5;
    return c;
}

// sum_k c_k T_k(s).
inline double clenshaw(const std::vector<double>& c, double s) {
    double b1 = 0.0, b2 = 0.0;
    for (std::size_t k = c.size() - 1; k >= 1; --k) {
        const double b0 = 2.0 * s * b1 - b2 + c[k];
        b2 = b1;
        b1 = b0;
    }
    return s * b1 - b2 + c[0];
}

// The coefficients of d/ds of the series c (one fewer): c'_{k-1} = c'_{k+1} + 2 k c_k.
inline std::vector<double> chebyshev_derivative(const std::vector<double>& c) {
    const std::size_t n = c.size() - 1;
    if (n == 0) return {0.0};
    std::vector<double> d(n + 1, 0.0);  // d[n] = 0 is the start of the recurrence
    for (std::size_t k = n; k >= 1; --k) d[k - 1] = (k + 1 <= n ? d[k + 1] : 0.0) + 2.0 * static_cast<double>(k) * c[k];
    d[0] *= 0.5;
    d.pop_back();
    return d;
}

// The error estimate of a degree-n series from its coefficients' last quarter,
// E = 2 sum_{k > 3n/4} |c_k| (the interpolation error is <= 2 sum_{k > n} |c_k|, and the last
// quarter bounds that sum while the coefficients fall by 10x per quarter, i.e. faster than
// k^-5.7). `accepted`: E <= tol and the coefficients either fell by 10x from the third to the
// last quarter or were already below tol in both (the plateau of the nodes' own noise).
struct ChebyshevTail {
    double estimate = HUGE_VAL;
    bool accepted = false;
};

inline ChebyshevTail chebyshev_tail(const std::vector<double>& c, double tol) {
    const int n = static_cast<int>(c.size()) - 1;
    double third = 0.0, last = 0.0, third_max = 0.0, last_max = 0.0;
    for (int k = n / 2 + 1; k <= n; ++k) {
        const double a = std::fabs(c[k]);
        if (k <= 3 * n / 4) third += a, third_max = std::fmax(third_max, a);
        else last += a, last_max = std::fmax(last_max, a);
    }
    ChebyshevTail t;
    t.estimate = 2.0 * last;  // NaN coefficients give NaN: never accepted
    const bool decays = last_max <= 0.1 * third_max || 2.0 * (third + last) <= tol;
    t.accepted = t.estimate <= tol && decays;
    return t;
}

}  // namespace drumseg
