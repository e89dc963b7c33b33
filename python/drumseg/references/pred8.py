"""The surface scene's closed form pred8, solved independently of drumseg (mpmath and float64).

pred8: phi = s u / (1 + (s-1) u) and u / (1-u)^s = C1 (1 - x^2)^(s-1). In y = logit(u),
G_s(y) = y + (s-1) softplus(y) = ln u - s ln(1-u), so pred8 reads G_s(y) = ln C1 - (s-1) t with
t = -ln(1 - x^2) (MODEL.md sections 1-5). G_s is increasing with G_s' in [min(1,s), max(1,s)].

:func:`mp_pred8_logit` is *the* high-precision pred8 solver; everything else here (profiles,
bed integrals, the index, the shooting on u0 for fill != 1/2) is built on it or on the float64
:func:`np_pred8_u` / :func:`np_pred8_u_t` (right-hand sides of SciPy references).
"""

from __future__ import annotations

import math
from typing import Sequence

import mpmath as mp
import numpy as np
from scipy.special import expit

from .coordinates import mp_t_of_x
from .geometry import mp_beta, mp_geometry, mp_weight

__all__ = ["DPS", "mp_softplus", "mp_pred8_logit", "mp_sigmoid", "mp_surface_phi", "mp_lnC1", "mp_surface_u",
           "mp_index_half_fill", "mp_surface_bed_integrals", "np_pred8_u", "np_pred8_u_t",
           "surface_shooting_reference", "surface_reference"]

DPS = 40  # working precision of the closed-form references


def mp_softplus(y):
    """ln(1 + e^y) without overflow."""
    return mp.log1p(mp.exp(y)) if y < 0 else y + mp.log1p(mp.exp(-y))


def mp_pred8_logit(s, lnC1, t):
    """y = logit(u) solving pred8, ln u - s ln(1-u) = ln C1 - (s-1) t.

    G(y) = y + (s-1) softplus(y) is strictly increasing with G' in [min(1,s), max(1,s)],
    so a bracket [y* - B, y* + B] around any point is known; safeguarded Newton
    (bisection whenever Newton leaves the bracket) converges to full precision.
    """
    s = mp.mpf(s)
    T = mp.mpf(lnC1) - (s - 1) * mp.mpf(t)

    def G(y):
        return y + (s - 1) * mp_softplus(y) - T

    # a first point: G(y) ~ y for y -> -inf, ~ s y for y -> +inf
    y = T if T < 0 else T / s
    gmin = min(mp.mpf(1), s)
    B = abs(G(y)) / gmin + 1
    lo, hi = y - B, y + B
    tol = mp.mpf(10) ** (-(mp.mp.dps - 3)) * (1 + abs(y))
    for _ in range(400):
        g = G(y)
        if g == 0:
            return y
        if g > 0:
            hi = y
        else:
            lo = y
        dg = 1 + (s - 1) / (1 + mp.exp(-y))
        yn = y - g / dg
        if not (lo <= yn <= hi):
            yn = (lo + hi) / 2
        if abs(yn - y) <= tol or hi - lo <= tol:
            return yn
        y = yn
    raise RuntimeError("pred8 reference did not converge")


def mp_sigmoid(y):
    return 1 / (1 + mp.exp(-y))


def mp_surface_phi(s, u):
    """pred8, first part: phi = s u / (1 + (s-1) u)."""
    s = mp.mpf(s)
    return s * u / (1 + (s - 1) * u)


def mp_lnC1(s, u0):
    """ln C1 = ln u0 - s ln(1 - u0): the pred8 constant from u(x=0) = u0."""
    u0 = mp.mpf(u0)
    return mp.log(u0) - mp.mpf(s) * mp.log1p(-u0)


def mp_surface_u(s, Phi, x, u0=None):
    """(u_alpha, phi_alpha) of the surface scene at x from pred8, C1 from u(0) = u0 (Phi)."""
    with mp.workdps(DPS):
        lnC1 = mp_lnC1(s, Phi if u0 is None else u0)
        y = mp_pred8_logit(s, lnC1, mp_t_of_x(x))
        u = mp_sigmoid(y)
        return u, mp_surface_phi(s, u)


def mp_index_half_fill(s, Phi, dps=18):
    """index = sqrt(<(phi-Phi)^2>_area / (Phi(1-Phi))) at fill 1/2 (MODEL.md sections 4, 7).

    Area weight on the deposition half is proportional to x dx; with x dx = e^{-t} dt / 2 and
    int_0^1 x dx = 1/2 the area average is int_0^inf (phi - Phi)^2 e^{-t} dt.
    """
    with mp.workdps(dps):
        lnC1 = mp_lnC1(s, Phi)
        P = mp.mpf(Phi)

        def f(t):
            u = mp_sigmoid(mp_pred8_logit(s, lnC1, t))
            return (mp_surface_phi(s, u) - P) ** 2 * mp.exp(-t)

        I = mp.quad(f, [0, 1, 4, 16, 64, mp.inf])
        return mp.sqrt(I / (P * (1 - P)))


