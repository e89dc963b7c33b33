"""Identical species (pred10): u = phi = Phi everywhere, index 0, and the validity band.

With all coefficients equal, (A) gives phi = u and pred7 gives du/dt = 0, so u = phi = Phi
exactly at every x, and the bed is perfectly mixed (index 0, lacey 1). (B) gives
F = (aP - q)/(a(Q + P)) = (1 - q)/2 for a = 1 and all gamma = 1, so 0 < F < 1 exactly where
|q| < 1, i.e. |x| < sqrt(2) - 1 (MODEL.md section 2).
"""

import math

import numpy as np
import pytest

import drumseg

RNG = np.random.default_rng(4242)
PHIS = sorted(set([float(v) for v in RNG.uniform(0.0, 1.0, 40)] + [1e-12, 0.1, 0.3, 0.5, 0.7, 0.9]))
XS = np.concatenate([drumseg.default_x(41), [0.0, 1 - 1e-15, -1 + 1e-15, 0.3, -0.3]])
SCENES = {"identical": drumseg.Mixture.identical, "surface(1)": lambda: drumseg.Mixture.surface(1.0)}
STEPPERS = ["rk8pd", "rkck", "rkf45", "rk4imp", "msbdf"]


def _assert_exactly_mixed(sol, Phi):
    assert sol.success, sol.message
    assert np.all(sol.u_alpha == Phi), np.max(np.abs(sol.u_alpha - Phi))
    assert np.all(sol.phi_alpha == Phi), np.max(np.abs(sol.phi_alpha - Phi))
    assert sol.u0 == Phi
    assert sol.phi_core == Phi and sol.phi_wall == Phi
    assert sol.index == 0.0, sol.index
    assert sol.lacey == 1.0
    assert sol.asymmetry == 0.0


@pytest.mark.parametrize("scene", SCENES)
def test_exactly_mixed_default_method(scene):
    """pred10 with the default method ("auto": the pred8 closed form with s = 1): u == phi == Phi
    bit for bit, index == 0, for 46 values of Phi (fixed seed) and x up to 1e-15 from the ends."""
    failures = []
    for Phi in PHIS:
        sol = drumseg.solve(SCENES[scene](), Phi, x=XS)
        try:
            _assert_exactly_mixed(sol, Phi)
        except AssertionError as exc:
            failures.append((Phi, sol.method, str(exc).splitlines()[0]))
    assert not failures, f"{len(failures)}/{len(PHIS)} values of Phi not exact, e.g. {failures[:3]}"


@pytest.mark.parametrize("method", STEPPERS)
def test_exactly_mixed_ode_steppers(method):
    """pred10 through the species ODE: du/dt = u - phi = 0 exactly, so every stepper must keep
    u == Phi, index == 0 and succeed (half fill), for Phi in (0.05 .. 0.95)."""
    failures = []
    for Phi in (0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.95):
        sol = drumseg.solve(drumseg.Mixture.identical(), Phi, x=XS, method=method)
        try:
            _assert_exactly_mixed(sol, Phi)
        except AssertionError as exc:
            failures.append((Phi, str(exc).splitlines()[0]))
    assert not failures, failures


@pytest.mark.parametrize("Phi", [1e-9, 1 - 1e-9])
@pytest.mark.parametrize("method", ["rk8pd", "msbdf"])
def test_extreme_mean_fraction(Phi, method):
    """Phi close to either end of (0, 1) is valid input (API.md); the trivially mixed solution
    must still be found with the ODE path (both ends, by the alpha <-> beta symmetry)."""
    sol = drumseg.solve(drumseg.Mixture.identical(), Phi, x=XS, method=method)
    _assert_exactly_mixed(sol, Phi)


@pytest.mark.parametrize("f", [0.05, 0.3, 0.7, 0.95])
def test_other_fills_closed_form(f):
    """Away from half fill the shooting must still return u0 = Phi for identical species (the
    loading is u0 int w = Phi int w): |u0 - Phi| <= rtol, index <= rtol (observed <= 1e-12)."""
    rtol = 1e-8
    for Phi in (0.1, 0.625095466604667, 0.9):
        sol = drumseg.solve(drumseg.Mixture.identical(), Phi, drum=drumseg.Drum(f), x=XS, rtol=rtol)
        assert sol.success, sol.message
        assert abs(sol.u0 - Phi) <= rtol
        assert np.all(np.abs(sol.u_alpha - Phi) <= rtol)
        assert sol.index <= rtol
        assert abs(sol.loading_residual) <= rtol


def test_validity_band_all_coefficients_one():
    """F = (1 - q)/2 and valid exactly where |x| < sqrt(2) - 1 (points kept 1e-6 from the edge)."""
    edge = math.sqrt(2) - 1
    x = np.linspace(-0.999, 0.999, 2001)
    x = x[np.abs(np.abs(x) - edge) > 1e-6]
    x = np.concatenate([x, [edge - 1e-6, edge + 1e-6, -edge + 1e-6, -edge - 1e-6]])
    for mix in (drumseg.Mixture.identical(), drumseg.Mixture(gamma_a=((1, 1), (1, 1)), gamma_c=(1, 1))):
        sol = drumseg.solve(mix, 0.4, x=x)
        np.testing.assert_array_equal(sol.valid, np.abs(x) < edge)
        q = 2 * x / ((1 - x) * (1 + x))
        np.testing.assert_allclose(sol.F, (1 - q) / 2, rtol=1e-13, atol=1e-15)
