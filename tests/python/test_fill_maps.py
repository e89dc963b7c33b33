"""Maps of a drum not half full served by the fill interpolant (docs/methods.md, issue 12).

``solve_batch(fill_tables=True)`` serves points at fill != 1/2 from one interpolant in logit(u0)
per mixture and fill, without shooting. Checked here:

* served points against independent references: SciPy DOP853 with the references' own closure
  and geometry (percolation, at the extremes of Phi and fill), the surface scene's pred8 shooting
  by SciPy quad and brentq; over every scene (surface, percolation p > 0 and < 0, size, general)
  at fill 0.05, 0.15, 0.8, 0.95 and Phi from 0.001 to 0.999 against the per-point path at rtol
  1e-12 (itself checked against the two references above here and in test_honesty_core.py);
* served points carry status 0 and nfev 0; the rest are the per-point path's, bit for bit and
  status for status (p < 0 with Phi > 1/2, identical species, half fill, outputs it cannot give);
* results identical whatever the chunking of a sweep and the number of workers;
* the flag is a property of the map (Phi the last axis with >= 200 values).
"""

from __future__ import annotations

import functools
import itertools

import numpy as np
import pytest

import drumseg
from drumseg import _core, grid as grid_mod
from drumseg.references.closure import MixtureClosure
from drumseg.references.ode import ode_reference
from drumseg.references.pred8 import surface_shooting_reference

OUTS = ["index", "lacey", "u0", "phi_core", "phi_wall", "nfev"]
NAMES = ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "p", "a")

MIXTURES = {
    "surface s=3": (1, 1, 1, 1, 3.0, 1, 0.0, 1),
    "percolation p=0.05": (1, 1, 1, 1, 1, 1, 0.05, 1),
    "percolation p=10": (1, 1, 1, 1, 1, 1, 10.0, 1),
    "percolation p=-3": (1, 1, 1, 1, 1, 1, -3.0, 1),
    "size theta=0.8": (1, 1.8, 0.2, 1, 1, 1, 0.0, 1),
    "size theta=-0.5": (1, 0.5, 1.5, 1, 1, 1, 0.0, 1),
    "general": (1.2, 0.9, 1.1, 0.8, 2.0, 0.5, 0.0, 1.3),
    "general p=1": (1.2, 0.9, 1.1, 0.8, 2.0, 0.5, 1.0, 1.3),
}
FILLS = (0.05, 0.15, 0.8, 0.95)
PHIS = (0.001, 0.01, 0.2, 0.5, 0.51, 0.8, 0.99, 0.999)


def _columns(mix, fills, phis):
    rows = list(itertools.product(fills, phis))
    cols = {k: np.full(len(rows), float(v)) for k, v in zip(NAMES, mix)}
    cols["fill"] = np.array([r[0] for r in rows])
    cols["Phi"] = np.array([r[1] for r in rows])
    return cols


def _served(r):
    return (r["status"] == 0) & (r["nfev"] == 0)


def _one(mix, fill, Phi, rtol=1e-8):
    r = _core.solve_batch(_columns(mix, [fill], [Phi]), OUTS, rtol=rtol, workers=1, fill_tables=True)
    assert _served(r)[0], (mix, fill, Phi, r["status"][0], r["nfev"][0])
    return {k: float(r[k][0]) for k in OUTS}


@pytest.mark.parametrize("mix, fill, Phi", [
    ((1, 1, 1, 1, 1, 1, 10.0, 1), 0.15, 0.99),  # the target map's scene, labels exchanged
    ((1, 1, 1, 1, 1, 1, 1.0, 1), 0.95, 0.001),  # a trace of alpha, dead core
])
def test_percolation_against_scipy_dop853(mix, fill, Phi):
    rtol = 1e-8
    ref = ode_reference(MixtureClosure.of(*mix), Phi, fill, [0.5], rtol=1e-11)
    r = _one(mix, fill, Phi, rtol)
    m = min(Phi, 1 - Phi)
    assert abs(r["index"] - ref["index"]) <= rtol, (r["index"], ref["index"])
    assert abs(r["u0"] - ref["u0"]) <= 2 * rtol * m, (r["u0"], ref["u0"])
    assert r["lacey"] == 1 - r["index"] ** 2


