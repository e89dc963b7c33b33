"""Binding-level checks of the thick-layer core (_core.thick_solve, thick_batch): refusals as
ValueError naming the parameter, the outputs' shapes, Lambda = 0 giving c = Phi, the areas against
the closed-form segment area, the batch equal to single solves whatever the thread count."""

import math

import numpy as np
import pytest

from drumseg import _core

GRID = dict(nx=24, neta=8)


def segment_area(fill):
    g = _core.fill_geometry(fill)
    d = g["cot_beta"]
    R2 = 1 + d * d
    return R2 * math.acos(d / math.sqrt(R2)) - d


@pytest.mark.parametrize("kwargs, name", [
    (dict(eps=0.6), "eps"), (dict(eps=0.0), "eps"), (dict(Lambda=-0.1), "Lambda"), (dict(Pe=0.0), "Pe"),
    (dict(Phi=1.0), "Phi"), (dict(fill=0.0), "fill"), (dict(Pe=math.nan), "Pe"), (dict(nx=7), "nx"),
    (dict(neta=1), "neta"), (dict(tol=1.0), "tol"), (dict(x=np.array([0.1])), "x"), (dict(x=np.array([1.5])), "x"),
])
def test_refusals_are_value_errors_naming_the_parameter(kwargs, name):
    args = dict(eps=0.36, Lambda=1.0, Pe=10.0, Phi=0.5, fill=0.5)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        _core.thick_solve(**args)


def test_outputs_and_shapes():
    r = _core.thick_solve(0.36, 1.0, 6.5, 0.5, 0.496, **GRID)
    assert r["success"] and r["status"] == 0 and r["message"] == "success"
    assert r["c"].shape == (24, 8) and r["x_layer"].shape == (24,) and r["eta"].shape == (8,)
    assert r["x"].shape == r["phi_alpha"].shape == (12,)
    assert np.all(np.diff(r["x"]) > 0) and r["x"][0] >= r["x_min"] and r["x"][-1] <= 1
    assert r["x_dep"].shape == r["c_dep"].shape == (12,)
    assert r["r_inner"].shape == (0,) and r["r_core"] == 0.0
    assert 0 < r["index"] < 1 and math.isclose(r["lacey"], 1 - r["index"] ** 2)
    assert r["inventory_error"] < 1e-12
    x = np.linspace(r["x_min"], 1.0, 7)
    assert _core.thick_solve(0.36, 1.0, 6.5, 0.5, 0.496, x=x, **GRID)["phi_alpha"].shape == (7,)


@pytest.mark.parametrize("fill", [0.1, 0.496, 0.9])
def test_lambda_zero_is_uniform_and_areas_add_up(fill):
    r = _core.thick_solve(0.05, 0.0, 10.0, 0.3, fill, **GRID)
    assert r["success"]
    assert np.max(np.abs(r["c"] - 0.3)) < 1e-14 and np.max(np.abs(r["phi_alpha"] - 0.3)) < 1e-14
    a = r["areas"]
    assert abs(a["layer"] + a["bed"] + a["core"] - segment_area(fill)) < 1e-13 * segment_area(fill)
    if fill > 0.5:  # the dead core at Phi: r_core = -d - eps (THICK_LAYER.md 3)
        d = _core.fill_geometry(fill)["cot_beta"]
        assert math.isclose(r["r_core"], -d - 0.05, rel_tol=1e-12)
        assert math.isclose(a["core"], math.pi * r["r_core"] ** 2, rel_tol=1e-12)


def test_failure_has_nan_outputs():
    # The Newton iteration limit cannot be set from Python; a tolerance of 1e-14 on a coarse strongly
    # segregated point is either met or reported: never a success with a larger residual.
    r = _core.thick_solve(0.36, 3.0, 30.0, 0.5, 0.496, tol=1e-14, **GRID)
    if r["success"]:
        assert r["residual"] <= 1e-14
    else:
        assert math.isnan(r["index"]) and np.all(np.isnan(r["phi_alpha"]))


