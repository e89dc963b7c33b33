"""The plain SciPy way: what a user without drumseg would write (the benchmark's baseline).

pred7 in x by ``solve_ivp``, the index by ``quad`` of its dense output, u0 by ``brentq`` on
the loading condition for fill != 1/2. Its closure is its own (the paper's quadratic, as a user
would code it), not drumseg's nor the references'.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from ..references.geometry import fill_geometry
from .. import _core

__all__ = ["scipy_baseline_solve"]


def _baseline_closure(c: _core.Mixture):
    """phi(u, q) as a user would code it from the paper (own implementation, scalar math)."""
    g_aa, g_ab, g_ba, g_bb, c_a, c_b, p, a = c.g_aa, c.g_ab, c.g_ba, c.g_bb, c.c_a, c.c_b, c.p, c.a
    if g_aa == g_ba and g_ab == g_bb:  # equal amplification: the closure is explicit
        def phi(u, q):
            # phi = c_a m u / (c_a m u + c_b (1-u)), m = e^{pu}, divided by m
            return c_a * u / (c_a * u + c_b * (1.0 - u) * math.exp(-p * u))
        return phi

    def phi(u, q):
        m = math.exp(p * u)
        gam, bet = c_a * m * u, c_b * (1.0 - u)
        P = gam + bet
        Sa = g_aa * u + g_ab * (1.0 - u)
        Sb = g_ba * u + g_bb * (1.0 - u)
        D = Sa - Sb
        # (aP - q) phi (1-phi) D - (a Q + q)(gam (1-phi) - bet phi) = 0, Q = Sb + D phi
        A2 = D * q
        A1 = D * (a * P - q) + (a * Sb + q) * P - a * D * gam
        A0 = -(a * Sb + q) * gam
        r = math.sqrt(A1 * A1 - 4.0 * A2 * A0)
        return -2.0 * A0 / (A1 + r) if A1 >= 0 else (-A1 + r) / (2.0 * A2)
    return phi


def scipy_baseline_solve(coefficients: _core.Mixture, Phi: float, fill: float = 0.5, rtol: float = 1e-8,
                         method: str = "RK45", x: Optional[Sequence[float]] = None,
                         x_end: float = 1.0 - 1e-9, want_index: bool = True) -> dict:
    """The plain SciPy way: what a user without drumseg would write.

    pred7 in x, ``du/dx = (u - phi) 2x/(1 - x^2)``, by ``solve_ivp(method, rtol,
    atol = rtol min(Phi, 1-Phi), dense_output=True)`` from x = 0 out to ``x = x_end``
    (and to -x_end on the erosion half when profile points x < 0 of an asymmetric mixture
    are asked for); the index by ``scipy.integrate.quad`` of the dense output,
    ``index^2 = int_0^1 (phi - Phi)^2 2 W(x) x dx / (A_bed Phi (1-Phi))``; for fill != 1/2
    u0 by ``brentq`` on the loading condition ``int phi x W dx = Phi int x W dx`` (quad again).

    Returns {"u0", "index", "u" (at x, or None), "nfev" (ODE right-hand sides)}.
    """
    from scipy.integrate import quad, solve_ivp
    from scipy.optimize import brentq

    c = coefficients
    phi = _baseline_closure(c)
    atol = rtol * min(Phi, 1.0 - Phi)
    qeps = dict(epsabs=1e-3 * atol, epsrel=rtol, limit=200)
    _, cb, bed, circ = fill_geometry(fill)  # MODEL.md section 4
    nfev = 0

    def rhs(xx, y):
        q = 2.0 * xx / ((1.0 - abs(xx)) * (1.0 + abs(xx)))
        u = min(1.0, max(0.0, y[0]))
        return [(y[0] - phi(u, q)) * q]

    def half(u0, end):
        nonlocal nfev
        sol = solve_ivp(rhs, (0.0, end), [u0], method=method, rtol=rtol, atol=atol, dense_output=True)
        nfev += sol.nfev
        if not sol.success:
            raise RuntimeError(sol.message)
        return sol

    def phi_bed(sol, xx):
        u = min(1.0, max(0.0, float(sol.sol(xx)[0])))
        return phi(u, 2.0 * xx / ((1.0 - xx) * (1.0 + xx)))

    if fill == 0.5:
        u0 = Phi  # MODEL.md section 4: exact at half fill
    else:
        target = Phi * circ / 2  # = Phi int_0^1 x W(x) dx

        def loading(u0):
            sol = half(u0, x_end)
            m1 = quad(lambda xx: phi_bed(sol, xx) * xx * math.atan2(xx, cb), 0.0, x_end, **qeps)[0]
            return m1 + phi_bed(sol, x_end) * math.atan2(1.0, cb) * (1.0 - x_end * x_end) / 2 - target

        u0 = brentq(loading, 1e-6, 1.0 - 1e-6, xtol=1e-2 * atol, rtol=4 * np.finfo(float).eps)
    out = {"u0": u0, "index": math.nan, "u": None}
    dep = half(u0, x_end)
    if want_index:
        m2 = quad(lambda xx: (phi_bed(dep, xx) - Phi) ** 2 * 2 * xx * math.atan2(xx, cb), 0.0, x_end, **qeps)[0]
        # the sliver x_end < x < 1, with phi frozen at its value at x_end
        m2 += (phi_bed(dep, x_end) - Phi) ** 2 * math.atan2(1.0, cb) * (1.0 - x_end * x_end)
        out["index"] = math.sqrt(max(0.0, m2 / bed / (Phi * (1 - Phi))))
    if x is not None:
        x = np.asarray(x, dtype=float)
        u = np.empty(len(x))
        neg = x < 0
        u[~neg] = dep.sol(x[~neg])[0]
        if neg.any():
            if c.g_aa == c.g_ba and c.g_ab == c.g_bb:  # equal amplification: the profile is even in x
                u[neg] = dep.sol(-x[neg])[0]
            else:  # the erosion half, only as far as asked (the closure breaks near -0.414)
                ero = half(u0, float(x[neg].min()) * 1.02)
                u[neg] = ero.sol(x[neg])[0]
        out["u"] = u
    out["nfev"] = nfev
    return out