@pytest.mark.parametrize("s, fill, Phi", [(3.0, 0.05, 0.001), (3.0, 0.95, 0.999), (0.2, 0.15, 0.5),
                                          (30.0, 0.8, 0.01), (30.0, 0.15, 0.99)])
def test_surface_against_pred8_shooting(s, fill, Phi):
    rtol = 1e-8
    u0, index = surface_shooting_reference(s, Phi, fill)
    r = _one((1, 1, 1, 1, s, 1, 0.0, 1), fill, Phi, rtol)
    m = min(Phi, 1 - Phi)
    assert abs(r["index"] - index) <= rtol, (r["index"], index)
    assert abs(r["u0"] - u0) <= 2 * rtol * m, (r["u0"], u0)
    # phi_core = phi(u0) of pred8, phi_wall: the surface scene's wall limit (0 for s > 1, 1 for s < 1)
    assert abs(r["phi_core"] - s * u0 / (1 + (s - 1) * u0)) <= 10 * rtol * m
    assert r["phi_wall"] == (0.0 if s > 1 else 1.0)


@functools.lru_cache(maxsize=None)
def _per_point_1e12(name):
    return _core.solve_batch(_columns(MIXTURES[name], FILLS, PHIS), OUTS, rtol=1e-12, workers=2)


@pytest.mark.parametrize("rtol", [1e-6, 1e-8, 1e-10])
def test_every_scene_against_the_per_point_path_at_1e_12(rtol):
    """Served points within rtol (index) and 10 rtol min(Phi, 1-Phi) (u0, phi_core, phi_wall) of
    the per-point path at rtol 1e-12; most points are served; the rest are that path's own."""
    served_total = total = 0
    for name, mix in MIXTURES.items():
        cols = _columns(mix, FILLS, PHIS)
        r = _core.solve_batch(cols, OUTS, rtol=rtol, workers=2, fill_tables=True)
        ref = _per_point_1e12(name)
        served = _served(r)
        ok = served & (ref["status"] >= 0)
        m = np.minimum(cols["Phi"], 1 - cols["Phi"])
        for k, scale in (("index", 1.0), ("lacey", 1.0), ("u0", 10 * m), ("phi_core", 10 * m), ("phi_wall", 10 * m)):
            err = np.abs(r[k] - ref[k]) / (rtol * scale)
            bad = np.flatnonzero(ok & ~(err <= 1.0))
            assert bad.size == 0, (name, k, [(cols["fill"][i], cols["Phi"][i], r[k][i], ref[k][i]) for i in bad[:3]])
        served_total += served.sum()
        total += served.size
    assert served_total >= 0.85 * total, (served_total, total)


def test_points_not_served_are_the_per_point_path():
    """Not served: p < 0 with Phi > 1/2 (no label exchange: the upper side stalls), identical
    species (no segregation to interpolate), half fill, and outputs it cannot give; such points
    are the per-point path's bit for bit, statuses included."""
    for mix in [(1, 1, 1, 1, 1, 1, -3.0, 1), (1, 1, 1, 1, 1, 1, 0.0, 1), (1, 1.3, 0.7, 1, 1, 1, 0.0, 1)]:
        cols = _columns(mix, (0.15, 0.5, 0.95), PHIS)
        a = _core.solve_batch(cols, OUTS, rtol=1e-8, workers=2, fill_tables=True)
        b = _core.solve_batch(cols, OUTS, rtol=1e-8, workers=2)
        alone = ~_served(a) | (cols["fill"] == 0.5)
        for k in OUTS + ["status"]:
            np.testing.assert_array_equal(a[k][alone], b[k][alone])
        assert not _served(a)[cols["fill"] == 0.5].any() or mix[1] == 1.0  # half fill: never this path
    # identical species: nothing served (M2 = 0; the per-point path's closed form reports nfev 0 too)
    cols = _columns((1, 1, 1, 1, 1, 1, 0.0, 1), (0.15,), PHIS)
    a = _core.solve_batch(cols, OUTS, rtol=1e-8, workers=1, fill_tables=True)
    b = _core.solve_batch(cols, OUTS, rtol=1e-8, workers=1)
    for k in OUTS + ["status"]:
        np.testing.assert_array_equal(a[k], b[k])
    # outputs the interpolant cannot give: every point per point, bitwise
    cols = _columns(MIXTURES["percolation p=10"], (0.15,), PHIS)
    with_res = ["index", "u0", "loading_residual", "nfev"]
    a = _core.solve_batch(cols, with_res, rtol=1e-8, workers=1, fill_tables=True)
    b = _core.solve_batch(cols, with_res, rtol=1e-8, workers=1)
    for k in with_res + ["status"]:
        np.testing.assert_array_equal(a[k], b[k])
    assert (a["nfev"] > 0).all()