def test_batch_equals_single_solves_whatever_the_threads():
    rng = np.random.default_rng(3)
    n = 12
    cols = dict(eps=np.full(n, 0.3), Lambda=rng.uniform(0.1, 3, n), Pe=rng.uniform(1, 20, n),
                Phi=rng.uniform(0.2, 0.8, n), fill=rng.uniform(0.3, 0.7, n))
    cols["Lambda"][3] = -1.0  # refused point: status -7, NaN
    outs = ["index", "phi_wall", "index_drum", "newton_iterations"]
    one = _core.thick_batch(**cols, outputs=outs, threads=1, **GRID)
    two = _core.thick_batch(**cols, outputs=outs, threads=2, **GRID)
    assert one["status"][3] == -7 and math.isnan(one["index"][3])
    for name in outs:
        np.testing.assert_array_equal(one[name], two[name])
    ok = [i for i in range(n) if one["status"][i] >= 0]
    assert len(ok) >= 6
    for i in ok[:3]:
        r = _core.thick_solve(*(cols[k][i] for k in ["eps", "Lambda", "Pe", "Phi", "fill"]), **GRID)
        assert r["index"] == one["index"][i] and r["phi_wall"] == one["phi_wall"][i]
    with pytest.raises(ValueError, match="outputs"):
        _core.thick_batch(**cols, outputs=["nope"])
    with pytest.raises(ValueError, match="same length"):
        _core.thick_batch(cols["eps"][:3], cols["Lambda"], cols["Pe"], cols["Phi"], cols["fill"])


def _serpentine_map(n_lambda, n_pe, eps=0.36, Phi=0.5, fill=0.496):
    """A (Lambda, Pe) map walked along neighbours (every other row reversed), as columns."""
    L, P = np.meshgrid(np.logspace(-0.5, 0.7, n_lambda), np.logspace(0.3, 1.6, n_pe), indexing="ij")
    P[1::2] = P[1::2, ::-1]
    n = L.size
    return dict(eps=np.full(n, eps), Lambda=L.ravel(), Pe=P.ravel(), Phi=np.full(n, Phi), fill=np.full(n, fill))


def test_batch_warm_starts_give_the_cold_roots_whatever_the_threads():
    """Neighbours in a chain start from the previous point's field (thick_batch.hpp): the same numbers
    for 1 and 2 threads, each point within the solve's tolerance of thick_solve from c = Phi (Lambda Pe
    up to 200 here: the continuation's range), and fewer Newton steps than the cold solves took."""
    cols = _serpentine_map(5, 8)
    outs = ["index", "phi_wall", "index_drum", "newton_iterations"]
    one = _core.thick_batch(**cols, outputs=outs, threads=1, **GRID)
    two = _core.thick_batch(**cols, outputs=outs, threads=2, **GRID)
    for name in outs + ["status"]:
        np.testing.assert_array_equal(one[name], two[name])
    assert np.all(one["status"] >= 0)
    cold_steps = 0
    for i in range(len(cols["eps"])):
        r = _core.thick_solve(*(cols[k][i] for k in ["eps", "Lambda", "Pe", "Phi", "fill"]), **GRID)
        assert r["success"]
        cold_steps += r["newton_iterations"]
        for name in ("index", "phi_wall", "index_drum"):
            assert abs(r[name] - one[name][i]) < 1e-8, (i, name, r[name], one[name][i])
    assert one["newton_iterations"].sum() < 0.7 * cold_steps


@pytest.mark.parametrize("threads", [1, 2])
def test_batch_cancel_token_from_another_thread(threads):
    import threading
    import time

    cols = _serpentine_map(40, 50)  # 2000 points: tens of seconds
    token = _core.CancelToken()
    timer = threading.Timer(0.2, token.cancel)
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(_core.Cancelled):
        _core.thick_batch(**cols, threads=threads, cancel=token, **GRID)
    timer.join()
    assert time.perf_counter() - t0 < 5.0
    pre = _core.CancelToken()
    pre.cancel()
    with pytest.raises(_core.Cancelled):
        _core.thick_batch(**_serpentine_map(2, 2), cancel=pre, **GRID)
