// The species' labels exchanged: a trace of beta (Phi -> 1) would live in the digits of
// u ~ 1 on the ODE path (pred7), so such a point is solved for beta as a trace and mapped
// back. Exact for p = 0 (S, P, Q and so F of final3/final4 are symmetric in the labels); with
// percolation only for equal amplification, where the screening e^{p u_alpha} of e16 moves to
// the new beta. Used by the point solver and by the Phi interpolant.
#pragma once

#include "drumseg/closure.hpp"
#include "drumseg/velocity.hpp"

namespace drumseg {

struct Solution;

// e16's coefficients with alpha and beta exchanged. With percolation (equal amplification
// only) phi_beta = c_b e^{-p} e^{p u'} u' / (c_b e^{-p} e^{p u'} u' + c_a (1-u')), u' = u_beta,
// i.e. the same closure with c_a' / c_b' = (c_b / c_a) e^{-p}, p' = p: only the ratio matters
// there (phi, the wall limit), taken in logs so that c_b e^{-p} cannot underflow. p = 0: the
// plain exchange (the general closure depends on c_a, c_b themselves).
Mixture labels_exchanged(const Mixture& m);

// The flow with each species' repose angle and friction exchanged.
Flow labels_exchanged(const Flow& flow);

// Whether solve() exchanges the labels at this point: Phi > 1/2 on the ODE path, for p = 0,
// or p in (0, 700) with equal amplification and c_a' a normal number. (p < 0 is left alone:
// exchanged, its screening layer at u_alpha ~ 1 - e^{p} becomes resolvable in u_beta and stiff
// enough to stall msbdf, while unexchanged it is below the rounding of u and harmless for
// p >= -50.)
bool exchanges_labels(const Mixture& m, const Closure& closure, double Phi, bool method_is_closed_form);

// A Solution computed for labels_exchanged(m) at 1 - Phi, mapped back to the labels of m:
// u_alpha, phi_alpha, u0, phi_core, phi_wall to their complements, the loading residual
// negated; for p != 0 F, psi, valid recomputed with m's closure (P scales by e^{-p u_alpha},
// so F is not invariant). index, lacey, asymmetry, v, R are exchange-invariant.
void map_back_exchanged(Solution& s, const Mixture& m);

}  // namespace drumseg
