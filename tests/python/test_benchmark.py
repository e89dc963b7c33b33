"""Smoke tests of drumseg.benchmark (the `drumseg bench` verb): tiny configurations only,
no timing assertions (the machine is shared and timings are noise here); and checks of the
benchmark's independent references (drumseg.references) against each other and the raw equations."""

from __future__ import annotations

import json
import math

import matplotlib
import numpy as np
import pytest

from drumseg import benchmark as B
from drumseg.benchmark.baseline import _baseline_closure
from drumseg.references.closure import mp_continuation_phi
from drumseg.references.coordinates import q_of_t
from drumseg.references.ode import ode_reference
from drumseg.references.pred8 import surface_reference

KEYS = {"scene", "method", "rtol", "error", "seconds_per_point", "baseline_seconds_per_point", "nfev"}


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    # references are cached on disk: keep the tests' cache out of the user's home
    monkeypatch.setenv("DRUMSEG_BENCH_CACHE", str(tmp_path / "refs.json"))


def _tiny(scene, methods, tmp_path=None):
    path = None if tmp_path is None else str(tmp_path / "wp.json")
    recs = B.run(quick=True, json_path=path, _scenes=[scene], _rtols=[1e-8], _methods=methods,
                 _baselines=["LSODA"], _target=0.005, _repeats=1, _log=lambda msg: None)
    return recs, path


def test_run_surface_records_and_accuracy(tmp_path):
    recs, path = _tiny("surface", ["closed-form", "rk8pd"], tmp_path)
    assert {r["method"] for r in recs} == {"closed-form", "rk8pd", "scipy-LSODA"}
    for r in recs:
        assert KEYS <= set(r), r
        assert r["scene"] == "surface" and r["rtol"] == 1e-8
        assert r["seconds_per_point"] > 0 and r["baseline_seconds_per_point"] > 0
    for r in recs:
        if not r["method"].startswith("scipy-"):
            assert r["success"], r
            assert r["error"] is not None and r["error"] < 1e-6, r   # against the mpmath reference
            assert r["nfev"] > 0
    with open(path) as fh:
        data = json.load(fh)
    assert [r["method"] for r in data["records"]] == [r["method"] for r in recs]
    assert data["meta"]["references"]["surface"]["kind"].startswith("mpmath")
    # the printed table and the plots work on these records, leaving matplotlib's backend alone
    assert "surface" in B.format_table(recs)
    backend = dict.__getitem__(matplotlib.rcParams, "backend")
    pngs = B.plot_work_precision(recs, str(tmp_path / "plots"))
    assert len(pngs) == 1 and (tmp_path / "plots" / "wp_surface.png").stat().st_size > 1000
    assert dict.__getitem__(matplotlib.rcParams, "backend") == backend


def test_run_percolation_against_scipy_reference():
    recs, _ = _tiny("percolation", ["rk8pd"])
    (d,) = [r for r in recs if r["method"] == "rk8pd"]
    assert d["error"] is not None and d["error"] < 1e-6, d
    (b,) = [r for r in recs if r["method"] == "scipy-LSODA"]
    assert b["error"] is not None and b["error"] < 1e-5, b


def test_references_agree_with_each_other():
    # the two independent reference paths (mpmath pred8; scipy DOP853 in t with the references'
    # closure) agree on the surface scene, where both apply
    case = B.CASES["surface"]
    xs = case.x_points()
    mp_ref = surface_reference(10.0, case.Phi, 0.5, xs, dps=20)
    ode_ref = ode_reference(case.closure, case.Phi, 0.5, xs)
    assert np.max(np.abs(mp_ref["u"] - ode_ref["u"])) < 1e-12
    assert abs(mp_ref["index"] - ode_ref["index"]) < 1e-12


def test_reference_closure_solves_A_and_B():
    # (A) Gamma_a phi_b = Gamma_b phi_a and (B) Gamma_a + Gamma_b = -x (MODEL.md section 2),
    # checked from their raw definitions for the general case's reference closure and the baseline's
    case = B.CASES["general"]
    c, closure = case.coefficients, case.closure
    base = _baseline_closure(c)
    for u in (0.05, 0.3, 0.7):
        for x in (0.0, 0.2, 0.6, 0.95, -0.1, -0.3):
            q = 2 * x / (1 - x * x)
            phi = closure.phi(u, q)
            assert 0 <= phi <= 1
            assert abs(base(u, q) - phi) < 1e-12
            Sa = c.g_aa * u + c.g_ab * (1 - u)
            Sb = c.g_ba * u + c.g_bb * (1 - u)
            m = math.exp(c.p * u)
            P = c.c_a * m * u + c.c_b * (1 - u)
            Q = phi * Sa + (1 - phi) * Sb
            F = (c.a * P - q) / (c.a * (Q + P))
            Ga = c.a * (F * phi * Sa - (1 - F) * c.c_a * m * u)
            Gb = c.a * (F * (1 - phi) * Sb - (1 - F) * c.c_b * (1 - u))
            assert abs(Ga * (1 - phi) - Gb * phi) < 1e-12 * (1 + abs(q))
            assert abs(Ga + Gb + q) < 1e-12 * (1 + abs(q))


@pytest.mark.parametrize("name", ["size", "general"])
def test_reference_root_is_the_branch_continuous_from_the_centre(name):
    # the reference closure takes the root of E in (0, 1) by bracketing; followed from x = 0
    # (where E is linear in phi) by mpmath continuation, the root is the same, at the case's
    # own profile points on both halves (the erosion half out to x = -0.35) and at the wall
    case = B.CASES[name]
    closure = case.closure
    for x in (-0.35, -0.1, 0.2, 0.6, 0.9, 0.99999):
        t = -math.log((1 - abs(x)) * (1 + abs(x)))
        q = q_of_t(t, 1 if x > 0 else -1)
        for u in (0.05, 0.3, 0.7, 0.95):
            ref = mp_continuation_phi(closure, u, x)
            assert abs(closure.phi(u, q) - float(ref)) < 1e-13 * (1 + float(ref)), (x, u)


def test_cli_parser():
    from drumseg.cli import bench
    from drumseg.cli.common import Parser

    ap = Parser(prog="drumseg")
    sub = ap.add_subparsers(dest="verb")
    bench.register(sub)
    ns = ap.parse_args(["bench", "--quick", "--json", "out.json", "--scenes", "surface", "size"])
    assert ns.quick and ns.json == "out.json" and ns.scenes == ["surface", "size"] and ns.func is bench.run
    ns.scenes = ["no-such-case"]
    with pytest.raises(ValueError, match="no-such-case"):
        bench.run(ns)
