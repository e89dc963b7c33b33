"""Every ODE stepper of the species ODE (pred7 in t, MODEL.md section 3) checked at its own
tolerance against the pred8 closed form of the surface scene.

References: pred8 in mpmath (40 digits) for the profile and the half-fill index (quad); at
fill 0.3 a scipy shooting on the float64 pred8 closed form (drumseg.references.pred8.surface_shooting_reference,
cross-checked against the mpmath loading integral below). Contract tested: errors of the
profile and of the metrics <= 100 * rtol, and success, at rtol = 1e-6 and 1e-9.
"""

import functools

import numpy as np
import pytest

import drumseg
from drumseg.references.pred8 import (mp_index_half_fill, mp_surface_bed_integrals, mp_surface_u,
                                      surface_shooting_reference)

METHODS = ["rk8pd", "rkck", "rkf45", "rk4imp", "msbdf", "ode-rk8pd"]
XS = np.array([-1 + 1e-12, -0.99, -0.7, -0.2, 0.0, 0.1, 0.5, 0.9, 0.999, 1 - 1e-9])
PHI = 0.3


@functools.lru_cache(maxsize=None)
def profile_ref(s):
    ref = [mp_surface_u(s, PHI, x) for x in XS]
    return np.array([float(u) for u, _ in ref]), np.array([float(p) for _, p in ref])


@functools.lru_cache(maxsize=None)
def index_ref_half(s):
    return float(mp_index_half_fill(s, PHI))


@functools.lru_cache(maxsize=None)
def fill_ref(s, f):
    return surface_shooting_reference(s, PHI, f)


def _name(method):
    return method if method.startswith("ode-") else "ode-" + method


@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
@pytest.mark.parametrize("s", [1.5, 10.0])
@pytest.mark.parametrize("method", METHODS)
def test_stepper_profile_at_its_tolerance(method, s, rtol):
    """u_alpha, phi_alpha on both halves (x up to 1e-12 from the ends) within 100*rtol of pred8.
    Observed (max error / rtol, build of 6b78352): rk8pd 0.003, rkck 0.03, rkf45 1.9, rk4imp 0.2,
    msbdf 2.9 (an earlier build reached 28 for msbdf)."""
    sol = drumseg.solve(drumseg.Mixture.surface(s), PHI, x=XS, rtol=rtol, method=method)
    assert sol.method == _name(method)
    u_ref, phi_ref = profile_ref(s)
    assert np.max(np.abs(sol.u_alpha - u_ref)) <= 100 * rtol
    assert np.max(np.abs(sol.phi_alpha - phi_ref)) <= 100 * rtol
    assert sol.success, sol.message


@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
@pytest.mark.parametrize("s", [1.5, 10.0])
@pytest.mark.parametrize("method", METHODS)
def test_stepper_metrics_half_fill(method, s, rtol):
    """index (carried quadrature) within 100*rtol (relative) of the mpmath index; the loading
    residual (u0 = Phi exactly at half fill) within 100*rtol. Observed (index error / rtol, build
    of 6b78352): <= 2 for every stepper (an earlier build reached 1.2e2 with msbdf)."""
    sol = drumseg.solve(drumseg.Mixture.surface(s), PHI, x=XS, rtol=rtol, method=method)
    assert sol.success, sol.message
    ref = index_ref_half(s)
    assert abs(sol.index - ref) <= 100 * rtol * ref, (sol.index, ref, abs(sol.index - ref) / ref / rtol)
    assert abs(sol.loading_residual) <= 100 * rtol
    assert sol.u0 == PHI


def test_fill_reference_is_right():
    """The scipy shooting reference satisfies the mpmath loading integral to 1e-12."""
    for s in (1.5, 10.0):
        u0, _ = fill_ref(s, 0.3)
        L, W, _ = mp_surface_bed_integrals(s, u0, 0.3, PHI)
        assert abs(float(L / W) - PHI) <= 1e-12


@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
@pytest.mark.parametrize("s", [1.5, 10.0])
@pytest.mark.parametrize("method", METHODS + ["closed-form"])
def test_stepper_shooting_at_fill(method, s, rtol):
    """Fill 0.3 (shooting, MODEL.md 4): u0 within 100*rtol and index within 100*rtol (relative)
    of the reference. Observed (error / rtol, build of 6b78352): <= 0.9, except rk4imp at s = 10,
    rtol = 1e-9, which fails ("the ODE integration failed"); an earlier build reached ~5e2 with
    msbdf on the index."""
    f = 0.3
    u0_ref, index_ref = fill_ref(s, f)
    sol = drumseg.solve(drumseg.Mixture.surface(s), PHI, drum=drumseg.Drum(f), x=XS, rtol=rtol, method=method)
    assert sol.success, sol.message
    assert abs(sol.u0 - u0_ref) <= 100 * rtol, (sol.u0, u0_ref, abs(sol.u0 - u0_ref) / rtol)
    assert abs(sol.index - index_ref) <= 100 * rtol * index_ref, (sol.index, index_ref,
                                                                  abs(sol.index - index_ref) / index_ref / rtol)


def test_method_names_and_auto():
    """sol.method reports the path: "ode-NAME" for steppers (both spellings), "closed-form" for
    "auto" in the surface scene, an ODE stepper for "auto" elsewhere; bad names are ValueError."""
    mix = drumseg.Mixture.surface(1.5)
    for m in ["rk8pd", "rkck", "rkf45", "rk4imp", "msbdf"]:
        assert drumseg.solve(mix, PHI, x=[0.5], method=m).method == "ode-" + m
        assert drumseg.solve(mix, PHI, x=[0.5], method="ode-" + m).method == "ode-" + m
    assert drumseg.solve(mix, PHI, x=[0.5]).method == "closed-form"
    assert drumseg.solve(mix, PHI, x=[0.5], method="auto").method == "closed-form"
    assert drumseg.solve(mix, PHI, x=[0.5], method="closed-form").method == "closed-form"
    assert drumseg.solve(drumseg.Mixture.percolation(3.0), PHI, x=[0.5]).method.startswith("ode-")
    with pytest.raises(ValueError, match="closed-form"):
        drumseg.solve(drumseg.Mixture.percolation(3.0), PHI, x=[0.5], method="closed-form")
    with pytest.raises(ValueError, match="method"):
        drumseg.solve(mix, PHI, x=[0.5], method="euler")
