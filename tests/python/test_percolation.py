"""Wide size difference / percolation (perc1-perc3 as corrected by MODEL.md erratum 3).

Closure: phi = u e^{pu} / (u e^{pu} + 1 - u) (m_alpha = e^{p u}); species balance pred7 in
t = -ln(1 - x^2): du/dt = u - phi(u), u(0) = Phi at half fill. Reference: scipy solve_ivp
(DOP853, rtol 1e-13, atol 1e-16) of that ODE, written independently (drumseg.references.percolation.perc_profile),
checked once against Radau below.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import drumseg
from drumseg.references.coordinates import np_t_of_x
from drumseg.references.percolation import perc_phi, perc_phi_scalar, perc_profile

XS = np.array([-0.999999, -0.9, -0.5, -0.1, 0.0, 0.1, 0.5, 0.9, 0.999999, 1 - 1e-12])
CASES = [(3.0, 0.3), (8.0, 0.6), (-4.0, 0.5), (20.0, 0.2), (0.5, 0.9)]


def test_reference_dop853_agrees_with_lsoda():
    """The reference itself: an explicit (DOP853) and an implicit/adaptive (LSODA, exact
    Jacobian) integrator agree to 1e-10 (observed 1.3e-12)."""
    p, Phi = 8.0, 0.6
    t = np.unique(np_t_of_x(XS))
    u1 = perc_profile(p, Phi, t)

    def jac(_, y):
        u = y[0]
        e = math.exp(-p * u)
        return [[1 - e * (1 + p * u * (1 - u)) / (u + (1 - u) * e) ** 2]]

    r = solve_ivp(lambda _, y: [y[0] - perc_phi_scalar(y[0], p)], (0, t[-1]), [Phi], method="LSODA",
                  rtol=1e-12, atol=1e-16, t_eval=t, jac=jac)
    np.testing.assert_allclose(r.y[0], u1, atol=1e-10, rtol=0)


@pytest.mark.parametrize("rtol", [1e-8, 1e-10])
@pytest.mark.parametrize("p,Phi", CASES)
def test_profile_matches_scipy(p, Phi, rtol):
    """pred7 + percolation closure on both halves against scipy.

    Tolerance: absolute 100*rtol on u_alpha and phi_alpha. Observed max: 2.2e-9 at rtol 1e-8 and
    2.2e-11 at rtol 1e-10 (an earlier build: 2.1e-8 and 2.3e-9, p = -4 with msbdf).
    """
    uref = perc_profile(p, Phi, np_t_of_x(XS))
    sol = drumseg.solve(drumseg.Mixture.percolation(p), Phi, x=XS, rtol=rtol)
    assert sol.success, sol.message
    np.testing.assert_allclose(sol.u_alpha, uref, atol=100 * rtol, rtol=0)
    np.testing.assert_allclose(sol.phi_alpha, perc_phi(uref, p), atol=100 * rtol, rtol=0)
    # the closure itself, pointwise at the returned u
    np.testing.assert_allclose(sol.phi_alpha, perc_phi(sol.u_alpha, p), atol=1e-14, rtol=1e-13)
    # symmetric scene: u(-x) = u(x)
    np.testing.assert_allclose(sol.u_alpha[:4], sol.u_alpha[[8, 7, 6, 5]], atol=1e-14, rtol=0)


@pytest.mark.parametrize("p", [2.0, 8.0])
def test_small_grains_rich_in_the_core(p):
    """Erratum 3: with screening e^{+pu} the small grains alpha (p > 0) gather in the core and
    are depleted at the ends (perc3 as printed would put them at the ends)."""
    Phi = 0.4
    x = np.linspace(0, 0.999, 100)
    sol = drumseg.solve(drumseg.Mixture.percolation(p), Phi, x=x)
    ePhi = math.exp(p * Phi)
    assert sol.phi_core == pytest.approx(Phi * ePhi / (Phi * ePhi + 1 - Phi), rel=1e-14, abs=0)
    assert sol.phi_core > Phi
    assert np.all(np.diff(sol.phi_alpha) < 0)
    assert sol.phi_alpha[-1] < Phi
    assert sol.phi_wall == pytest.approx(0.0, abs=1e-12)
    # p < 0: alpha is the large species, depleted in the core and gathering at the ends
    # (phi(u) is not monotone in u then, so only the end values are checked)
    neg = drumseg.solve(drumseg.Mixture.percolation(-p), Phi, x=x)
    assert neg.phi_core < Phi
    assert np.all(np.diff(neg.u_alpha) >= -1e-12) and neg.u_alpha[-1] > Phi
    assert neg.phi_wall == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("Phi", [0.01, 0.5, 0.99])
def test_p700_does_not_overflow(Phi):
    """p = 700: e^{p u} ~ 1e304 must not overflow (the closure is evaluated scaled); the
    result is finite and agrees with the scipy reference to 1e-8 at rtol = 1e-10
    (observed 1e-13)."""
    p = 700.0
    sol = drumseg.solve(drumseg.Mixture.percolation(p), Phi, x=XS, rtol=1e-10)
    assert sol.success, sol.message
    for name in ("u_alpha", "phi_alpha", "F"):
        assert np.all(np.isfinite(getattr(sol, name))), name
    assert np.all((sol.phi_alpha >= 0) & (sol.phi_alpha <= 1))
    assert 0 <= sol.index <= 1 and math.isfinite(sol.lacey)
    uref = perc_profile(p, Phi, np_t_of_x(XS))
    np.testing.assert_allclose(sol.u_alpha, uref, atol=1e-8, rtol=0)
    np.testing.assert_allclose(sol.phi_alpha, perc_phi(uref, p), atol=1e-8, rtol=0)


def _index_reference(p, Phi):
    """index^2 = int_0^inf (phi - Phi)^2 e^{-t} dt / (Phi (1-Phi)) at half fill (MODEL.md 4, 7),
    the integral carried as a second ODE component (scipy DOP853)."""
    def rhs(t, y):
        ph = perc_phi_scalar(y[0], p)
        return [y[0] - ph, (ph - Phi) ** 2 * math.exp(-t)]

    r = solve_ivp(rhs, (0.0, 60.0), [Phi, 0.0], method="DOP853", rtol=1e-13, atol=1e-16)
    return math.sqrt(r.y[1, -1] / (Phi * (1 - Phi)))


@pytest.mark.parametrize("p,Phi", [(3.0, 0.3), (8.0, 0.6), (-4.0, 0.5)])
def test_index_matches_scipy(p, Phi):
    """index and lacey of the ODE path (carried quadratures) at rtol = 1e-9; tolerance
    relative 100*rtol. Observed <= 8e-10."""
    rtol = 1e-9
    ref = _index_reference(p, Phi)
    sol = drumseg.solve(drumseg.Mixture.percolation(p), Phi, x=[0.5], rtol=rtol)
    assert sol.success, sol.message
    assert sol.index == pytest.approx(ref, rel=100 * rtol, abs=0)
    assert sol.lacey == pytest.approx(1 - ref**2, abs=200 * rtol)
    assert abs(sol.loading_residual) <= 100 * rtol
