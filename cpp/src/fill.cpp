#include "drumseg/fill.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "drumseg/format.hpp"

namespace drumseg {

Fill make_fill(double f) {
    if (!(std::isfinite(f) && f > 0.0 && f < 1.0))
        throw std::invalid_argument("fill must be in (0, 1) (filled fraction of the drum cross-section), got " +
                                    format_number(f));
    Fill g;
    g.f = f;
    if (f == 0.5) return g;  // beta = pi/2 exactly: W = pi/2, no dead core
    // pi f = beta - sin(beta) cos(beta) = beta - sin(2 beta)/2 is increasing in beta
    // (derivative 2 sin^2 beta); Newton from the bisection-safe side, with a bracket.
    const double target = M_PI * f;
    double lo = 0.0, hi = M_PI;
    double beta = std::cbrt(1.5 * target);  // small-f asymptote: (2/3) beta^3 = pi f
    if (!(beta > lo && beta < hi)) beta = 0.5 * (lo + hi);
    if (f > 0.5) beta = M_PI - std::cbrt(1.5 * M_PI * (1.0 - f));
    for (int it = 0; it < 100; ++it) {
        const double r = beta - 0.5 * std::sin(2 * beta) - target;
        if (r > 0) hi = beta; else lo = beta;
        const double d = 2 * std::sin(beta) * std::sin(beta);
        double next = d > 0 ? beta - r / d : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (std::fabs(next - beta) <= 1e-16 * beta) { beta = next; break; }
        beta = next;
    }
    g.beta = beta;
    g.cot_beta = std::cos(beta) / std::sin(beta);
    const double s = std::sin(beta);
    g.area_bed = (beta - s * std::cos(beta)) / (s * s);  // R^2 (beta - sin cos), R = L / sin beta
    g.area_dead = f > 0.5 ? M_PI * g.cot_beta * g.cot_beta : 0.0;
    g.area_circ = g.area_bed - g.area_dead;
    return g;
}

}  // namespace drumseg
