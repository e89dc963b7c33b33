// A drum at fill != 1/2: one mixture's loading and bed variance as smooth functions of u0, so
// that a map's Phi axis needs no shooting (issue 12).
//
// Away from half fill u0 is not Phi: the per-point path shoots u0 from the loading condition
// (MODEL.md section 4, shooting.cpp), ~6-7 deposition halves a point. But one deposition half
// from a given u0, with no shooting, gives both the Phi that this u0 loads and the bed
// variance about it:
//     M1 = int phi w dt,  M1c = int (1 - phi) w dt,          logit Phi(u0) = ln M1 - ln M1c,
//     S1 = int (phi - u0) w dt,  S2 = int (phi - u0)^2 w dt,   M2 = S2 - S1^2 / (M1 + M1c),
// w = W(x) e^{-t}/2 the shell's area weight (species.hpp). The moments are taken about u0 so
// that M2 (about Phi = u0 + S1/(M1 + M1c)) has no catastrophic cancellation: Phi - u0 is of the
// order of phi - Phi. M1 and M1c are both carried, so that logit Phi keeps the digits of either
// trace. In y = logit(u0)
//     g(y) = logit Phi(u0) - y,     r(y) = ln( M2 / (Phi (1 - Phi))^2 )
// are finite at both ends (phi and Phi are linear in u0 as u0 -> 0, 1) and smooth; they are
// sampled on nested Chebyshev-Lobatto nodes (n = 16 ... 128) and the degree doubled until the
// coefficient-tail estimate (chebyshev.hpp) meets rtol/4 on g and rtol/2 on r (a relative error
// of rtol/4 on the index). A query Phi solves y + g(y) = logit Phi by safeguarded Newton on the
// series; index (metrics.cpp's formula, dead core included), u0, phi_core and phi_wall then
// follow in closed form. One interpolant serves the Phi of one side of 1/2, in the labels the
// per-point path solves in (FillInterpolants: labels exchanged for Phi > 1/2 where solve()
// exchanges them). A point is served only where the estimate promises u0 to 2 rtol in logit
// and the index to rtol/4 relative; the rest go to the per-point path.
#pragma once

#include <cmath>
#include <cstddef>
#include <memory>
#include <vector>

#include "drumseg/closure.hpp"
#include "drumseg/fill.hpp"
#include "drumseg/metrics.hpp"
#include "drumseg/solver.hpp"

namespace drumseg {

class FillInterpolant {
public:
    // The interpolant of mixture m at fill (!= 1/2) and tolerance rtol for the Phi on one side
    // of 1/2: lower (Phi <= 1/2) or not (Phi > 1/2), in this mixture's own labels.
    // nmax: the step limit of each node's integration (a node that needs more: no interpolant).
    FillInterpolant(const Mixture& m, double fill, double rtol, bool lower, std::size_t nmax);

    // Metrics of the point Phi (in this mixture's labels; u0, phi_core, phi_wall of alpha);
    // false where the interpolant cannot promise its budget (or Phi is on the other side).
    bool metrics(double Phi, Metrics* out) const;
    bool matches(const Mixture& m, double fill, double rtol, bool lower) const;

    bool usable() const { return usable_; }
    int degree() const { return usable_ ? static_cast<int>(g_.size()) - 1 : -1; }
    double tail_g() const { return tail_g_; }     // error estimate of g = logit Phi - logit u0
    double tail_r() const { return tail_r_; }     // error estimate of r = ln(M2 / (Phi(1-Phi))^2)
    double y_low() const { return a_; }           // the range of logit(u0) on the nodes
    double y_high() const { return b_; }
    std::size_t nfev() const { return nfev_; }    // right-hand sides spent on the probe and nodes

    // The span of logit Phi aimed at: |logit Phi| <= L (Phi in [5.5e-4, 1 - 5.5e-4]).
    static constexpr double L = 7.5;
    static constexpr int N_FIRST = 16, N_MAX = 128;

private:
    double F(double y) const;   // logit Phi at logit(u0) = y, from the series
    double dF(double y) const;  // its derivative in y

    Mixture m_;
    Fill fill_;
    double rtol_;
    bool lower_;
    Closure closure_;
    bool usable_ = false;
    double a_ = 0.0, b_ = 0.0;  // nodes y = (a + b)/2 + (b - a)/2 cos(pi j / n)
    double tail_g_ = HUGE_VAL, tail_r_ = HUGE_VAL, node_error_g_ = 0.0;
    std::size_t nfev_ = 0;
    std::vector<double> g_, dg_, r_;  // Chebyshev coefficients in s in [-1, 1]
    std::vector<double> F_nodes_;     // logit Phi at the accepted nodes (j = 0 ... n: y descending)
};

// Mixtures whose served metrics equal the per-point path's by construction: equal amplification
// (phi_wall from the wall limit of u0, as the per-point path), or a wall limit that does not
// depend on the trajectory (phi_interpolant_applies).
bool fill_interpolant_applies(const Closure& closure);

// The interpolants of one thread, reused while a map's consecutive points share a mixture and
// fill. Phi > 1/2 goes to the interpolant of the mixture with the species' labels exchanged,
// where the per-point path solves it so (solver.cpp), and the results are mapped back.
class FillInterpolants {
public:
    bool metrics(const Mixture& m, double Phi, double fill, const SolveOptions& options, Metrics* out);

private:
    const FillInterpolant& get(const Mixture& m, double fill, double rtol, bool lower, std::size_t nmax);
    static constexpr std::size_t CAPACITY = 4;
    std::vector<std::unique_ptr<FillInterpolant>> cache_;
    std::size_t next_ = 0;
};

// Right-hand sides spent on the nodes of every fill interpolant built in this process (for the
// benchmark's work per point; served points report nfev = 0).
std::size_t fill_interpolant_evaluations();

}  // namespace drumseg
