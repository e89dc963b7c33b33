"""Velocity and active-layer content (pred2, pred4 corrected by MODEL.md erratum 1, final5).

Constant angle and friction: v^2 = (C/lam)(1 - exp(-2 lam (1+x))), C = g (sin theta_r - mu cos theta_r),
v^2 = 2 C (1+x) at lam = 0, evaluated in mpmath (40 digits) at the exact binary x.
R = (1 - x^2) / (2 v) (pred2: v R = (1-x^2)/2).
Composition-dependent theta_r(u), mu(u) (mixed linearly in u_alpha): final5 with pred2 gives
d(v^2)/dx = 2 C(u(x)) - 2 lam v^2, v(-1) = 0, integrated here with scipy (DOP853, rtol 1e-12)
with u(x) from an independent pred8 / percolation solution.
"""

import math

import mpmath as mp
import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

import drumseg
from drumseg.references.percolation import perc_phi_scalar
from drumseg.references.pred8 import np_pred8_u

X_POINTS = np.array([-1 + 1e-15, -1 + 1e-12, -0.999, -0.5, 0.0, 0.3, 0.9, 1 - 1e-12])


def mp_velocity(g, theta, mu, lam, x):
    with mp.workdps(40):
        C = mp.mpf(g) * (mp.sin(mp.mpf(theta)) - mp.mpf(mu) * mp.cos(mp.mpf(theta)))
        X = mp.mpf(x)
        lam = mp.mpf(lam)
        v2 = 2 * C * (1 + X) if lam == 0 else -(C / lam) * mp.expm1(-2 * lam * (1 + X))
        v = mp.sqrt(v2)
        return v, (1 - X) * (1 + X) / (2 * v)


@pytest.mark.parametrize(
    "g,theta,mu,lam",
    [(1.0, 0.6, 0.3, 0.0), (2.5, 0.7, 0.1, 1e-12), (0.3, 0.5, 0.2, 0.8), (1.0, 0.6, 0.3, 50.0),
     (1.0, 0.6, 0.3, 1e3), (4.0, 1.2, 0.0, 1e-8)],
)
def test_closed_form_velocity_and_layer_content(g, theta, mu, lam):
    """pred4 (exponent -2 lam (1+x), erratum 1) and pred2, including lam -> 0, lam = 1e3 and
    x within 1e-15 of the upper end. Relative tolerance 1e-13 on v and R (observed <= 4e-16)."""
    flow = drumseg.Flow(g, theta, mu, lam)
    assert not flow.composition_dependent
    sol = drumseg.solve(drumseg.Mixture.surface(3.0), 0.4, flow=flow, x=X_POINTS)
    assert sol.success, sol.message
    for j, x in enumerate(X_POINTS):
        v, R = mp_velocity(g, theta, mu, lam, x)
        assert sol.v[j] == pytest.approx(float(v), rel=1e-13, abs=0), x
        assert sol.R[j] == pytest.approx(float(R), rel=1e-13, abs=0), x
    # C itself
    assert flow.C(0.3) == pytest.approx(g * (math.sin(theta) - mu * math.cos(theta)), rel=1e-14, abs=0)


def test_velocity_closed_form_tiny_lambda_keeps_precision():
    """lam -> 0 limit of pred4: with lam = 1e-300 and 1+x = 1e-15 the closed form must still
    equal sqrt(2 C (1+x)) to rounding (the product 2 lam (1+x) is subnormal in double, so
    -expm1(-2 lam (1+x))/lam loses digits unless the limit is taken). Tolerance 1e-13."""
    g, theta, mu = 1.0, 0.6, 0.3
    xs = np.array([-1 + 1e-15, -1 + 1e-12, -1 + 1e-9, 0.0])
    for lam in (1e-300, 1e-200):
        sol = drumseg.solve(drumseg.Mixture.surface(3.0), 0.4, flow=drumseg.Flow(g, theta, mu, lam), x=xs)
        for j, x in enumerate(xs):
            v, R = mp_velocity(g, theta, mu, lam, x)
            assert sol.v[j] == pytest.approx(float(v), rel=1e-13, abs=0), (lam, x, sol.v[j], v)


def test_equal_pair_is_not_composition_dependent():
    """theta_r = (0.6, 0.6), mu = (0.3, 0.3) is the constant case: same closed form."""
    flow = drumseg.Flow(1.0, (0.6, 0.6), (0.3, 0.3), 0.5)
    assert not flow.composition_dependent
    assert drumseg.Flow(1.0, (0.6, 0.61), 0.3, 0.5).composition_dependent
    assert drumseg.Flow(1.0, 0.6, (0.3, 0.31), 0.5).composition_dependent
    sol = drumseg.solve(drumseg.Mixture.surface(10.0), 0.3, flow=flow, x=X_POINTS)
    for j, x in enumerate(X_POINTS):
        v, _ = mp_velocity(1.0, 0.6, 0.3, 0.5, x)
        assert sol.v[j] == pytest.approx(float(v), rel=1e-13, abs=0)


def _C_mixed(g, th, mu):
    (tha, thb), (mua, mub) = th, mu

    def C(u):
        t = tha * u + thb * (1 - u)
        m = mua * u + mub * (1 - u)
        return g * (math.sin(t) - m * math.cos(t))

    return C


