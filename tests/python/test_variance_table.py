"""Percolation maps of a half-filled drum through the variance table (cpp/src/variance_table.cpp).

The table replaces the per-point ODE by one ODE per mixture, dB/du0 = g - B/g, from the
half-fill identity (MODEL.md section 4). These tests hold it to references that share no code
with it: the quadrature in y = logit(u) of drumseg.references.percolation.perc_reference
(SciPy DOP853), and, for mixtures with an interior fixed point, a SciPy integration of the model's
equations. They also check that the table really served the points (its nfev is a few steps per
point), so that a silent fall-back to the per-point path cannot pass for the table.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from scipy.integrate import solve_ivp

from drumseg import sweep
from drumseg.references.percolation import perc_reference

RTOL = 1e-8
TABLE_NFEV = 200  # the table's per-point work is a few rk8pd steps (13 evaluations each); alone a point takes > 200

P_VALUES = [0.05, 0.3, 2.0, 10.0, 50.0, 300.0, 700.0]
# 16 values on the last axis: sweep() uses the table for such maps (sweep.VARIANCE_TABLE_MIN_PHI)
PHI_VALUES = [0.002, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.98, 0.999]


@pytest.fixture(scope="module")
def perc_map():
    return sweep("percolation", p=P_VALUES, Phi=PHI_VALUES, outputs=("index", "phi_core", "phi_wall", "u0", "nfev"),
                 rtol=RTOL, progress=False)


@pytest.mark.parametrize("p", P_VALUES)
def test_index_against_quadrature_reference(perc_map, p):
    """Index to 10 rtol (relative) against the y-quadrature, at every Phi, served or not."""
    for Phi in PHI_VALUES:
        got = float(perc_map.index.sel(p=p, Phi=Phi))
        _, ref = perc_reference(p, Phi, [])
        assert abs(got - ref) <= 10 * RTOL * ref + 1e-14, (p, Phi, got, ref)


def test_table_serves_most_points(perc_map):
    nfev = perc_map.nfev.values
    served = nfev < TABLE_NFEV
    # Too stiff for the table (w/|g| > 200: u0 near 0 at small p, u0 near 1): those fall back.
    assert served.mean() >= 0.6, nfev
    inner = slice(PHI_VALUES.index(0.02), PHI_VALUES.index(0.7) + 1)
    assert served[P_VALUES.index(2.0):, inner].all(), nfev


def test_other_metrics_are_the_closed_forms(perc_map):
    """phi_core = phi(Phi), phi_wall = phi at the wall limit (0 for p > 0), u0 = Phi exactly."""
    for p in P_VALUES:
        for Phi in PHI_VALUES:
            pt = perc_map.sel(p=p, Phi=Phi)
            assert float(pt.u0) == Phi
            assert float(pt.phi_wall) == 0.0
            m = math.exp(p * Phi)
            phi = Phi * m / (Phi * m + 1 - Phi) if p * Phi < 700 else 1.0
            assert abs(float(pt.phi_core) - phi) <= 1e-15, (p, Phi)


def _equal_amplification_reference(c_a, c_b, p, Phi, t_end=60.0):
    """Index at half fill from the model's equations alone (SciPy, no drumseg code): pred7 in t,
    du/dt = u - phi, phi = c_a e^{pu} u / (c_a e^{pu} u + c_b (1-u)) (MODEL.md section 2), with
    the bed integral int (phi - Phi)^2 e^{-t} dt carried along (DOP853, rtol 1e-12); past
    t_end = 60 the weight e^{-t} < 1e-26 leaves nothing."""
    def phi(u):
        m = c_a * math.exp(p * u) * u
        return m / (m + c_b * (1 - u))

    def rhs(_, y):
        f = phi(y[0])
        return [y[0] - f, (f - Phi) ** 2 * math.exp(-_)]

    sol = solve_ivp(rhs, (0.0, t_end), [Phi, 0.0], method="DOP853", rtol=1e-12, atol=[1e-15, 1e-20])
    assert sol.success, sol.message
    return math.sqrt(sol.y[1, -1] / (Phi * (1 - Phi)))


@pytest.mark.parametrize("c_a, c_b, p", [(1.0, 3.0, 2.0), (1.0, 1.5, 10.0), (0.2, 1.0, 5.0)])
def test_interior_fixed_point_both_sides_against_independent_integration(c_a, c_b, p):
    """c_a e^{p u*} = c_b: a stable interior fixed point u*, approached from above and from
    below; the table on each side against an integration of the model's equations by SciPy,
    and phi_wall = phi(u*) = u*."""
    u_star = math.log(c_b / c_a) / p
    Phi = np.concatenate([np.linspace(0.03, 0.97, 16), [u_star - 0.05, u_star + 0.05]])
    Phi = np.sort(Phi[(Phi > 0) & (Phi < 1)])
    assert Phi.size >= 16
    ds = sweep("general", c_a=c_a, c_b=c_b, p=p, Phi=Phi, outputs=("index", "phi_wall", "nfev"), rtol=RTOL,
               progress=False)
    served = 0
    for k, ph in enumerate(Phi):
        ref = _equal_amplification_reference(c_a, c_b, p, float(ph))
        got = float(ds.index.values[k])
        assert abs(got - ref) <= 10 * RTOL * ref + 1e-14, (ph, got, ref)
        assert abs(float(ds.phi_wall.values[k]) - u_star) <= 1e-12, ph
        served += int(ds.nfev.values[k] < TABLE_NFEV)
    assert served >= len(Phi) // 2, ds.nfev.values
