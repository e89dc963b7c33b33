"""Small size difference (pred12-pred14) against the first-order perturbation of MODEL.md 5.

g_aa = g_bb = g_a, g_ab = g_a (1+theta), g_ba = g_a (1-theta), c_a = c_b = g_c. From (A)
and (B) (final3, final4 with e16), at first order in theta with u = Phi + theta u':
    phi' - u' = -(g_a/g_c) K0 Phi (1-Phi),   K0 = (a g_c - q) / (a g_a + q),  q = 2x/(1-x^2),
    du'/dt = u' - phi' = (g_a/g_c) K0 Phi (1-Phi),   u'(0) = 0 (half fill: u0 = Phi).
(Derivation: S_a - S_b = g_a theta, so (A) reads K g_a theta phi(1-phi) = g_c (u - phi) with
K = F/(1-F) = (aP - q)/(aQ + q) -> K0 at theta = 0.) The linear ODE is solved with scipy
(DOP853, rtol 1e-13). The nonlinear solution must approach Phi + theta u' as O(theta^2):
halving theta divides the error by ~4. (pert1/pert6/pert11 of the paper do not follow from
(A),(B): MODEL.md erratum 4; this first-order form is the oracle.)

On the erosion half K0 is singular at q = -a g_a, i.e. |x| = (sqrt(1 + (a g_a)^2) - 1)/(a g_a)
(sqrt(2) - 1 for a g_a = 1); only points inside that band are used there.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import drumseg
from drumseg.references.coordinates import np_t_of_x


def u_first_order(g_a, g_c, a, Phi, xs):
    """u'(x) from du'/dt = (g_a/g_c) K0(q(t)) Phi (1-Phi), u'(0) = 0, on each half."""
    xs = np.asarray(xs, dtype=float)
    out = np.empty(len(xs))
    for side in (+1, -1):
        m = xs >= 0 if side > 0 else xs < 0
        if not m.any():
            continue
        ts, inv = np.unique(np_t_of_x(xs[m]), return_inverse=True)

        def rhs(t, _y):
            q = side * 2.0 * math.sqrt(-math.expm1(-t)) * math.exp(t)
            return [(g_a / g_c) * (a * g_c - q) / (a * g_a + q) * Phi * (1 - Phi)]

        r = solve_ivp(rhs, (0.0, ts[-1]), [0.0], method="DOP853", rtol=1e-13, atol=1e-16, t_eval=ts)
        assert r.success, r.message
        out[m] = r.y[0][inv.ravel()]
    return out


def size_mixture(theta, g_a, g_c, a):
    if a == 1.0:
        return drumseg.Mixture.size(theta, gamma_a=g_a, gamma_c=g_c)
    return drumseg.Mixture(gamma_a=((g_a, g_a * (1 + theta)), (g_a * (1 - theta), g_a)), gamma_c=(g_c, g_c), a=a)


def erosion_band(g_a, a):
    ag = a * g_a
    return (math.sqrt(1 + ag * ag) - 1) / ag


DEPOSITION = [0.05, 0.2, 0.4, 0.6, 0.8]
CASES = [
    # g_a, g_c, a, Phi, erosion points (inside the band |x| < erosion_band)
    (1.0, 1.0, 1.0, 0.3, [-0.05, -0.2, -0.3]),
    (2.0, 0.7, 1.0, 0.4, [-0.05, -0.2, -0.4]),
    (0.6, 1.5, 1.0, 0.7, [-0.05, -0.15, -0.22]),
    (1.0, 1.0, 2.5, 0.3, [-0.05, -0.3, -0.5]),
]


@pytest.mark.parametrize("g_a,g_c,a,Phi,erosion", CASES)
def test_converges_to_first_order_as_theta_squared(g_a, g_c, a, Phi, erosion):
    """pred12-14 vs the first-order solution: e(theta) = u_alpha - (Phi + theta u') must shrink
    by a factor in (3, 5) each time theta is halved (0.04 -> 0.02 -> 0.01), on the deposition
    half and inside the erosion band. Observed ratios 3.87-4.10."""
    assert max(abs(x) for x in erosion) < erosion_band(g_a, a)
    xs = np.array(erosion + DEPOSITION)
    up = u_first_order(g_a, g_c, a, Phi, xs)
    errs = []
    for theta in (0.04, 0.02, 0.01):
        sol = drumseg.solve(size_mixture(theta, g_a, g_c, a), Phi, x=xs, rtol=1e-12)
        assert np.all(np.isfinite(sol.u_alpha)), sol.message
        errs.append(sol.u_alpha - (Phi + theta * up))
        # the first-order term really is the leading one
        assert np.all(np.abs(errs[-1]) < 0.2 * theta * np.abs(up) + 1e-12)
    errs = np.array(errs)
    for r in (errs[0] / errs[1], errs[1] / errs[2]):
        assert np.all((r > 3) & (r < 5)), dict(zip(xs, r))


def test_half_mixture_is_at_least_second_order():
    """At Phi = 1/2 the theta^2 term vanishes by the alpha <-> beta symmetry (theta -> -theta,
    Phi -> 1-Phi), so the error falls at least as fast as theta^2 (observed ratio ~8)."""
    Phi, g_a, g_c, a = 0.5, 1.0, 1.0, 1.0
    xs = np.array([-0.3, -0.2, 0.2, 0.4, 0.6, 0.8])
    up = u_first_order(g_a, g_c, a, Phi, xs)
    e = [drumseg.solve(size_mixture(th, g_a, g_c, a), Phi, x=xs, rtol=1e-12).u_alpha - (Phi + th * up)
         for th in (0.04, 0.02)]
    assert np.all(np.abs(e[0] / e[1]) > 3)


def test_first_order_phi_offset():
    """phi - u = -theta (g_a/g_c) K0 Phi(1-Phi) + O(theta^2), pointwise (from (A) and (B))."""
    Phi, g_a, g_c, theta = 0.3, 2.0, 0.7, 0.005
    xs = np.array([-0.3, -0.1, 0.1, 0.3, 0.7])
    sol = drumseg.solve(drumseg.Mixture.size(theta, gamma_a=g_a, gamma_c=g_c), Phi, x=xs, rtol=1e-12)
    q = 2 * xs / (1 - xs**2)
    K0 = (g_c - q) / (g_a + q)
    first = -theta * (g_a / g_c) * K0 * Phi * (1 - Phi)
    np.testing.assert_allclose(sol.phi_alpha - sol.u_alpha, first, rtol=0.05, atol=0)
