"""Stiffness diagnostics of a case, from the reference closure (shown beside the auto table).

kappa: max |1 - dphi/du| over compositions (the steepest spot of phi, crossed in a short
transient); u_inf, lam: the fixed point of du/dt = u - phi(u, q -> inf) the trajectory settles on
towards the wall and its relaxation rate |1 - dphi/du| there, which sets an explicit stepper's
cost (bench/README_wp.md). Diagnostics only: the method ``auto`` picks is asked of the core.
"""

from __future__ import annotations

import math

from scipy.optimize import brentq

from ..references.closure import MixtureClosure

__all__ = ["stiffness", "wall_fixed_point"]


def stiffness(c: MixtureClosure) -> float:
    """kappa = max |1 - dphi/du| over compositions at x = 0 and at q = 1e6, on the grid
    u = k/32 and u = 10^(-k/6), 1 - 10^(-k/6), k = 1..48, by central differences of the
    reference closure ``c``."""
    us = [k / 32 for k in range(33)]
    for k in range(1, 49):
        d = 10.0 ** (-k / 6)
        us += [d, 1.0 - d]
    worst = 0.0
    for u in us:
        h = 1e-6 * max(min(u, 1.0 - u), 1e-300) if 0 < u < 1 else 1e-9
        for q in (0.0, 1e6):
            lo, hi = max(0.0, u - h), min(1.0, u + h)
            d = (c.phi(hi, q) - c.phi(lo, q)) / (hi - lo)
            if math.isfinite(d):
                worst = max(worst, abs(1.0 - d))
    return worst


def wall_fixed_point(c: MixtureClosure, u0: float) -> tuple:
    """(u_inf, lam): the fixed point of du/dt = u - phi(u, q = inf) that u(t) reaches from u0
    on the deposition half, and the relaxation rate lam = |1 - dphi/du| there (0 or 1 when
    no interior fixed point lies in the direction of the drift)."""
    Q = 1e12  # the wall: q -> inf (the general closure's limit)

    def g(u):
        return u - c.phi(u, Q)

    g0 = g(u0)
    end = 0.0 if g0 < 0 else 1.0
    n = 4096
    prev_u, prev_g = u0, g0
    for k in range(1, n + 1):
        u = u0 + (end - u0) * k / n
        gu = g(u)
        if k < n and math.isfinite(gu) and (gu == 0 or (gu > 0) != (prev_g > 0)):
            us = brentq(g, min(prev_u, u), max(prev_u, u), xtol=1e-15)
            h = 1e-7 * max(min(us, 1 - us), 1e-12)
            lam = abs(1.0 - (c.phi(us + h, Q) - c.phi(us - h, Q)) / (2 * h))
            return us, lam
        prev_u, prev_g = u, gu
    h = 1e-9
    uu = min(max(end, h), 1 - h)
    return end, abs(1.0 - (c.phi(min(uu + h, 1.0), Q) - c.phi(max(uu - h, 0.0), Q)) / (2 * h))

