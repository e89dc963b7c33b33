"""The closure phi_alpha(u_alpha, q) of MODEL.md section 2 (final3 + final4), written from e16.

Nothing here shares code or a root choice with the core's closure:

* :class:`GeneralClosure` takes the root of E(phi) in (0, 1) by bracketing (brentq): for
  q > -a min(S_a, S_b) and 0 < u < 1, E(0) < 0 < E(1) and E is at most quadratic, so the root
  in (0, 1) is unique and no root-selection logic is needed;
* :class:`MixtureClosure` adds the explicit form where the amplification is equal (phi does not
  depend on q there), with the capture terms scaled so that p ~ 700 stays finite;
* :func:`mp_continuation_phi` follows the root in mpmath from x = 0 (where E is linear in phi)
  out to x by small steps of ``findroot``: the check that the bracketing rule picks the branch
  continuous from the centre of the surface.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["GeneralClosure", "MixtureClosure", "explicit_phi", "mp_continuation_phi"]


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

    @property
    def equal_amplification(self) -> bool:
        """S_a == S_b at every u: the closure is explicit (E linear in phi)."""
        return self.g_aa == self.g_ba and self.g_ab == self.g_bb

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

        from .coordinates import q_of_t

        t_eval = np.asarray(t_eval, dtype=float)
        ts, inverse = np.unique(t_eval, return_inverse=True)

        def rhs(t, y):
            ph = self.phi(y[0], q_of_t(t, side))
            return [y[0] - ph if ph == ph else 0.0]

        def lost(t, y):
            return 1.0 if self.phi(y[0], q_of_t(t, side)) == self.phi(y[0], q_of_t(t, side)) else -1.0

        lost.terminal = True
        sol = solve_ivp(rhs, (0.0, max(ts[-1], 1e-300)), [u0], method="DOP853", rtol=rtol, atol=atol,
                        t_eval=ts, events=lost)
        out = np.full(ts.shape, np.nan)
        out[: sol.y.shape[1]] = sol.y[0]
        return out[inverse.ravel()]


def explicit_phi(c_a: float, c_b: float, p: float, u: float) -> float:
    """phi_alpha where the amplification is equal: c_a m u / (c_a m u + c_b (1-u)), m = e^{pu}.

    The capture terms are divided by e^{max(pu, 0)} so that no exponential overflows (p ~ 700)."""
    u = min(1.0, max(0.0, u))
    pu = p * u
    if pu > 0:
        gam, bet = c_a * u, c_b * (1.0 - u) * math.exp(-pu)
    else:
        gam, bet = c_a * math.exp(pu) * u, c_b * (1.0 - u)
    return gam / (gam + bet)


class MixtureClosure(GeneralClosure):
    """The reference closure of any mixture: :func:`explicit_phi` where the amplification is
    equal, the bracketed root of :class:`GeneralClosure` otherwise (NaN where E has no root
    in [0, 1], e.g. beyond x ~ -0.41 on the erosion half of asymmetric mixtures)."""

    @classmethod
    def of(cls, g_aa, g_ab, g_ba, g_bb, c_a, c_b, p=0.0, a=1.0) -> "MixtureClosure":
        return cls(((g_aa, g_ab), (g_ba, g_bb)), (c_a, c_b), p, a)

    def phi(self, u, q):
        if self.equal_amplification:
            return explicit_phi(self.c_a, self.c_b, self.p, u)
        return super().phi(u, q)


def mp_continuation_phi(closure: GeneralClosure, u: float, x: float, max_move: float = 0.01, dps: int = 30):
    """phi(u, q(x)) by continuation in mpmath: at x = 0 E is linear in phi (its phi^2 term is
    D q phi^2), so its one root starts the branch; ``findroot`` then follows it out to x in
    steps of t = -ln(1 - x^2), each started from the previous root and halved until the root
    moves by at most ``max_move`` (near the validity band's edge the root moves fast and the
    other root of E comes close). Independent of the bracketing rule."""
    import mpmath as mp

    with mp.workdps(dps):
        c = closure
        U = mp.mpf(u)
        S_a = c.g_aa * U + c.g_ab * (1 - U)
        S_b = c.g_bb * (1 - U) + c.g_ba * U
        gam_a = c.c_a * mp.exp(c.p * U) * U
        gam_b = c.c_b * (1 - U)
        P, D, a = gam_a + gam_b, S_a - S_b, mp.mpf(c.a)
        side = 1 if x > 0 else -1

        def E(phi, q):
            Q = phi * S_a + (1 - phi) * S_b
            return (a * P - q) * phi * (1 - phi) * D - (a * Q + q) * (gam_a * (1 - phi) - gam_b * phi)

        def root(t, start):
            q = side * 2 * mp.sqrt(-mp.expm1(-t)) * mp.exp(t)
            return mp.findroot(lambda f: E(f, q), start)

        # q = 0: E is linear in phi, E(phi) = E(0) + (E(1) - E(0)) phi
        e0, e1 = E(mp.mpf(0), 0), E(mp.mpf(1), 0)
        phi = -e0 / (e1 - e0)
        X = abs(mp.mpf(x))
        T = -mp.log((1 - X) * (1 + X))
        t, dt = mp.mpf(0), T / 16
        while t < T:
            step = min(dt, T - t)
            new = root(t + step, phi)
            if abs(new - phi) > max_move and step > T * mp.mpf(2) ** -40:
                dt = step / 2
                continue
            t, phi, dt = t + step, new, step * 2
        return phi
