#include "drumseg/phi_interpolant.hpp"

#include <cmath>
#include <stdexcept>

#include "drumseg/chebyshev.hpp"
#include "drumseg/label_exchange.hpp"
#include "drumseg/numerics.hpp"
#include "drumseg/status.hpp"

namespace drumseg {

namespace {

// The nodes' own tolerance: their error (a few node rtol) stays well below the interpolant's
// budget, and their noise sets the floor of the coefficient tail (~ sqrt(n) noise).
constexpr double NODE_RTOL_FACTOR = 1.0 / 16;
// Below this rtol the nodes would need tolerances near rounding: points go per point.
constexpr double RTOL_MIN = 1e-11;

std::atomic<std::size_t> total_evaluations{0};

}  // namespace

std::size_t phi_interpolant_evaluations() { return total_evaluations.load(); }

// An interior fixed point u* of the wall closure is stable when the drift du/dt = u - phi points
// to it from both sides (closure at q -> infinity, a relative step 1e-3 away).
bool stable_at_wall(const Closure& closure, double u_star) {
    const double d = 1e-3 * std::fmin(u_star, 1.0 - u_star);
    const ClosurePoint below = closure.at(u_star - d, HUGE_VAL, false, false);
    const ClosurePoint above = closure.at(u_star + d, HUGE_VAL, false, false);
    return below.exists && above.exists && (u_star - d) - below.phi > 0.0 && (u_star + d) - above.phi < 0.0;
}

bool phi_interpolant_applies(const Closure& closure) {
    const Mixture& m = closure.mixture();
    if (closure.equal_amplification()) return false;
    if (m.p != 0.0) {
        // Fixed points at the wall: 0, 1 and the roots of h(u) = c_b - D(u) - c_a e^{pu}
        // (closure.cpp, wall_limit, which finds them on the same 256 intervals). The wall limit
        // is a closed form of Phi without an interior one (h of one sign), or with a single
        // stable one, which every u0 in (0, 1) reaches.
        auto h = [&m](double u) {
            const double D = (m.g_aa - m.g_ba) * u + (m.g_ab - m.g_bb) * (1.0 - u);
            return m.c_b - D - m.c_a * std::exp(std::fmin(m.p * u, 700.0));
        };
        const double h0 = h(0.0);
        if (!(h0 != 0.0) || !std::isfinite(h0)) return false;
        int changes = 0;
        double lo = 0.0, hi = 0.0, h_prev = h0;
        for (int k = 1; k <= 256; ++k) {
            const double u = k / 256.0, hk = h(u);
            if (!(hk != 0.0) || !std::isfinite(hk)) return false;
            if ((hk > 0) != (h_prev > 0)) ++changes, lo = (k - 1) / 256.0, hi = u;
            h_prev = hk;
        }
        if (changes == 0) return true;
        if (changes > 1) return false;
        for (int it = 0; it < 200 && hi - lo > 1e-16; ++it) {
            const double mid = 0.5 * (lo + hi);
            ((h(mid) > 0) == (h0 > 0) ? lo : hi) = mid;
        }
        return stable_at_wall(closure, 0.5 * (lo + hi));
    }
    // p = 0: h(u) = A + B u is linear.
    const double A = m.c_b - m.c_a - (m.g_ab - m.g_bb);
    const double B = -((m.g_aa - m.g_ba) - (m.g_ab - m.g_bb));
    if (B == 0.0) return A != 0.0;  // h = 0: every u is a fixed point, phi_wall is the profile's own
    const double u_star = -A / B;
    if (!(u_star > 0.0 && u_star < 1.0)) return true;
    // An interior fixed point: only a stable one is reached from both sides whatever u_end.
    return stable_at_wall(closure, u_star);
}

void half_fill_closed_metrics(const Mixture& m, double Phi, Metrics* out) {
    // As PointSolver::solve: u0 = Phi (half fill), phi_core = phi(u0, x = 0), phi_wall =
    // phi at the wall limit; for Phi > 1/2 (p = 0) computed for beta and mapped back.
    if (m.p == 0.0 && Phi > 0.5) {
        const Closure c(labels_exchanged(m));
        const double P = 1.0 - Phi;
        out->u0 = 1.0 - P;
        out->phi_core = 1.0 - c.at(P, 0.0).phi;
        out->phi_wall = 1.0 - c.at(c.wall_limit(P), HUGE_VAL).phi;
    } else {
        const Closure c(m);
        out->u0 = Phi;
        out->phi_core = c.at(Phi, 0.0).phi;
        out->phi_wall = c.at(c.wall_limit(Phi), HUGE_VAL).phi;
    }
    out->asymmetry = NAN;        // not computed here (the caller asks for none)
    out->loading_residual = NAN;
}

PhiInterpolant::PhiInterpolant(const Mixture& m, const SolveOptions& options, bool to_wall)
    : m_(m), rtol_(options.rtol), to_wall_(to_wall), closure_(m), exchanged_(m.p == 0.0 ? labels_exchanged(m) : m) {
    const double rtol = options.rtol;
    // phi_wall is one value on each side of Phi = 1/2 (phi_interpolant_applies: the wall limit
    // does not depend on u0 within a side), computed once as the per-point path would.
    {
        Metrics lo, hi;
        half_fill_closed_metrics(m, 0.25, &lo);
        half_fill_closed_metrics(m, 0.75, &hi);
        phi_wall_low_ = lo.phi_wall;
        phi_wall_high_ = hi.phi_wall;
        if (!std::isfinite(phi_wall_low_) || !std::isfinite(phi_wall_high_)) return;
        wall_per_point_ = m.p != 0.0 && phi_wall_low_ != 0.0 && phi_wall_low_ != 1.0;
    }
    Wants wants;
    wants.asymmetry = false;  // (bed integrals and wall are always computed: solver.hpp)
    const std::vector<double> no_x;
    SolveOptions node = options;
    node.rtol = rtol * NODE_RTOL_FACTOR;
    // The ODE's absolute floor on M2 (species.cpp: atol 1e-4, atol = rtol min(Phi, 1-Phi)) is
    // of the order of M2 itself when index^2 < 1e-4: the per-point index then errs by ~100 rtol
    // (small theta). The nodes scale atol by the index of a probe at Phi = 1/2 (M2 ~ index^2/4).
    double atol_factor = 1.0;
    {
        const Solution probe = PointSolver(node).solve(m, 0.5, 0.5, nullptr, no_x, wants);
        nfev_ += probe.nfev;
        const double idx = probe.metrics.index;
        if (probe.status != STATUS_OK || !(std::isfinite(idx) && idx > 0.0)) {
            total_evaluations += nfev_;
            return;
        }
        atol_factor = std::fmin(1.0, 10.0 * idx * idx);
    }
    // h at the Lobatto nodes of the finest level, index J = j N_MAX / n; NaN until solved.
    std::vector<double> h_fine(N_MAX + 1, NAN);
    const double tol_h = 0.5 * rtol;
    for (int n = N_FIRST; n <= N_MAX; n *= 2) {
        const int stride = N_MAX / n;
        std::vector<double> h(n + 1);
        for (int j = 0; j <= n; ++j) {
            double& v = h_fine[j * stride];
            if (std::isnan(v)) {
                const double y = L * std::cos(M_PI * j / n);
                const double Phi = sigmoid(y);
                node.atol = node.rtol * std::fmin(Phi, 1.0 - Phi) * atol_factor;
                const Solution s = PointSolver(node).solve(m, Phi, 0.5, nullptr, no_x, wants);
                nfev_ += s.nfev;
                const double idx = s.metrics.index;
                if (s.status != STATUS_OK || !(std::isfinite(idx) && idx > 0.0)) {
                    total_evaluations += nfev_;
                    return;  // a node the per-point path cannot serve: no interpolant
                }
                v = std::log(idx * idx / (Phi * (1.0 - Phi)));
            }
            h[j] = v;
        }
        std::vector<double> c = lobatto_coefficients(h);
        // Accepted by the coefficients' last quarter (chebyshev.hpp).
        const ChebyshevTail tail = chebyshev_tail(c, tol_h);
        tail_ = tail.estimate;
        if (tail.accepted) {
            coef_ = std::move(c);
            usable_ = true;
            break;
        }
    }
    total_evaluations += nfev_;
}

bool PhiInterpolant::matches(const Mixture& m, double rtol, bool to_wall) const {
    return m_ == m && rtol_ == rtol && to_wall_ == to_wall;
}

bool PhiInterpolant::metrics(double Phi, Metrics* out) const {
    if (!usable_) return false;
    const double y = logit(Phi);
    if (!(std::fabs(y) <= L)) return false;
    const double h = clenshaw(coef_, y / L);
    // As half_fill_closed_metrics(m_, Phi, out), with phi_wall from the constructor.
    if (m_.p == 0.0 && Phi > 0.5) {
        const double P = 1.0 - Phi;
        out->u0 = 1.0 - P;
        out->phi_core = 1.0 - exchanged_.at(P, 0.0, false, false).phi;
        out->phi_wall = phi_wall_high_;
    } else {
        out->u0 = Phi;
        out->phi_core = closure_.at(Phi, 0.0, false, false).phi;
        // A single stable interior fixed point (p != 0): its root as the per-point path finds it
        // from this u0 (a bisection whose last bits depend on the start), else the closed form.
        out->phi_wall = wall_per_point_ ? closure_.at(closure_.wall_limit(Phi), HUGE_VAL).phi : phi_wall_low_;
    }
    out->asymmetry = out->loading_residual = NAN;
    out->index = std::sqrt(std::exp(h) * Phi * (1.0 - Phi));
    out->lacey = 1.0 - out->index * out->index;
    return true;
}

bool PhiInterpolants::metrics(const Mixture& m, double Phi, const SolveOptions& options, bool to_wall,
                              Metrics* out) {
    if (!(options.rtol >= RTOL_MIN) || options.atol > 0.0 || options.method != Method::automatic) return false;
    if (!(Phi > 0.0 && Phi < 1.0) || !(std::fabs(logit(Phi)) <= PhiInterpolant::L)) return false;
    PhiInterpolant* table = nullptr;
    for (auto& t : cache_)
        if (t->matches(m, options.rtol, to_wall)) table = t.get();
    if (!table) {
        const Closure closure(m);  // validates
        if (!phi_interpolant_applies(closure)) return false;
        auto fresh = std::make_unique<PhiInterpolant>(m, options, to_wall);
        table = fresh.get();
        if (cache_.size() < CAPACITY) cache_.push_back(std::move(fresh));
        else cache_[next_++ % CAPACITY] = std::move(fresh);
    }
    return table->metrics(Phi, out);
}

}  // namespace drumseg
