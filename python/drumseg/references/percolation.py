"""The percolation scene (MODEL.md section 5, erratum 3) solved independently of drumseg.

phi = u m / (u m + 1 - u) with m = e^{pu}; the equation du/dt = u - phi(u) is autonomous, so
besides a SciPy integration in t (:func:`perc_profile`) t is a quadrature in y = logit(u):
dt/dy = (u m + 1 - u) / (1 - m) (:func:`perc_reference`, half fill).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import expit

__all__ = ["perc_phi", "perc_phi_scalar", "perc_profile", "perc_dtdy", "perc_phi_of_logit", "perc_reference"]

EPS = np.finfo(float).eps


def perc_phi(u, p):
    """Percolation closure (MODEL.md 5, erratum 3): phi = u e^{pu} / (u e^{pu} + 1 - u)."""
    # as expit(ln(u e^{pu}) - ln(1-u)): no exponential of p u is formed, so p ~ 700 stays finite
    u = np.asarray(u, dtype=float)
    a = np.log(np.maximum(u, 1e-320)) + p * u
    b = np.log(np.maximum(1.0 - u, 1e-320))
    return np.where(u <= 0, 0.0, np.where(u >= 1, 1.0, expit(a - b)))


def perc_phi_scalar(u, p):
    """The same closure for one float, written u / (u + (1-u) e^{-pu}): analytic (no clipping)
    across u = 0 and u = 1, so an ODE step that overshoots the fixed point is pulled back."""
    return u / (u + (1.0 - u) * math.exp(-p * u))


def perc_profile(p, u0, t_eval, rtol=1e-13, atol=1e-16):
    """pred7 in t for the percolation closure: du/dt = u - phi(u), u(0) = u0 (scipy DOP853)."""
    from scipy.integrate import solve_ivp

    t_eval = np.abs(np.asarray(t_eval, dtype=float))
    ts, inverse = np.unique(t_eval, return_inverse=True)
    sol = solve_ivp(lambda t, y: [y[0] - perc_phi_scalar(y[0], p)], (0.0, max(ts[-1], 1e-300)), [u0],
                    method="DOP853", rtol=rtol, atol=atol, t_eval=ts)
    if not sol.success:
        raise RuntimeError(f"percolation reference ODE failed: {sol.message}")
    return sol.y[0][inverse.ravel()]


def perc_dtdy(y, p):
    """dt/dy along du/dt = u - phi(u), phi = u m / (u m + 1 - u), m = e^{pu}, y = logit(u):
    dt/dy = (u m + 1 - u) / (1 - m), with 1 - u = expit(-y) kept to full relative precision."""
    u, v = float(expit(y)), float(expit(-y))
    pu = p * u
    if pu > 700:  # divide by m
        im = math.exp(-pu)
        return (u + v * im) / (im - 1.0)
    return (u * math.exp(pu) + v) / (-math.expm1(pu))


def perc_phi_of_logit(y, p):
    """phi at logit(u) = y: logit(phi) = logit(u) + p u."""
    return float(expit(y + p * expit(y)))


def perc_reference(p, Phi, t_eval, tmax=60.0):
    """(u at t_eval, index) of the percolation scene at fill 1/2, as quadratures in y."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    y0 = math.log(Phi) - math.log1p(-Phi)
    sgn = -1.0 if p > 0 else 1.0  # y decreases for p > 0 (u -> 0), increases for p < 0 (u -> 1)

    def rhs(z, w):  # z = sgn * y; w = (t, I)
        y = sgn * z
        g = sgn * perc_dtdy(y, p)
        return [g, (perc_phi_of_logit(y, p) - Phi) ** 2 * math.exp(-w[0]) * g]

    def reach(z, w):
        return w[0] - tmax

    reach.terminal = True
    z0 = sgn * y0
    z1 = z0 + 200.0 if p > 0 else max(y0, 0.0) + abs(p) + 45.0  # p < 0: phi = 1 to double precision past z1
    sol = solve_ivp(rhs, (z0, z1), [0.0, 0.0], method="DOP853", rtol=1e-12, atol=[1e-13, 1e-20 * Phi * (1 - Phi)],
                    events=reach,
                    dense_output=True)
    if sol.status < 0:
        raise RuntimeError(f"percolation y-quadrature failed: {sol.message}")
    z_end, t_end, I_end = sol.t[-1], sol.y[0, -1], sol.y[1, -1]
    phi_end = perc_phi_of_logit(sgn * z_end, p)
    index = math.sqrt((I_end + (phi_end - Phi) ** 2 * math.exp(-t_end)) / (Phi * (1 - Phi)))
    u = []
    for t in np.atleast_1d(t_eval):
        if t <= 0:
            u.append(Phi)
        elif t >= t_end:
            u.append(float(expit(sgn * z_end)))
        else:
            z = brentq(lambda zz: sol.sol(zz)[0] - t, z0, z_end, xtol=1e-14, rtol=4 * EPS)
            u.append(float(expit(sgn * z)))
    return np.array(u), index