def mp_surface_bed_integrals(s, u0, f, Phi, dps=16):
    """Loading and segregation integrals of the surface scene at fill f (mpmath quad in t).

    Returns (L, W, V): L = int_0^1 phi w dx, W = int_0^1 w dx, V = int_circ (phi - Phi)^2 dA,
    with w(x) = x arccos(cot beta / sqrt(x^2 + cot^2 beta)), dA = 2 w dx, x dx = e^{-t} dt / 2,
    and phi from pred8 with C1 fixed by u(0) = u0.
    """
    with mp.workdps(dps):
        beta = mp_beta(f)
        cb = mp.cos(beta) / mp.sin(beta)
        lnC1 = mp_lnC1(s, u0)
        P = mp.mpf(Phi)
        cache = {}

        def phi_w(t):
            if t not in cache:
                u = mp_sigmoid(mp_pred8_logit(s, lnC1, t))
                x = mp.sqrt(-mp.expm1(-t))
                ang = mp.acos(cb / mp.sqrt(x * x + cb * cb)) if x > 0 else (mp.pi / 2 if cb == 0 else
                                                                           (0 if cb > 0 else mp.pi))
                cache[t] = (mp_surface_phi(s, u), ang * mp.exp(-t) / 2)
            return cache[t]

        iv = [0, 2, 8, 40]  # the integrands are <= e^{-t}: the tail past t = 40 is < 5e-18
        L = mp.quad(lambda t: phi_w(t)[0] * phi_w(t)[1], iv)
        V = mp.quad(lambda t: 2 * (phi_w(t)[0] - P) ** 2 * phi_w(t)[1], iv)
        W = mp.quad(mp_weight(beta), [0, 1])
        return L, W, V


