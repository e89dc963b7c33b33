"""Smoke tests of drumseg.benchmark (the `drumseg bench` verb): tiny configurations only,
no timing assertions (the machine is shared and timings are noise here)."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest

from drumseg import benchmark as B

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
    # the printed table and the plots work on these records
    assert "surface" in B.format_table(recs)
    pngs = B.plot_work_precision(recs, str(tmp_path / "plots"))
    assert len(pngs) == 1 and (tmp_path / "plots" / "wp_surface.png").stat().st_size > 1000


def test_run_percolation_against_scipy_reference():
    recs, _ = _tiny("percolation", ["rk8pd"])
    (d,) = [r for r in recs if r["method"] == "rk8pd"]
    assert d["error"] is not None and d["error"] < 1e-6, d
    (b,) = [r for r in recs if r["method"] == "scipy-LSODA"]
    assert b["error"] is not None and b["error"] < 1e-5, b


def test_references_agree_with_each_other():
    # the two independent reference paths (mpmath pred8; scipy DOP853 in t with our closure)
    # agree on the surface scene, where both apply
    sc = B.SCENES["surface"]
    xs = sc.x_points()
    mp_ref = B._mp_surface(10.0, sc.Phi, 0.5, xs, dps=20)
    ode_ref = B._ref_ode(sc.coefficients, sc.Phi, 0.5, xs)
    assert np.max(np.abs(mp_ref["u"] - ode_ref["u"])) < 1e-12
    assert abs(mp_ref["index"] - ode_ref["index"]) < 1e-12


def test_reference_closure_solves_A_and_B():
    # (A) Gamma_a phi_b = Gamma_b phi_a and (B) Gamma_a + Gamma_b = -x (MODEL.md section 2),
    # checked from their raw definitions for the general scene's own closure and the baseline's
    c = B.SCENES["general"].coefficients
    base = B._baseline_closure(c)
    for u in (0.05, 0.3, 0.7):
        for x in (0.0, 0.2, 0.6, 0.95, -0.1, -0.3):
            q = 2 * x / (1 - x * x)
            phi = B._ref_phi(c, u, q)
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


def test_cli_parser():
    ap = argparse.ArgumentParser(prog="drumseg")
    sub = ap.add_subparsers(dest="verb")
    B.add_parser(sub)
    ns = ap.parse_args(["bench", "--quick", "--json", "out.json"])
    assert ns.quick and ns.json == "out.json" and ns.func is B.main
