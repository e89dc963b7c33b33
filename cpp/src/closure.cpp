#include "drumseg/closure.hpp"

#include <cfloat>
#include <cmath>
#include <stdexcept>
#include <string>

#include "drumseg/format.hpp"

namespace drumseg {

namespace {

// A root within rounding of [0, 1] is the boundary root (phi = 0 or 1 exactly at u = 0, 1).
bool clamp_unit(double& phi) {
    if (!(phi >= -1e-12 && phi <= 1.0 + 1e-12)) return false;
    phi = std::fmin(1.0, std::fmax(0.0, phi));
    return true;
}

void require_positive(double value, const char* name) {
    if (!(std::isfinite(value) && value > 0.0))
        throw std::invalid_argument(std::string(name) + " must be a finite number > 0, got " +
                                    format_number(value));
}

// Quantities of e16 at composition u, scaled by sigma = e^{-max(pu, 0)} so that
// m_alpha = e^{pu} cannot overflow for p up to 700 and beyond.
struct Capture {
    double sigma;    // scale factor
    double gam;      // sigma * c_a m_a u        (alpha capture)
    double gam_u;    // sigma * d(c_a m_a u)/du
    double beta_c;   // sigma * c_b              (so sigma * c_b (1-u) = beta_c (1-u))
    double P;        // sigma * (c_a m_a u + c_b (1-u))
};

Capture capture(const Mixture& m, double u) {
    const double pu = m.p * u;
    const double sigma = pu > 0 ? std::exp(-pu) : 1.0;
    const double m_scaled = pu >= 0 ? 1.0 : std::exp(pu);  // sigma * e^{pu} (no exp(0) call at p = 0)
    Capture c;
    c.sigma = sigma;
    c.gam = m.c_a * m_scaled * u;
    c.gam_u = m.c_a * m_scaled * (1.0 + pu);
    c.beta_c = m.c_b * sigma;
    c.P = c.gam + c.beta_c * (1.0 - u);
    return c;
}

}  // namespace

void validate(const Mixture& m) {
    require_positive(m.g_aa, "gamma_a[0][0] (g_aa)");
    require_positive(m.g_ab, "gamma_a[0][1] (g_ab)");
    require_positive(m.g_ba, "gamma_a[1][0] (g_ba)");
    require_positive(m.g_bb, "gamma_a[1][1] (g_bb)");
    require_positive(m.c_a, "gamma_c[0] (c_a)");
    require_positive(m.c_b, "gamma_c[1] (c_b)");
    require_positive(m.a, "a");
    if (!std::isfinite(m.p))
        throw std::invalid_argument("p must be a finite number, got " + format_number(m.p));
}

Closure::Closure(const Mixture& m) : m_(m) {
    validate(m);
    equal_amplification_ = (m.g_aa == m.g_ba) && (m.g_ab == m.g_bb);
}

ClosurePoint Closure::at(double u, double q, bool slope, bool derivative) const {
    // Past |q| ~ 1e150 the quadratic's discriminant would overflow; there x = 1 to all
    // digits and the wall limit is the answer.
    if (std::fabs(q) > 1e150) q = q > 0 ? HUGE_VAL : -HUGE_VAL;
    const Mixture& m = m_;
    const Capture c = capture(m, u);
    const double Sa = m.g_aa * u + m.g_ab * (1.0 - u);  // S_alpha
    const double Sb = m.g_bb * (1.0 - u) + m.g_ba * u;  // S_beta
    const double D = Sa - Sb;
    ClosurePoint r;

    if (identical()) {
        r.phi = u;  // exactly, not c u / (c u + c (1-u)) with its rounding
        r.dphi_du = 1.0;
        r.exists = true;
    } else if (equal_amplification_) {
        // (A) is explicit: phi = c_a m_a u / (c_a m_a u + c_b u_b).
        r.exists = true;
        if (c.P >= DBL_MIN && std::isfinite(c.P)) {
            r.phi = c.gam / c.P;
            r.dphi_du = derivative ? (c.gam_u * (1.0 - r.phi) + c.beta_c * r.phi) / c.P : NAN;
        } else {
            // Both terms underflow (p u << -700, or c_a, c_b near DBL_MIN): phi in logs,
            // phi = 1 / (1 + e^L), L = ln(c_b/c_a) - p u + ln((1-u)/u), exact at u = 0, 1.
            const double L = std::log(m.c_b) - std::log(m.c_a) - m.p * u + std::log1p(-u) - std::log(u);
            r.phi = 1.0 / (1.0 + std::exp(L));
            // dphi/du = phi (1-phi) (p + 1/(u(1-u))); at u = 0 or 1 the limit (c_b/c_a) e^{-p}
            // or its inverse, which overflows here: the slope is astronomically steep.
            r.dphi_du = !derivative ? NAN : (u > 0 && u < 1) ? r.phi * (1 - r.phi) * (m.p + 1 / (u * (1 - u))) : HUGE_VAL;
        }
    } else if (std::isinf(q)) {
        // x -> +-1: divide the quadratic below by q.
        const double A2 = D * c.sigma, A1 = c.P - D * c.sigma, A0 = -c.gam;
        const double disc = A1 * A1 - 4 * A2 * A0;
        if (!(disc >= 0)) return r;
        const double sq = std::sqrt(disc);
        // (A1 + sq = 0 only with A0 = 0, e.g. u = 0: the root phi = 0, as in the finite-q branch)
        r.phi = A1 >= 0 ? ((A1 + sq) > 0 ? -2 * A0 / (A1 + sq) : 0.0) : (-A1 + sq) / (2 * A2);
        r.exists = clamp_unit(r.phi);
        r.dphi_du = NAN;  // not needed at the wall
    } else {
        // (A) times (aQ + q), with (B) for F: a quadratic in phi (MODEL.md calls it a
        // cubic, but Q = S_b + D phi is linear and P does not involve phi):
        //   E = D X phi (1-phi) - (Y + a D phi)(gam - P phi) = A2 phi^2 + A1 phi + A0,
        //   X = a P - q sigma (scaled), Y = a S_b + q.
        const double a = m.a;
        const double X = a * c.P - q * c.sigma;
        const double Y = a * Sb + q;
        const double A2 = D * q * c.sigma;
        const double A1 = D * X + Y * c.P - a * D * c.gam;
        const double A0 = -Y * c.gam;
        const double disc = A1 * A1 - 4 * A2 * A0;
        if (!(disc >= 0)) return r;
        const double sq = std::sqrt(disc);
        // The root continuous from x = 0, where A2 = 0 and phi = -A0/A1 (A1 > 0 there),
        // written without cancellation on either sign of A1.
        double phi;
        if (A1 >= 0) phi = (A1 + sq) > 0 ? -2 * A0 / (A1 + sq) : 0.0;
        else phi = (-A1 + sq) / (2 * A2);
        if (!clamp_unit(phi)) return r;
        r.phi = phi;
        r.exists = true;
        if (derivative) {
            // dphi/du = -E_u / E_phi at fixed q (implicit differentiation of E = 0).
            const double dSa = m.g_aa - m.g_ab, dSb = m.g_ba - m.g_bb, dD = dSa - dSb;
            const double Q = Sb + D * phi, dQ = dSb + dD * phi;
            const double bracket = c.gam * (1 - phi) - c.beta_c * (1 - u) * phi;
            const double dP = c.gam_u - c.beta_c;
            const double E_u = dD * X * phi * (1 - phi) + D * a * dP * phi * (1 - phi) -
                               a * dQ * bracket - (a * Q + q) * (c.gam_u * (1 - phi) + c.beta_c * phi);
            const double E_phi = 2 * A2 * phi + A1;
            r.dphi_du = E_phi != 0 ? -E_u / E_phi : NAN;
        } else {
            r.dphi_du = NAN;
        }
    }
    if (!slope) return r;
    // (B): F = (a P - q) / (a (Q + P)), scaled by sigma; Q = phi S_a + (1-phi) S_b.
    const double Q = Sb + D * r.phi;
    if (std::isinf(q)) {
        r.F = q > 0 ? -HUGE_VAL : HUGE_VAL;
    } else {
        const double N = m.a * c.P - q * c.sigma;        // sigma (a P - q)
        const double M = (m.a * Q + q) * c.sigma;        // sigma (a Q + q)
        r.F = N / (N + M);
        r.valid = r.exists && N > 0 && M > 0;
        if (r.valid) r.psi = std::log(N) - std::log(M);
    }
    return r;
}

double Closure::wall_limit(double u_start) const {
    const double inf = HUGE_VAL;
    const ClosurePoint w = at(u_start, inf);
    if (!w.exists) return NAN;
    const double drift = u_start - w.phi;  // du/dt at the wall
    if (drift == 0.0) return u_start;
    // Interior fixed points of u = phi(u, inf): u (1-u) (c_b - D(u) - c_a e^{pu}) = 0.
    auto h = [this](double u) {
        const double D = (m_.g_aa - m_.g_ba) * u + (m_.g_ab - m_.g_bb) * (1.0 - u);
        const double e = m_.p * u > 700 ? HUGE_VAL : std::exp(m_.p * u);
        return m_.c_b - D - m_.c_a * e;
    };
    const double end = drift < 0 ? 0.0 : 1.0;
    // Where h has one root in closed form: the limit is that root if it lies on the way.
    auto stop_at = [&](double u_star) {
        const bool on_the_way = drift < 0 ? (u_star > 0.0 && u_star < u_start) : (u_star > u_start && u_star < 1.0);
        return on_the_way ? u_star : end;
    };
    if (m_.p == 0.0) {
        // h(u) = c_b - c_a - D(u) is linear in u.
        const double A = m_.c_b - m_.c_a - (m_.g_ab - m_.g_bb);
        const double B = -((m_.g_aa - m_.g_ba) - (m_.g_ab - m_.g_bb));
        if (B == 0.0) return A == 0.0 ? u_start : end;
        return stop_at(-A / B);
    }
    // Equal amplification (percolation): D = 0 and h(u) = c_b - c_a e^{pu}.
    if (equal_amplification_) return stop_at(std::log(m_.c_b / m_.c_a) / m_.p);
    const int n = 256;
    double u_prev = u_start, h_prev = h(u_start);
    for (int k = 1; k <= n; ++k) {
        const double u = u_start + (end - u_start) * k / n;
        const double hk = h(u);
        if (k < n && (hk == 0.0 || (hk > 0) != (h_prev > 0))) {
            double lo = u_prev, hi = u;  // bisection to the crossing: the fixed point
            for (int it = 0; it < 200 && std::fabs(hi - lo) > 1e-16 * (1 + std::fabs(lo)); ++it) {
                const double mid = 0.5 * (lo + hi);
                ((h(mid) > 0) == (h_prev > 0) ? lo : hi) = mid;
            }
            return 0.5 * (lo + hi);
        }
        u_prev = u;
        h_prev = hk;
    }
    return end;
}

}  // namespace drumseg