# ---------------------------------------------------------------- float64 pred8
def np_pred8_u(s, Phi, x):
    """pred8 in float64 by vectorised safeguarded Newton in logit space (for scipy RHS)."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    one_m_x2 = np.maximum((1.0 - np.abs(x)) * (1.0 + np.abs(x)), 1e-300)
    lnC1 = math.log(Phi) - s * math.log1p(-Phi)
    T = lnC1 + (s - 1.0) * np.log(one_m_x2)

    def G(y):
        return y + (s - 1.0) * np.logaddexp(0.0, y) - T

    y = np.where(T < 0, T, T / s)
    B = np.abs(G(y)) / min(1.0, s) + 1.0
    lo, hi = y - B, y + B
    for _ in range(200):
        g = G(y)
        hi = np.where(g > 0, y, hi)
        lo = np.where(g > 0, lo, y)
        dg = 1.0 + (s - 1.0) * expit(y)
        yn = y - g / dg
        bad = ~((yn >= lo) & (yn <= hi))
        yn = np.where(bad, 0.5 * (lo + hi), yn)
        done = np.all(np.abs(yn - y) <= 1e-15 * (1 + np.abs(y)))
        y = yn
        if done:
            break
    return expit(y)


def np_pred8_u_t(s, u0, t):
    """pred8 as a function of t = -ln(1-x^2) from u(0) = u0: G(y) = ln C1 - (s-1) t with
    G(y) = y + (s-1) softplus(y), y = logit(u); scalar float64 safeguarded Newton."""
    lnC1 = math.log(u0) - s * math.log1p(-u0)
    T = lnC1 - (s - 1.0) * t

    def softplus(y):
        return max(y, 0.0) + math.log1p(math.exp(-abs(y)))

    def sigmoid(y):
        return 1.0 / (1.0 + math.exp(-y)) if y >= 0 else math.exp(y) / (1.0 + math.exp(y))

    y = T if T < 0 else T / s
    g = y + (s - 1.0) * softplus(y) - T
    B = abs(g) / min(1.0, s) + 1.0
    lo, hi = y - B, y + B
    for _ in range(200):
        g = y + (s - 1.0) * softplus(y) - T
        if g == 0:
            break
        if g > 0:
            hi = y
        else:
            lo = y
        yn = y - g / (1.0 + (s - 1.0) * sigmoid(y))
        if not (lo <= yn <= hi):
            yn = 0.5 * (lo + hi)
        if abs(yn - y) <= 1e-15 * (1 + abs(y)):
            y = yn
            break
        y = yn
    return sigmoid(y)


def surface_shooting_reference(s, Phi, f):
    """u0 and index of the surface scene at fill f, by scipy: brentq on u0 of the loading
    condition int phi w dx = Phi int w dx with phi from pred8 (float64 Newton, not drumseg),
    integrals by scipy quad in t (x dx = e^{-t} dt / 2). Returns (u0, index)."""
    from scipy.integrate import quad
    from scipy.optimize import brentq

    G = mp_geometry(f)
    cb = float(G["cot_beta"])
    W = float(G["area_circ"]) / 2
    bed = float(G["area_bed"])

    def ang(t):
        x = math.sqrt(-math.expm1(-t))
        return math.acos(cb / math.sqrt(x * x + cb * cb)) if x > 0 or cb != 0 else math.pi / 2

    def phi(u):
        return s * u / (1 + (s - 1) * u)

    def integral(fun):
        pieces = [(0.0, 2.0), (2.0, 8.0), (8.0, 40.0)]
        return sum(quad(fun, a, b, epsabs=1e-15, epsrel=1e-13, limit=200)[0] for a, b in pieces)

    def excess(u0):
        return integral(lambda t: phi(np_pred8_u_t(s, u0, t)) * ang(t) * math.exp(-t) / 2) / W - Phi

    u0 = brentq(excess, 1e-6, 1 - 1e-6, xtol=1e-15, rtol=1e-15)
    V = integral(lambda t: 2 * (phi(np_pred8_u_t(s, u0, t)) - Phi) ** 2 * ang(t) * math.exp(-t) / 2)
    return u0, math.sqrt(V / bed / (Phi * (1 - Phi)))


# ------------------------------------------------- the work-precision reference
def surface_reference(s: float, Phi: float, fill: float, xs: Sequence[float], dps: int = 30) -> dict:
    """pred8 at ``dps`` digits: u_alpha at xs, the index and u0 (shooting for fill != 1/2).

    The bed integrals are ``mpmath.quad`` in y = logit(u), where pred8 gives t(y) explicitly
    (|dt/dy| = G'(y) / |s-1|), split at y(t_k) so that every piece is smooth and short; u0 by
    a secant ``mpmath.findroot`` on the loading condition, its residual checked.
    Returns {"u0", "index", "u", "kind"}.
    """
    with mp.workdps(dps):
        s_ = mp.mpf(s)
        Phi_ = mp.mpf(Phi)
        sm1 = s_ - 1
        if fill == 0.5:
            W = None  # W(x) = pi/2 for every x
            bed = circ = mp.pi / 2
        else:
            geo = mp_geometry(fill)
            cb = geo["cot_beta"]
            W = lambda x: mp.atan2(x, cb)  # noqa: E731
            bed, circ = geo["area_bed"], geo["area_circ"]

        def G(y):  # ln u - s ln(1-u) in y = logit(u)
            return y + sm1 * mp_softplus(y)

        def bed_integral(y0, h):
            """int_0^inf h(phi) W(x) e^{-t} dt / 2 along the trajectory from logit(u0) = y0."""
            if s_ == 1:
                return h(Phi_) * mp.quad(lambda t: (W(mp.sqrt(-mp.expm1(-t))) if W else mp.pi / 2)
                                         * mp.exp(-t) / 2, [0, mp.inf])
            G0 = G(y0)
            tk = [0, 0.05, 0.2, 0.5, 1, 2, 4, 8, 16, 32, 64]
            ys = [y0] + [mp_pred8_logit(s_, G0, mp.mpf(t)) for t in tk[1:]]

            def integrand(y):
                E = mp.exp(y)
                u = E / (1 + E)
                t = max((G0 - G(y)) / sm1, mp.mpf(0))
                phi = s_ * E / (1 + s_ * E)          # s u / (1 + (s-1) u)
                dtdy = (1 + sm1 * u) / abs(sm1)
                e_t = mp.exp(-t)
                w = W(mp.sqrt(1 - e_t)) if W else mp.pi / 2
                return h(phi) * w * e_t / 2 * dtdy

            return sum((mp.quad(integrand, [b, a] if b < a else [a, b]) for a, b in zip(ys[:-1], ys[1:])),
                       mp.mpf(0))

        y_Phi = mp.log(Phi_) - mp.log1p(-Phi_)
        if fill == 0.5:
            y0 = y_Phi
        else:
            target = Phi_ * circ / 2
            excess = lambda y0: bed_integral(y0, lambda phi: phi) - target  # noqa: E731
            # the loading grows with u0; secant from two starts around logit(Phi), checked below
            y0 = mp.findroot(excess, (y_Phi, y_Phi + mp.mpf("0.1")), solver="secant",
                             tol=mp.mpf(10) ** (-dps + 3), maxsteps=30, verify=False)
            if not abs(excess(y0)) < mp.mpf(10) ** (-dps + 8):
                raise RuntimeError("mpmath loading shooting did not converge")
        M2 = bed_integral(y0, lambda phi: (phi - Phi_) ** 2)
        index = mp.sqrt(2 * M2 / bed / (Phi_ * (1 - Phi_)))
        G0 = G(y0)
        us = [float(mp_sigmoid(mp_pred8_logit(s_, G0, mp_t_of_x(abs(float(x)))))) for x in xs]
        return {"u0": float(mp_sigmoid(y0)), "index": float(index), "u": np.array(us),
                "kind": f"mpmath pred8, {dps} digits, mpmath.quad"}
