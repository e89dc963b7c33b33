"""Any mixture at any fill by SciPy in t: the work-precision reference of the ODE scenes.

du/dt = u - phi(u, q(t)) (pred7 in t = -ln(1 - x^2)) by ``solve_ivp`` (DOP853 at rtol 1e-13,
or Radau as its cross-check) with :class:`~drumseg.references.closure.MixtureClosure`; the bed
integrals int h(phi) W(x) e^{-t} dt / 2 by ``scipy.integrate.quad`` over the dense output, split
at fixed t; u0 by ``brentq`` in logit(u0) on the loading condition for fill != 1/2 (MODEL.md 4).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .closure import MixtureClosure
from .coordinates import np_t_of_x, q_of_t
from .geometry import fill_geometry

__all__ = ["T_END", "ode_reference"]

T_END = 40.0  # past this, e^{-t} < 5e-18: nothing adds to the bed integrals


def _half(c: MixtureClosure, u0: float, side: int, t_end: float, method: str, rtol: float):
    """One half of the surface from u(0) = u0, with dense output."""
    from scipy.integrate import solve_ivp

    def q(t):
        return 0.0 if c.equal_amplification else q_of_t(t, side)

    def rhs(t, y):
        return [y[0] - c.phi(y[0], q(t))]

    kw = {}
    if method in ("Radau", "BDF"):
        def jac(t, y, h=1e-7):
            u = y[0]
            lo, hi = max(0.0, u - h), min(1.0, u + h)
            return [[1.0 - (c.phi(hi, q(t)) - c.phi(lo, q(t))) / (hi - lo)]]
        kw["jac"] = jac
    sol = solve_ivp(rhs, (0.0, t_end), [u0], method=method, rtol=rtol, atol=1e-17, dense_output=True, **kw)
    if not sol.success:
        raise RuntimeError(f"reference ODE failed: {sol.message}")
    return sol


def ode_reference(c: MixtureClosure, Phi: float, fill: float, xs: Sequence[float], method: str = "DOP853",
                  rtol: float = 1e-13) -> dict:
    """u_alpha at xs (both halves), the index and u0 of mixture ``c`` at (Phi, fill).

    Returns {"u0", "index", "u", "kind"}."""
    from scipy.integrate import quad
    from scipy.optimize import brentq

    _, cb, bed, circ = fill_geometry(fill)
    breaks = (0.0, 0.25, 1.0, 2.5, 5.0, 10.0, 20.0, T_END)

    def bed_integral(sol, h):
        def f(t):
            u = float(sol.sol(t)[0])
            phi = c.phi(u, 0.0 if c.equal_amplification else q_of_t(t, +1))
            return h(phi) * math.atan2(math.sqrt(-math.expm1(-t)), cb) * math.exp(-t) / 2
        total = 0.0
        for a, b in zip(breaks[:-1], breaks[1:]):
            total += quad(f, a, b, epsabs=1e-17, epsrel=1e-13, limit=400)[0]
        return total

    if fill == 0.5:
        u0 = Phi  # MODEL.md section 4: exact at half fill
    else:
        target = Phi * circ / 2

        def excess(y0):
            sol = _half(c, 1 / (1 + math.exp(-y0)), +1, T_END, method, rtol)
            return bed_integral(sol, lambda phi: phi) - target

        y_Phi = math.log(Phi / (1 - Phi))
        lo, hi = y_Phi - 1.0, y_Phi + 1.0
        while excess(lo) > 0:
            lo -= 2.0
        while excess(hi) < 0:
            hi += 2.0
        y0 = brentq(excess, lo, hi, xtol=1e-14, rtol=8.9e-16)
        u0 = 1 / (1 + math.exp(-y0))
    dep = _half(c, u0, +1, T_END, method, rtol)
    index = math.sqrt(max(0.0, 2 * bed_integral(dep, lambda phi: (phi - Phi) ** 2) / bed / (Phi * (1 - Phi))))
    xs = np.asarray(xs, dtype=float)
    ts = np_t_of_x(xs)
    u = np.empty(len(xs))
    neg = xs < 0
    u[~neg] = dep.sol(ts[~neg])[0]
    if neg.any():
        if c.equal_amplification:
            u[neg] = dep.sol(ts[neg])[0]
        else:
            ero = _half(c, u0, -1, float(ts[neg].max()) * 1.05, method, rtol)
            u[neg] = ero.sol(ts[neg])[0]
    return {"u0": u0, "index": index, "u": u, "kind": f"scipy {method} in t, rtol {rtol:g}, quad, brentq"}
