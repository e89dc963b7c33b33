"""Shared independent references for the physics tests.

Everything here is written from the paper's equations (and MODEL.md's reduction of
them) with mpmath / numpy / scipy only. Nothing in this file calls drumseg, so the
tests compare drumseg against references that cannot share its bugs.

Conventions (MODEL.md sections 1-4):
  t = -ln(1 - x^2) on each half, x dx = e^{-t} dt / 2;
  pred8 in y = logit(u):  G_s(y) = y + (s-1) softplus(y) = ln u - s ln(1-u),
  so u/(1-u)^s = C1 (1-x^2)^(s-1)  <=>  G_s(y) = ln C1 - (s-1) t.
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
from scipy.special import expit

DPS = 40  # working precision of the closed-form references


# ---------------------------------------------------------------- pred8 (mpmath)
def _softplus(y):
    return mp.log1p(mp.exp(y)) if y < 0 else y + mp.log1p(mp.exp(-y))


def mp_t_of_x(x):
    """t = -ln(1 - x^2) with x the exact binary value of the double x."""
    x = mp.mpf(x)
    return -mp.log((1 - x) * (1 + x))


def mp_pred8_logit(s, lnC1, t):
    """y = logit(u) solving pred8, ln u - s ln(1-u) = ln C1 - (s-1) t.

    G(y) = y + (s-1) softplus(y) is strictly increasing with G' in [min(1,s), max(1,s)],
    so a bracket [y* - B, y* + B] around any point is known; safeguarded Newton
    (bisection whenever Newton leaves the bracket) converges to full precision.
    """
    s = mp.mpf(s)
    T = mp.mpf(lnC1) - (s - 1) * mp.mpf(t)

    def G(y):
        return y + (s - 1) * _softplus(y) - T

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


# ----------------------------------------------------------------- fill geometry
def mp_beta(f):
    """Chord half-angle beta of fill f: f = (beta - sin beta cos beta)/pi, by bisection."""
    f = mp.mpf(f)
    lo, hi = mp.mpf(0), mp.pi
    for _ in range(mp.mp.prec + 20):
        mid = (lo + hi) / 2
        if mid - mp.sin(mid) * mp.cos(mid) - mp.pi * f > 0:
            hi = mid
        else:
            lo = mid
    return (lo + hi) / 2


def mp_weight(beta):
    """w(x) = x arccos(cot beta / sqrt(x^2 + cot^2 beta)) (loading weight, MODEL.md 4)."""
    cb = mp.cot(beta) if beta != mp.pi / 2 else mp.mpf(0)

    def w(x):
        return x * mp.acos(cb / mp.sqrt(x * x + cb * cb))

    return w


def mp_geometry(f):
    """beta, cot beta and the areas in units of L^2 from the segment-area formula."""
    beta = mp_beta(f)
    R = 1 / mp.sin(beta)
    cb = mp.cos(beta) / mp.sin(beta)
    bed = R**2 * (beta - mp.sin(beta) * mp.cos(beta))
    dead = mp.pi * cb**2 if f > 0.5 else mp.mpf(0)
    return {"beta": beta, "cot_beta": cb, "area_bed": bed, "area_dead": dead, "area_circ": bed - dead}


# ---------------------------------------------------------- float64 helpers
def np_t_of_x(x):
    x = np.abs(np.asarray(x, dtype=float))
    return -np.log((1.0 - x) * (1.0 + x))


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
    assert sol.success, sol.message
    return sol.y[0][inverse.ravel()]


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


# ------------------------------------------------------ general closure (float64)
class GeneralClosure:
    """final3 + final4 (MODEL.md section 2) for a general mixture, written from e16 directly.

    E(phi) = (aP - q) phi (1-phi) (S_a - S_b) - (aQ(phi) + q) (c_a m_a u (1-phi) - c_b (1-u) phi)
    is (A) multiplied by a(Q + P) after eliminating F with (B). E(0) = -(a S_b + q) c_a m_a u and
    E(1) = (a S_a + q) c_b (1-u): for q > -a min(S_a, S_b) and 0 < u < 1 there is exactly one root
    in (0, 1) (E is at most quadratic), found here by brentq without any root-selection logic.
    """

    def __init__(self, gamma_a, gamma_c, p=0.0, a=1.0):
        (self.g_aa, self.g_ab), (self.g_ba, self.g_bb) = gamma_a
        self.c_a, self.c_b = gamma_c
        self.p, self.a = p, a

    def parts(self, u, q):
        S_a = self.g_aa * u + self.g_ab * (1 - u)
        S_b = self.g_bb * (1 - u) + self.g_ba * u
        gam_a = self.c_a * math.exp(self.p * u) * u
        gam_b = self.c_b * (1 - u)
        return S_a, S_b, gam_a, gam_b

    def E(self, phi, u, q):
        S_a, S_b, gam_a, gam_b = self.parts(u, q)
        P = gam_a + gam_b
        Q = phi * S_a + (1 - phi) * S_b
        a = self.a
        return (a * P - q) * phi * (1 - phi) * (S_a - S_b) - (a * Q + q) * (gam_a * (1 - phi) - gam_b * phi)

    def phi(self, u, q):
        from scipy.optimize import brentq

        u = min(1.0, max(0.0, u))
        e0, e1 = self.E(0.0, u, q), self.E(1.0, u, q)
        if e0 == 0:
            return 0.0
        if e1 == 0:
            return 1.0
        if not (e0 < 0 < e1):
            return math.nan
        return brentq(self.E, 0.0, 1.0, args=(u, q), xtol=1e-17, rtol=1e-15, maxiter=200)

    def F(self, phi, u, q):
        """(B): F = (aP - q) / (a (Q + P))."""
        S_a, S_b, gam_a, gam_b = self.parts(u, q)
        P = gam_a + gam_b
        Q = phi * S_a + (1 - phi) * S_b
        return (self.a * P - q) / (self.a * (Q + P))

    def residuals(self, u, phi, F, q):
        """Scaled residuals of (B) a[F Q - (1-F) P] + q = 0 and (A) G_a phi_b - G_b phi_a = 0."""
        S_a, S_b, gam_a, gam_b = self.parts(u, q)
        a = self.a
        P = gam_a + gam_b
        Q = phi * S_a + (1 - phi) * S_b
        rB = a * (F * Q - (1 - F) * P) + q
        sB = a * (abs(F) * Q + abs(1 - F) * P) + abs(q)
        Ga = a * (F * phi * S_a - (1 - F) * gam_a)
        Gb = a * (F * (1 - phi) * S_b - (1 - F) * gam_b)
        sa = a * (abs(F) * phi * S_a + abs(1 - F) * gam_a)
        sb = a * (abs(F) * (1 - phi) * S_b + abs(1 - F) * gam_b)
        rA = Ga * (1 - phi) - Gb * phi
        # phi_b = 1 - phi_alpha is only known to ~1e-16 absolute (drumseg returns phi_alpha),
        # so allow an ulp-level perturbation of phi: the last term is that rounding floor
        # expressed at the 1e-10 level the tests ask for.
        sA = sa * (1 - phi) + sb * phi + 2.2e-5 * (abs(Ga) + abs(Gb))
        return rB / sB, rA / sA

    def profile(self, u0, side, t_eval, rtol=1e-12, atol=1e-15):
        """pred7 in t on one half (side=+1 deposition, -1 erosion) with this closure (scipy DOP853).

        Integration stops (NaN beyond) where the closure has no root in [0, 1]."""
        from scipy.integrate import solve_ivp

        t_eval = np.asarray(t_eval, dtype=float)
        ts, inverse = np.unique(t_eval, return_inverse=True)

        def q_of_t(t):
            return side * 2.0 * math.sqrt(-math.expm1(-t)) * math.exp(t)

        def rhs(t, y):
            ph = self.phi(y[0], q_of_t(t))
            return [y[0] - ph if ph == ph else 0.0]

        def lost(t, y):
            return 1.0 if self.phi(y[0], q_of_t(t)) == self.phi(y[0], q_of_t(t)) else -1.0

        lost.terminal = True
        sol = solve_ivp(rhs, (0.0, max(ts[-1], 1e-300)), [u0], method="DOP853", rtol=rtol, atol=atol,
                        t_eval=ts, events=lost)
        out = np.full(ts.shape, np.nan)
        out[: sol.y.shape[1]] = sol.y[0]
        return out[inverse.ravel()]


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