def test_bad_points_keep_their_status():
    cols = _columns(MIXTURES["percolation p=10"], (0.15,), (0.2, 0.3))
    cols["fill"][1] = 1.5
    cols["g_aa"] = cols["g_aa"].copy()
    a = _core.solve_batch(cols, OUTS, rtol=1e-8, workers=1, fill_tables=True)
    b = _core.solve_batch(cols, OUTS, rtol=1e-8, workers=1)
    assert a["status"][1] == b["status"][1] < 0
    assert np.isnan(a["index"][1])
    assert _served(a)[0]


def _sweep(chunk_size, workers, n_phi=200):
    return drumseg.sweep("percolation", p=np.linspace(0.0, 10.0, 3), fill=[0.15, 0.8],
                         Phi=np.linspace(0.01, 0.99, n_phi), outputs=("index", "u0", "phi_core", "phi_wall", "nfev"),
                         rtol=1e-8, chunk_size=chunk_size, workers=workers, progress=False)


def test_sweep_turns_it_on_and_chunking_and_workers_change_nothing():
    ref = _sweep(1 << 16, 1)
    assert (ref["nfev"].values == 0).mean() > 0.7  # served (p = 0 is the identical scene: per point)
    for chunk_size, workers in ((97, 2), (333, 1)):
        ds = _sweep(chunk_size, workers)
        for k in ("index", "u0", "phi_core", "phi_wall", "nfev", "status"):
            np.testing.assert_array_equal(ds[k].values, ref[k].values, err_msg=f"{k} {chunk_size} {workers}")


def test_the_flag_is_a_property_of_the_map():
    def g(phi_n, last="Phi"):
        axes = {"p": np.linspace(0, 10, 3), "Phi": np.linspace(0.01, 0.99, phi_n)}
        if last != "Phi":
            axes = {"Phi": axes["Phi"], "p": axes["p"]}
        return grid_mod.make_grid("percolation", {**axes, "fill": 0.15}, outputs=("index",), rtol=1e-8,
                                  method="auto", nmax=200000, hmin=1e-14)
    assert g(grid_mod.FILL_TABLE_MIN_PHI).fill_tables
    assert not g(grid_mod.FILL_TABLE_MIN_PHI - 1).fill_tables
    assert not g(grid_mod.FILL_TABLE_MIN_PHI, last="p").fill_tables


def test_interpolant_diagnostics_and_work_counter():
    before = _core.fill_interpolant_evaluations()
    d = _core._fill_interpolant(_core.Mixture(1, 1, 1, 1, 1, 1, p=10.0), 0.15, 1e-8, True)
    assert d["usable"] and 16 <= d["degree"] <= 128
    assert d["tail_g"] <= 0.25e-8 and d["tail_r"] <= 0.5e-8
    assert d["y_low"] < -7 and d["y_high"] > 0
    assert _core.fill_interpolant_evaluations() - before == d["nfev"] > 0
    with pytest.raises(ValueError, match="fill"):
        _core._fill_interpolant(_core.Mixture(1, 1, 1, 1, 1, 1, p=10.0), 1.5, 1e-8, True)