def _v_reference(C, lam, u_of_x, xs):
    """final5 + pred2: d(v^2)/dx = 2 C(u(x)) - 2 lam v^2 from v(-1) = 0 (scipy DOP853)."""
    xs = np.asarray(xs)
    ref = solve_ivp(lambda x, y: [2 * C(u_of_x(x)) - 2 * lam * y[0]], (-1.0, float(xs.max())), [0.0],
                    method="DOP853", rtol=1e-12, atol=1e-18, t_eval=np.sort(xs))
    assert ref.success, ref.message
    out = np.empty(len(xs))
    out[np.argsort(xs)] = np.sqrt(ref.y[0])
    return out


def test_reference_integrator_reproduces_closed_form():
    """Sanity check of the scipy reference itself: with a constant C it must give pred4."""
    xs = np.array([-1 + 1e-9, -0.99, -0.5, 0.0, 0.7, 1 - 1e-9])
    g, th, mu, lam = 2.0, 0.6, 0.2, 0.7
    C = _C_mixed(g, (th, th), (mu, mu))
    v = _v_reference(C, lam, lambda x: 0.5, xs)
    for j, x in enumerate(xs):
        assert v[j] == pytest.approx(float(mp_velocity(g, th, mu, lam, x)[0]), rel=1e-9, abs=0)


# interior points and points near the upper end x = -1 (where v -> 0)
X_INTERIOR = np.array([-0.99, -0.7, -0.3, -1e-3, 0.0, 0.2, 0.6, 0.95, 1 - 1e-9])
X_UPPER_END = np.array([-1 + 1e-9, -1 + 1e-6])


def test_composition_dependent_flow_surface_scene():
    """theta_r(u), mu(u) mixed linearly (final5): v against scipy with u(x) from pred8.

    Relative tolerance 1e-7 at rtol = 1e-8 (the core interpolates u(t) with cubic Hermite on
    2001 nodes). Observed: <= 1e-9 in the interior, ~1e-16 near x = -1 (u -> 0 fast there).
    """
    s, Phi = 10.0, 0.3
    g, th, mu, lam = 2.0, (0.6, 0.45), (0.2, 0.3), 0.7
    flow = drumseg.Flow(g, th, mu, lam)
    assert flow.composition_dependent
    C = _C_mixed(g, th, mu)
    for u in (0.0, 0.3, 1.0):
        assert flow.C(u) == pytest.approx(C(u), rel=1e-14, abs=0)
    xs = np.concatenate([X_UPPER_END, X_INTERIOR])
    vref = _v_reference(C, lam, lambda x: float(np_pred8_u(s, Phi, x)[0]), xs)
    sol = drumseg.solve(drumseg.Mixture.surface(s), Phi, flow=flow, x=xs, rtol=1e-8)
    assert sol.success, sol.message
    np.testing.assert_allclose(sol.v, vref, rtol=1e-7, atol=0)
    np.testing.assert_allclose(sol.R, (1 - xs) * (1 + xs) / (2 * vref), rtol=1e-7, atol=0)


def _percolation_u_of_x(p, Phi):
    """u(x) of the percolation scene: du/dt = u - phi(u) in t = -ln(1-x^2), dense DOP853."""
    ur = solve_ivp(lambda t, y: [y[0] - perc_phi_scalar(y[0], p)], (0.0, 200.0), [Phi], method="DOP853",
                   rtol=1e-13, atol=1e-16, dense_output=True)

    def u_of_x(x):
        ax = abs(x)
        t = 200.0 if ax >= 1 else min(200.0, -math.log((1 - ax) * (1 + ax)))
        return float(ur.sol(t)[0])

    return u_of_x


@pytest.mark.parametrize("where", ["interior", "upper_end"])
def test_composition_dependent_flow_percolation_scene(where):
    """final5 with theta_r(u), mu(u) in the percolation scene (u from the species ODE path).

    Tolerance: relative 1e-6 on v and R at rtol = 1e-10. Observed: <= 2e-10 in the interior;
    near the upper end (x = -1 + 1e-9, -1 + 1e-6), where u(x) decays only algebraically in t
    and v^2 -> 0, the core's error is ~3e-5 relative at any rtol (confirmed by a third method:
    quadrature of v^2 = int 2 C(u) e^{-2 lam (x-x')} dx' in ln(1+x')).
    """
    p, Phi = 4.0, 0.4
    g, th, mu, lam = 1.5, (0.55, 0.7), (0.25, 0.15), 2.0
    C = _C_mixed(g, th, mu)
    u_of_x = _percolation_u_of_x(p, Phi)
    xs = X_INTERIOR if where == "interior" else X_UPPER_END
    vref = _v_reference(C, lam, u_of_x, xs)
    if where == "upper_end":  # independent check of the reference near x = -1
        for j, x in enumerate(xs):
            e1 = 1 + x

            def f(z):
                e = math.exp(z)
                return 2 * C(u_of_x(-1 + e)) * math.exp(-2 * lam * (e1 - e)) * e

            v2 = quad(f, math.log(e1) - 150, math.log(e1), epsabs=0, epsrel=1e-10, limit=500)[0]
            assert vref[j] == pytest.approx(math.sqrt(v2), rel=1e-8, abs=0)
    sol = drumseg.solve(drumseg.Mixture.percolation(p), Phi, flow=drumseg.Flow(g, th, mu, lam), x=xs, rtol=1e-10)
    assert sol.success, sol.message
    np.testing.assert_allclose(sol.v, vref, rtol=1e-6, atol=0)
    np.testing.assert_allclose(sol.R, (1 - xs) * (1 + xs) / (2 * vref), rtol=1e-6, atol=0)
