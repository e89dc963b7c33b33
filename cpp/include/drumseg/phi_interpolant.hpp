// A half-filled drum's segregation index of one mixture as a smooth function of Phi, for maps
// of the scenes whose species ODE depends on x (size, general: no master trajectory to share).
//
// At half fill u0 = Phi exactly (MODEL.md section 4), so every Phi of one mixture starts the
// same non-autonomous ODE du/dt = u - phi(u, x(t)) from a different u0, and the bed variance is
// a smooth function of u0. Its reduced form
//     h(y) = ln( index^2 / (Phi (1 - Phi)) ) = ln( B / (Phi (1-Phi))^2 ),   y = logit(Phi),
// is finite at both ends (B = O(Phi^2) as Phi -> 0 and O((1-Phi)^2) as Phi -> 1) and smooth in
// y: in Phi itself the departure of u from the unstable end gives terms like (1-Phi)^{1/mu}
// (an algebraic singularity at Phi = 1), which are e^{-y/mu} in y. h is sampled by the
// per-point ODE (PointSolver, tolerance rtol/16, its atol scaled down by index^2 where the
// index is small, so that the nodes' own error stays below the budget) on nested
// Chebyshev-Lobatto nodes y_k = L cos(pi k / n), n = 16, 32, 64, 128, and the degree is doubled
// until the error estimate from the coefficients' last quarter, 2 sum_{k > 3n/4} |c_k|, is below
// rtol/2 (a relative error of rtol/4 on the index) and the coefficients decay
// (phi_interpolant.cpp). The nodes, and so each point's result, depend only on the mixture,
// rtol and the requested outputs, never on the other points of a batch or the thread count.
// Outside |y| <= L, or when the tail does not drop, or when any node fails, the points are
// solved on their own (the caller's per-point path).
#pragma once

#include <atomic>
#include <cmath>
#include <cstddef>
#include <memory>
#include <vector>

#include "drumseg/closure.hpp"
#include "drumseg/solver.hpp"

namespace drumseg {

class PhiInterpolant {
public:
    // The interpolant of index(Phi) for this mixture at tolerance options.rtol (its nodes:
    // PointSolver, method auto, tolerance rtol/16). to_wall: the nodes integrate on to the
    // wall, as the per-point path does when phi_wall is asked for (so that a node fails where
    // such a point would).
    PhiInterpolant(const Mixture& m, const SolveOptions& options, bool to_wall);

    // Metrics of the point Phi; false where the interpolant cannot promise rtol.
    bool metrics(double Phi, Metrics* out) const;
    bool matches(const Mixture& m, double rtol, bool to_wall) const;

    bool usable() const { return usable_; }
    int degree() const { return usable_ ? static_cast<int>(coef_.size()) - 1 : -1; }
    double tail() const { return tail_; }          // the error estimate of h (absolute)
    std::size_t nfev() const { return nfev_; }     // right-hand sides spent on the nodes

    static constexpr double L = 7.0;      // |logit(Phi)| <= L: Phi in [9.1e-4, 1 - 9.1e-4]
    static constexpr int N_FIRST = 16, N_MAX = 128;

private:
    Mixture m_;
    double rtol_;
    bool to_wall_;
    Closure closure_, exchanged_;                   // the mixture, and with the labels exchanged (Phi > 1/2, p = 0)
    double phi_wall_low_ = NAN, phi_wall_high_ = NAN;  // phi_wall for Phi <= 1/2 and Phi > 1/2
    bool wall_per_point_ = false;  // p != 0 with a stable interior fixed point: phi_wall per point
    bool usable_ = false;
    double tail_ = HUGE_VAL;
    std::size_t nfev_ = 0;
    std::vector<double> coef_;  // Chebyshev coefficients of h in s = y / L
};

// Mixtures the interpolant applies to: not equal amplification (those have the variance
// table or pred8), and a wall limit that does not depend on Phi's side of an unstable
// interior fixed point (so that phi_wall is a closed form of Phi): none or a single stable
// one (for p != 0 counted as h's sign changes on 256 intervals).
bool phi_interpolant_applies(const Closure& closure);

// phi_core and phi_wall of a half-filled drum at Phi computed as the per-point path does
// (the species' labels exchanged for Phi > 1/2), without its ODE: phi_wall from the wall
// limit reached from u0 (valid where phi_interpolant_applies); u0 as that path returns it.
void half_fill_closed_metrics(const Mixture& m, double Phi, Metrics* out);

// The interpolants of one thread, reused while a map's consecutive points share a mixture.
class PhiInterpolants {
public:
    bool metrics(const Mixture& m, double Phi, const SolveOptions& options, bool to_wall, Metrics* out);

private:
    static constexpr std::size_t CAPACITY = 4;
    std::vector<std::unique_ptr<PhiInterpolant>> cache_;
    std::size_t next_ = 0;
};

// Right-hand sides spent on the nodes of every interpolant built in this process (for the
// benchmark's work per point; a map's points served by an interpolant report nfev = 0).
std::size_t phi_interpolant_evaluations();

}  // namespace drumseg
