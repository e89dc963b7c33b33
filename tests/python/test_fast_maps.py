"""Size maps of a half-filled drum through the Phi interpolant (cpp/src/phi_interpolant.cpp).

With Phi as the last axis of at least ``grid.PHI_TABLE_MIN_PHI`` values, ``sweep`` lets the core
serve the size/general points of a mixture from one Chebyshev interpolant of the index in
logit(Phi). These tests hold it to a reference that shares no code with it (SciPy DOP853 on the
model's own equations: the closure (A), (B) of MODEL.md section 2 solved as a quadratic in numpy,
du/dt = u - phi in t, the bed variance as an extra component), check that the interpolant really
served the points (their nfev is 0), and that results do not depend on chunking or threads.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from drumseg import sweep
from drumseg.grid import PHI_TABLE_MIN_PHI, make_grid

RTOL = 1e-8
THETAS = [-0.95, 0.05, 0.6]
GAMMA_C = 3.0
PHI = 1.0 / (1.0 + np.exp(-np.linspace(-8.0, 8.0, PHI_TABLE_MIN_PHI)))  # beyond |logit| = 7: per point


def phi_closure(u, q, theta, gc, ga=1.0, a=1.0):
    """phi from (A) times (aQ + q) and (B) (MODEL.md section 2), p = 0, as a quadratic in phi."""
    Sa, Sb = ga * (1 + theta * (1 - u)), ga * (1 - theta * u)
    D = Sa - Sb
    gam, P = gc * u, gc * u + gc * (1 - u)
    # (aP - q) phi (1-phi) D - (a (Sb + D phi) + q) (gam (1-phi) - gc (1-u) phi) = 0, divided by 1 + q
    s = 1.0 / (1.0 + q)
    X, Y = (a * P - q) * s, (a * Sb + q) * s
    c2 = -D * X + a * D * P * s
    c1 = D * X - a * D * gam * s + Y * P
    c0 = -Y * gam
    roots = np.roots([c2, c1, c0]) if abs(c2) > 1e-300 else np.array([-c0 / c1])
    roots = roots[np.isreal(roots)].real
    inside = roots[(roots >= -1e-12) & (roots <= 1 + 1e-12)]
    assert inside.size == 1, (u, q, roots)
    return float(np.clip(inside[0], 0.0, 1.0))


def reference_index(theta, gc, Phi):
    """index = sqrt(B / (Phi (1-Phi))), B = int_0^inf (phi - Phi)^2 e^{-t} dt, u(0) = Phi (half fill)."""
    def rhs(t, y):
        q = 2.0 * np.sqrt(-np.expm1(-t)) * np.exp(t)
        phi = phi_closure(min(1.0, max(0.0, y[0])), q, theta, gc)
        return [y[0] - phi, (phi - Phi) ** 2 * np.exp(-t)]
    t_end = 45.0 + np.log(1.0 / min(Phi, 1 - Phi))
    sol = solve_ivp(rhs, (0.0, t_end), [Phi, 0.0], method="DOP853", rtol=1e-11, atol=[1e-13 * min(Phi, 1 - Phi), 1e-20])
    assert sol.success
    return float(np.sqrt(sol.y[1, -1] / (Phi * (1 - Phi))))


@pytest.fixture(scope="module")
def size_map():
    return sweep("size", theta=THETAS, gamma_c=[GAMMA_C], Phi=PHI, outputs=("index", "phi_core", "phi_wall", "nfev"),
                 rtol=RTOL, progress=False)


def test_grid_turns_the_interpolant_on_only_for_long_phi_axes():
    args = (("index",), RTOL, "auto", 200000, 1e-14)
    assert make_grid("size", {"theta": [0.1, 0.2], "Phi": PHI}, *args).phi_tables
    assert not make_grid("size", {"theta": [0.1, 0.2], "Phi": PHI[:PHI_TABLE_MIN_PHI - 1]}, *args).phi_tables
    assert not make_grid("size", {"Phi": PHI, "theta": [0.1, 0.2]}, *args).phi_tables


@pytest.mark.parametrize("theta", THETAS)
def test_index_against_scipy_reference(size_map, theta):
    """Served points to rtol (relative) against SciPy on the model's equations, ends included."""
    row = size_map.sel(theta=theta, gamma_c=GAMMA_C)
    served = row.nfev.values == 0
    np.testing.assert_array_equal(served, np.abs(np.log(PHI / (1 - PHI))) <= 7.0)  # |logit Phi| <= L = 7
    for k in (13, PHI.size // 2 + 7, PHI.size - 14):
        Phi = float(PHI[k])
        ref = reference_index(theta, GAMMA_C, Phi)
        got = float(row.index[k])
        assert abs(got - ref) <= RTOL * ref, (theta, Phi, got, ref, (got - ref) / ref)


def test_independent_of_chunks_and_threads(size_map):
    kw = dict(theta=THETAS, gamma_c=[GAMMA_C], Phi=PHI, outputs=("index", "phi_core", "phi_wall", "nfev"), rtol=RTOL,
              progress=False)
    for other in (sweep("size", workers=1, **kw), sweep("size", workers=2, chunk_size=97, **kw)):
        for v in ("index", "phi_core", "phi_wall", "nfev", "status"):
            np.testing.assert_array_equal(other[v].values, size_map[v].values)


def test_surface_map_through_the_variance_table():
    """Surface maps (p = 0) through the variance table: within rtol of pred8 (the closed-form path at
    rtol 1e-12), most points served (their nfev is a few rk8pd steps, the closed form's ~100 or more)."""
    import drumseg

    s_values, Phi = [0.2, 3.0, 40.0], np.linspace(0.02, 0.98, 17)
    ds = sweep("surface", s=s_values, Phi=Phi, outputs=("index", "phi_core", "nfev"), rtol=RTOL, progress=False)
    served = 0
    for s in s_values:
        mix = drumseg.Mixture.from_scene("surface", s=s)
        for P in Phi:
            pt = ds.sel(s=s, Phi=P)
            ref = drumseg.solve(mix, float(P), rtol=1e-12, method="closed-form", x=[0.5]).metrics()
            assert abs(float(pt.index) - ref["index"]) <= RTOL * ref["index"], (s, P, float(pt.index), ref["index"])
            assert float(pt.phi_core) == pytest.approx(ref["phi_core"], rel=1e-14)
            served += int(pt.nfev) < 60
    assert served >= len(s_values) * Phi.size // 2, served
