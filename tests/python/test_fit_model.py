"""The fit's model of a radial bin: bed-area weights and bin means against independent references.

References: the segment geometry in mpmath (drumseg.references.geometry.mp_geometry), pred8's closed form in float64
(drumseg.references.pred8.np_pred8_u, no drumseg code) and scipy's adaptive quadrature of the bin mean.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from drumseg.fitting.data import Block, FitData
from drumseg.fitting.model import bed_weight, layout, predict_many
from drumseg.references.geometry import mp_geometry
from drumseg.references.pred8 import np_pred8_u
from drumseg.registry import SCENES


def _surface_phi(s, Phi, x):
    u = np_pred8_u(s, Phi, x)
    return s * u / (1.0 + (s - 1.0) * u)


def _bins_data(edges, Phi=0.5, fill=0.5):
    lo, hi = edges[:-1], edges[1:]
    blk = Block(0, "phi_alpha", np.zeros(lo.size), np.ones(lo.size), (lo + hi) / 2, lo, hi)
    return FitData((blk,), ({"Phi": Phi, "fill": fill},))


def test_half_fill_weight_is_pi_over_2_x():
    x = np.linspace(0.01, 0.99, 50)
    np.testing.assert_allclose(bed_weight(x, 0.5), np.pi / 2 * x, rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize("fill", [0.2, 0.496, 0.5, 0.7])
def test_weight_integrates_to_the_circulating_bed_area(fill):
    # 2 int_0^1 w dx = circulating bed area / L^2 (rho d rho = L^2 x dx, arc 2 arccos(...), MODEL.md 4)
    area = 2 * quad(lambda x: float(bed_weight(np.array([x]), fill)[0]), 0, 1, epsabs=1e-13, epsrel=1e-12)[0]
    assert area == pytest.approx(float(mp_geometry(fill)["area_circ"]), rel=1e-9)


@pytest.mark.parametrize("s", [0.3, 3.0, 20.0])
def test_bin_means_match_adaptive_quadrature_of_pred8(s):
    edges = np.linspace(0.05, 0.95, 7)
    fd = _bins_data(edges)
    got = predict_many(SCENES["surface"], fd, [{"s": s, "gamma_a": 1.0, "gamma_c": 1.0, "a": 1.0}]).values[0]
    ref, centre = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        num = quad(lambda x: x * _surface_phi(s, 0.5, x)[0], lo, hi, epsrel=1e-12)[0]
        den = (hi * hi - lo * lo) / 2
        ref.append(num / den)
        centre.append(_surface_phi(s, 0.5, (lo + hi) / 2)[0])
    ref, centre = np.array(ref), np.array(centre)
    # 8 Gauss-Legendre nodes (the default): far below any measurement error (1e-3) in every bin
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-5)
    # and the bin mean is not the centre value: the average matters at this bin width
    assert np.max(np.abs(centre - ref)) > 1e-3


def test_point_values_without_edges():
    x = np.array([0.1, 0.5, 0.9])
    blk = Block(0, "phi_alpha", np.zeros(3), np.ones(3), x)
    fd = FitData((blk,), ({"Phi": 0.3, "fill": 0.5},))
    assert layout(fd).x.size == 3
    got = predict_many(SCENES["surface"], fd, [{"s": 5.0, "gamma_a": 1.0, "gamma_c": 1.0, "a": 1.0}]).values[0]
    np.testing.assert_allclose(got, _surface_phi(5.0, 0.3, x), rtol=1e-7)


def test_failed_model_point_is_flagged_not_nan():
    # size scene, gamma_c = 0.2: the closure drives u out of [0, 1] near the wall (status -9: no bed there)
    x = np.array([0.5, 0.98])
    blk = Block(0, "phi_alpha", np.zeros(2), np.ones(2), x)
    fd = FitData((blk,), ({"Phi": 0.5, "fill": 0.5},))
    good = {"theta": 0.3, "gamma_a": 1.0, "gamma_c": 1.0, "a": 1.0}
    bad = dict(good, gamma_c=0.2)
    p = predict_many(SCENES["size"], fd, [good, bad])
    assert p.ok.tolist() == [True, False]
    assert "status -9" in p.message[1]
    from drumseg.fitting.objective import FAILED_RESIDUAL, Problem, to_z

    pr = Problem(SCENES["size"], fd, ("gamma_c",), {"theta": 0.3, "gamma_a": 1.0, "a": 1.0})
    r = pr.residuals(np.array([to_z("pos", 0.2)]))
    assert np.all(np.isfinite(r)) and np.all(r == FAILED_RESIDUAL)
