"""The printed paper's errata (MODEL.md section 6), each shown numerically.

Every test compares the printed formula and the corrected one against an
independent computation from the paper's own governing equations.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import drumseg


def _final5_velocity(C, lam, x_eval):
    """final5 in its conservative form, d(R v^2)/dx = v sum(Gamma) + R C - lam R v^2, with
    vR = (1-x^2)/2 (pred2) and sum(Gamma) = -x (final3), integrated for w = R v^2 = (1-x^2) v / 2
    from just below x = -1 where v ~ sqrt(2 C (1+x)) (the regular start)."""
    x0 = -1 + 1e-10
    v0 = np.sqrt(2 * C * (1 + x0))

    def rhs(x, w):
        v = 2 * w[0] / (1 - x * x)
        R = (1 - x * x) / (2 * v)
        return [v * (-x) + R * C - lam * R * v * v]

    sol = solve_ivp(rhs, (x0, x_eval[-1]), [(1 - x0 * x0) * v0 / 2], t_eval=x_eval, rtol=1e-12, atol=1e-14,
                    method="DOP853")
    return 2 * sol.y[0] / (1 - x_eval ** 2)


def test_erratum1_pred4_exponent_is_minus_2_lam():
    """pred4 prints exp(-lam (1+x)); final5 gives exp(-2 lam (1+x))."""
    g, theta, mu, lam = 1.0, 0.6, 0.3, 0.8
    C = g * (np.sin(theta) - mu * np.cos(theta))
    x = np.linspace(-0.9, 0.9, 7)
    v_ref = _final5_velocity(C, lam, x)
    v_printed = np.sqrt(C / lam * (1 - np.exp(-lam * (1 + x))))
    sol = drumseg.solve(drumseg.Mixture.identical(), 0.5, flow=drumseg.Flow(g, theta, mu, lam), x=x)
    assert np.max(np.abs(sol.v - v_ref)) < 1e-8
    assert np.max(np.abs(v_printed - v_ref)) > 0.05  # the printed form is far off


def test_erratum2_load_with_weight_x_vanishes_for_symmetric_phi():
    """load prints int_{-1}^{1} phi x dx = Phi: identically 0 for a symmetric phi, so it cannot
    fix u0. The area weight |x| (MODEL.md section 4) gives u0 = Phi at half fill."""
    x = np.linspace(-1, 1, 4001)[1:-1]
    sol = drumseg.solve(drumseg.Mixture.surface(10), 0.3, x=x)
    assert np.max(np.abs(sol.phi_alpha - sol.phi_alpha[::-1])) < 1e-12  # symmetric
    printed = np.trapezoid(sol.phi_alpha * x, x)
    assert abs(printed) < 1e-12 and abs(printed - 0.3) > 0.29
    corrected = np.trapezoid(sol.phi_alpha * np.abs(x), x) / np.trapezoid(np.abs(x), x)
    assert abs(corrected - 0.3) < 1e-3  # trapezoid error only (the grid stops short of x = +-1)


def _profile_from_closure(phi_of_u, Phi, t):
    sol = solve_ivp(lambda _, u: [u[0] - phi_of_u(u[0])], (0, t[-1]), [Phi], t_eval=t, rtol=1e-12,
                    atol=1e-14, method="DOP853")
    return sol.y[0]


def test_erratum3_perc3_sign_of_screening():
    """perc3 prints phi = u / (u + (1-u) e^{+pu}); the screening of the large grains described in
    the text gives e^{-pu}, so that the small grains (alpha) gather in the core."""
    p, Phi = 2.0, 0.5
    t = np.linspace(0.0, 8.0, 9)
    printed = _profile_from_closure(lambda u: u / (u + (1 - u) * np.exp(p * u)), Phi, t)
    model = _profile_from_closure(lambda u: u * np.exp(p * u) / (u * np.exp(p * u) + 1 - u), Phi, t)
    x = np.sqrt(-np.expm1(-t))
    sol = drumseg.solve(drumseg.Mixture.percolation(p), Phi, x=x[1:])
    assert np.max(np.abs(sol.u_alpha - model[1:])) < 1e-7
    assert np.all(np.diff(model) < 0)   # alpha (small) depleted towards the ends
    # As printed: u_alpha rises to 1 at the ends (small grains at the ends), contrary to the text.
    assert np.all(np.diff(printed) > -1e-10) and printed[-1] > 0.999


def _first_order_size(theta, g_a, g_c, Phi, x):
    """MODEL.md section 5: phi' - u' = -(g_a/g_c) K0 Phi(1-Phi), du'/dt = u' - phi', u'(0)=0."""
    t_of_x = -np.log1p(-x * x)

    def rhs(t, up):
        xx = np.sqrt(-np.expm1(-t))
        q = 2 * xx / (1 - xx * xx)
        K0 = (g_c - q) / (g_a + q)
        return [(g_a / g_c) * K0 * Phi * (1 - Phi)]

    sol = solve_ivp(rhs, (0, t_of_x[-1]), [0.0], t_eval=t_of_x, rtol=1e-12, atol=1e-14)
    return Phi + theta * sol.y[0]


@pytest.mark.parametrize("g_c", [0.1, 10.0])
def test_erratum4_pert6_pert11_do_not_follow(g_c):
    """pert6 (smooth, g_c << g_a) and pert11 (rough, g_c >> g_a) are not the first-order solution of
    (A) and (B); the nonlinear solution follows the first-order result of MODEL.md section 5."""
    theta, Phi, g_a = 1e-3, 0.5, 1.0
    x = np.linspace(0.05, 0.95, 10)
    sol = drumseg.solve(drumseg.Mixture.size(theta, gamma_a=g_a, gamma_c=g_c), Phi, x=x, rtol=1e-11)
    first_order = _first_order_size(theta, g_a, g_c, Phi, x)
    if g_c < 1:
        printed = Phi + theta * (g_c / g_a) * Phi * (1 - Phi) * np.log1p(-x * x)   # pert6
    else:
        printed = Phi - theta * Phi * (1 - Phi) * np.log1p(-x * x)                 # pert11
    dev_first = np.max(np.abs(sol.u_alpha - first_order)) / theta
    dev_printed = np.max(np.abs(sol.u_alpha - printed)) / theta
    assert dev_first < 5e-3          # O(theta) relative agreement with the first-order theory
    assert dev_printed > 20 * dev_first


def test_general_closure_is_quadratic_not_cubic():
    """MODEL.md section 2 calls (A) x (aQ + q) a cubic in phi; Q = S_b + (S_a - S_b) phi is linear and
    P does not involve phi, so it is a quadratic: its third finite difference in phi vanishes."""
    ga = ((1.0, 1.7), (0.6, 1.2))
    c_a, c_b, p, a = 1.5, 0.8, 0.4, 1.3
    rng = np.random.default_rng(3)
    for _ in range(20):
        u, x = rng.uniform(0.05, 0.95), rng.uniform(-0.9, 0.9)
        q = 2 * x / (1 - x * x)
        Sa = ga[0][0] * u + ga[0][1] * (1 - u)
        Sb = ga[1][1] * (1 - u) + ga[1][0] * u
        P = c_a * np.exp(p * u) * u + c_b * (1 - u)

        def E(phi):
            Q = phi * Sa + (1 - phi) * Sb
            return (a * P - q) * phi * (1 - phi) * (Sa - Sb) - (a * Q + q) * (
                c_a * np.exp(p * u) * u * (1 - phi) - c_b * (1 - u) * phi)

        h = 0.25
        third = E(3 * h) - 3 * E(2 * h) + 3 * E(h) - E(0)
        second = E(2 * h) - 2 * E(h) + E(0)
        assert abs(third) < 1e-12 * (1 + abs(second))
