"""The core's batch stops when asked and never hides a failure (issue 14, items 4 and 6).

* a CancelToken cancelled by another thread stops ``solve_batch`` between points and raises
  ``Cancelled``; no partial result is returned;
* Ctrl-C (a SIGINT delivered to the main thread while it waits in ``solve_batch``) raises
  KeyboardInterrupt within a fraction of a second, with 1 and with 2 workers;
* an exception of the run itself in a pool thread (here injected by the core's test hook)
  reaches Python as MemoryError / RuntimeError, with 1 worker and with many;
* ``choose_method`` names the method that ``solve(method="auto")`` reports, at random points.
"""

from __future__ import annotations

import _thread
import signal
import threading
import time

import numpy as np
import pytest

from drumseg import _core


def _columns(n, fill=0.3):
    """n size-scene points (theta = 0.3) at a fill that needs the shooting: ~ms per point."""
    one = np.ones(n)
    return {"g_aa": one, "g_ab": 1.3 * one, "g_ba": 0.7 * one, "g_bb": one, "c_a": one, "c_b": one,
            "p": 0 * one, "a": one, "Phi": np.linspace(0.05, 0.95, n), "fill": fill * one}


N_LONG = 20000  # far more than 1 s of work on two threads


@pytest.fixture
def python_sigint():
    """Python's own SIGINT handler for the test: a shell without job control starts background
    jobs with SIGINT ignored, and then interrupt_main() does nothing."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


@pytest.mark.parametrize("workers", [1, 2])
def test_cancel_token_from_another_thread(workers):
    token = _core.CancelToken()
    assert not token.cancelled
    timer = threading.Timer(0.2, token.cancel)
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(_core.Cancelled):
        _core.solve_batch(_columns(N_LONG), ["index"], workers=workers, cancel=token)
    elapsed = time.perf_counter() - t0
    timer.join()
    assert token.cancelled
    assert issubclass(_core.Cancelled, RuntimeError)
    assert elapsed < 5.0  # stopped long before the ~20 s of the whole batch


def test_cancelled_token_refuses_a_new_batch():
    token = _core.CancelToken()
    token.cancel()
    with pytest.raises(_core.Cancelled):
        _core.solve_batch(_columns(4), ["index"], workers=1, cancel=token)


def test_uncancelled_token_changes_nothing():
    cols = _columns(64)
    plain = _core.solve_batch(cols, ["index", "u0"], workers=2)
    with_token = _core.solve_batch(cols, ["index", "u0"], workers=2, cancel=_core.CancelToken())
    for k in ("index", "u0", "status"):
        np.testing.assert_array_equal(plain[k], with_token[k])


@pytest.mark.parametrize("workers", [1, 2])
def test_ctrl_c_stops_a_batch(workers, python_sigint):
    # interrupt_main() is what a SIGINT does to the main thread: the waiting core sees it
    # through PyErr_CheckSignals within its 50 ms slice.
    timer = threading.Timer(0.2, _thread.interrupt_main)
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        _core.solve_batch(_columns(N_LONG), ["index"], workers=workers)
    elapsed = time.perf_counter() - t0
    timer.join()
    assert elapsed < 5.0


@pytest.mark.parametrize("kind, error", [(1, MemoryError), (2, RuntimeError)])
@pytest.mark.parametrize("workers", [1, 2, 4])
def test_pool_exception_reaches_python(kind, error, workers):
    _core._inject_batch_fault(7, kind)
    try:
        with pytest.raises(error):
            _core.solve_batch(_columns(2000), ["index"], workers=workers)
    finally:
        _core._inject_batch_fault(-1, 0)
    # and the module is still usable afterwards
    r = _core.solve_batch(_columns(8), ["index"], workers=workers)
    assert (r["status"] >= 0).all()


def test_choose_method_is_what_auto_runs():
    rng = np.random.default_rng(14)
    mixtures = [lambda: _core.Mixture(1, 1, 1, 1, 10 ** rng.uniform(-2, 2), 1.0),           # surface
                lambda: _core.Mixture(1, 1, 1, 1, 1, 1, p=rng.uniform(-20, 300)),           # percolation
                lambda: _core.Mixture(1, 1 + (th := rng.uniform(-0.9, 0.9)), 1 - th, 1, 1, 1),  # size
                lambda: _core.Mixture(1.2, 0.9, 1.1, 0.8, 2.0, 0.5, p=rng.uniform(-5, 5), a=1.3)]  # general
    seen = set()
    for _ in range(60):
        m = mixtures[rng.integers(len(mixtures))]()
        Phi = float(rng.uniform(1e-3, 1 - 1e-3))
        fill = float(rng.choice([0.5, rng.uniform(0.05, 0.95)]))
        rtol = float(rng.choice([1e-4, 1e-6, 1e-8, 1e-10]))
        r = _core.solve(m, Phi, fill, None, np.array([]), rtol=rtol)
        chosen = _core.choose_method(m, Phi, fill, rtol)
        assert chosen == r["method"], (m, Phi, fill, rtol)
        seen.add(chosen)
    assert {"closed-form", "ode-rk8pd", "ode-rkck"} <= seen
    with pytest.raises(ValueError, match="Phi"):
        _core.choose_method(_core.Mixture(1, 1, 1, 1, 1, 1), 1.5, 0.5, 1e-8)
    with pytest.raises(ValueError, match="fill"):
        _core.choose_method(_core.Mixture(1, 1, 1, 1, 1, 1), 0.5, 0.0, 1e-8)


# ---------------------------------------------------------------- no wrong success (issue 14 items 1, 3, 9)
METRICS = ("u0", "index", "lacey", "phi_core", "phi_wall", "asymmetry", "loading_residual")


def _mixture(g_aa=1.0, g_ab=1.0, g_ba=1.0, g_bb=1.0, c_a=1.0, c_b=1.0, p=0.0, a=1.0):
    return _core.Mixture(g_aa, g_ab, g_ba, g_bb, c_a, c_b, p=p, a=a)


def _assert_honest(r, Phi, rtol, label):
    """A success carries finite metrics in range, and the loading identity to 1000 rtol."""
    if r["status"] < 0:
        assert all(np.isnan(r[k]) for k in METRICS if k != "asymmetry"), label
        return
    for k in ("u0", "index", "lacey", "phi_core", "phi_wall"):
        assert 0.0 <= r[k] <= 1.0, (label, k, r[k], r["status"])
    assert np.isfinite(r["asymmetry"]) and r["asymmetry"] >= 0, label
    assert abs(r["loading_residual"]) <= 1e3 * rtol * min(Phi, 1 - Phi) + 1e-13, (label, r["loading_residual"])
    if r["status"] == 0:  # no model limit: the whole profile is there
        assert np.isfinite(r["u_alpha"]).all(), (label, r["u_alpha"])


X = np.array([-0.9, -0.3, 0.0, 0.2, 0.6, 0.95])


@pytest.mark.parametrize("label, mixture, Phi", [
    ("percolation(-1000)", _mixture(p=-1000.0), 0.3),
    ("percolation(-745)", _mixture(p=-745.0), 0.3),
    ("surface(1.3e301)", _mixture(c_a=1.3e301), 0.3),
    ("surface(1e-310)", _mixture(c_a=1e-310), 0.3),
    ("size(-0.9999999999999999)", _mixture(g_ab=1 - 0.9999999999999999, g_ba=1 + 0.9999999999999999), 0.3),
    ("limits.md general", _mixture(3.3045, 109.17, 22.848, 0.1549, 0.4902, 0.16077, a=0.004554), 0.5),
])
@pytest.mark.parametrize("fill", [0.5, 0.3, 0.7])
def test_issue_examples_are_honest(label, mixture, Phi, fill):
    r = _core.solve(mixture, Phi, fill, None, X, rtol=1e-8)
    _assert_honest(r, Phi, 1e-8, label)


def test_percolation_far_below_underflow_is_fully_segregated():
    # p -> -inf: phi = 0 wherever u < 1 (alpha never captured until the layer is pure alpha),
    # so the bed is pure beta with the alpha at the wall: fully segregated, index -> 1. At
    # p = -1000 e^{p u} underflows for every u > 0.745: the closure must still give phi(1) = 1.
    for p in (-745.0, -1000.0, -5000.0):
        r = _core.solve(_mixture(p=p), 0.3, 0.5, None, X, rtol=1e-8)
        assert r["status"] >= 0, (p, r["message"])
        assert r["index"] > 0.9999 and r["phi_wall"] == 1.0, (p, r["index"])


def test_percolation_negative_p_index_at_most_one():
    rng = np.random.default_rng(9)
    for _ in range(60):
        p, Phi = -10 ** rng.uniform(0, 3), float(rng.uniform(0.01, 0.99))
        fill, rtol = float(rng.uniform(0.05, 0.95)), float(rng.choice([1e-4, 1e-6, 1e-8]))
        r = _core.solve(_mixture(p=p), Phi, fill, None, X, rtol=rtol)
        _assert_honest(r, Phi, rtol, (p, Phi, fill, rtol))


def test_tiny_capture_coefficients_are_accepted():
    # percolation(600, gamma_c=1e-100): only c_a / c_b matters there; the exchanged labels
    # (Phi > 1/2) must not underflow c_b e^{-p} to 0 and refuse the point.
    for Phi in (0.3, 0.7, 0.999):
        r = _core.solve(_mixture(c_a=1e-100, c_b=1e-100, p=600.0), Phi, 0.5, None, X)
        ref = _core.solve(_mixture(p=600.0), Phi, 0.5, None, X)
        assert r["status"] == 0 and ref["status"] == 0
        assert abs(r["index"] - ref["index"]) <= 1e-6, (Phi, r["index"], ref["index"])
    with pytest.raises(ValueError, match=r"got -1e-100\b"):
        _mixture(c_a=-1e-100)
    with pytest.raises(ValueError, match=r"got 1\.5$"):
        _core.solve(_mixture(), 1.5, 0.5, None, X)


def _random_columns(rng, n):
    """Every scene over wide ranges (the C++ random batch's box, plus p < 0 and tiny fills)."""
    cols = {k: np.ones(n) for k in ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "a")}
    cols["p"] = np.zeros(n)
    scene = rng.integers(0, 4, n)
    g, gc = 10 ** rng.uniform(-3, 3, n), 10 ** rng.uniform(-3, 3, n)
    th = rng.uniform(-0.99, 0.99, n)
    for k in ("g_aa", "g_ab", "g_ba", "g_bb"):
        cols[k] = g.copy()
    cols["c_a"], cols["c_b"] = gc.copy(), gc.copy()
    s0, s1, s2, s3 = (scene == k for k in range(4))
    cols["c_a"][s0] *= 10 ** rng.uniform(-6, 6, s0.sum())
    cols["g_ab"][s1] *= 1 + th[s1]
    cols["g_ba"][s1] *= 1 - th[s1]
    cols["p"][s2] = rng.choice([-1, 1], s2.sum()) * 10 ** rng.uniform(-3, np.log10(700), s2.sum())
    for k in ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b"):
        cols[k][s3] = 10 ** rng.uniform(-3, 3, s3.sum())
    cols["p"][s3] = rng.uniform(-2, 2, s3.sum())
    cols["a"] = 10 ** rng.uniform(-1, 1, n)
    Phi = 10 ** rng.uniform(-6, np.log10(0.5), n)
    cols["Phi"] = np.where(rng.random(n) < 0.5, Phi, 1 - Phi)
    cols["fill"] = np.where(rng.random(n) < 0.3, 0.5, rng.uniform(0.01, 0.99, n))
    return cols


def test_random_successes_are_honest_and_status_ignores_outputs():
    """Randomized: a success never carries a NaN/out-of-range metric or a loading beyond the
    guard, and a point's status is the same whatever outputs are asked for (asymmetry aside,
    which adds the erosion half: only its model-limit codes 1-3 may appear then)."""
    rng = np.random.default_rng(1414)
    n, rtol = 400, 1e-6
    cols = _random_columns(rng, n)
    subsets = [["u0"], ["index"], ["phi_wall"], ["loading_residual"], ["lacey", "phi_core"],
               ["u0", "index", "lacey", "phi_core", "phi_wall", "loading_residual", "nfev"]]
    runs = [_core.solve_batch(cols, s, rtol=rtol, workers=2, nmax=20000) for s in subsets]
    full = _core.solve_batch(cols, list(_core.output_names()), rtol=rtol, workers=2, nmax=20000)
    for r in runs[1:]:
        np.testing.assert_array_equal(r["status"], runs[0]["status"])
    # with asymmetry (the erosion half) success/failure is unchanged
    np.testing.assert_array_equal(full["status"] >= 0, runs[0]["status"] >= 0)
    ok = full["status"] >= 0
    for k in ("u0", "index", "lacey", "phi_core", "phi_wall"):
        v = full[k][ok]
        assert np.all((v >= 0) & (v <= 1)), k
        np.testing.assert_array_equal(np.isnan(full[k]), ~ok)
    bound = 1e3 * rtol * np.minimum(cols["Phi"], 1 - cols["Phi"]) + 1e-13
    assert np.all(np.abs(full["loading_residual"][ok]) <= bound[ok])
    # the outputs that several runs share are equal bit for bit
    for r, s in zip(runs, subsets):
        for k in s:
            np.testing.assert_array_equal(r[k], runs[-1][k])
    # numerical failures stay rare (model limits -9 and invalid -7 aside)
    failed = (full["status"] < 0) & (full["status"] != -9)
    assert failed.sum() <= 0.03 * n, dict(zip(*np.unique(full["status"], return_counts=True)))


# ---------------------------------------------------------------- the tolerance honoured (issue 14 item 2)
#: A success at rtol is within K rtol s + 1e-14 of the converged value, s = 1 for index and lacey
#: (absolute), s = min(Phi, 1-Phi) for the compositions u0, phi_core, phi_wall (relative to
#: the trace species' inventory, as the ODE's atol). phi_core = phi(u0) inherits u0's error
#: times the closure's slope (e^{-p} for p < 0 near u = 1), hence its larger K.
K_TOL = {"index": 100.0, "lacey": 100.0, "u0": 1000.0, "phi_core": 3000.0, "phi_wall": 1000.0}


def _tolerance_columns(rng, n):
    """Every scene (surface, size, percolation with p in [-40, 100], general), fill in
    (0.01, 0.99), logit Phi uniform so that Phi spans (1e-6, 1 - 1e-6)."""
    scene = rng.integers(0, 4, n)
    cols = {k: np.ones(n) for k in ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "a")}
    cols["p"] = np.zeros(n)
    s0, s1, s2, s3 = (scene == k for k in range(4))
    cols["c_a"][s0] = 10 ** rng.uniform(-2, 2, s0.sum())
    th = rng.uniform(-0.8, 0.8, n)
    cols["g_ab"][s1], cols["g_ba"][s1] = 1 + th[s1], 1 - th[s1]
    cols["p"][s2] = rng.uniform(-40, 100, s2.sum())
    for k, v in (("g_aa", 1.2), ("g_ab", 0.9), ("g_ba", 1.1), ("g_bb", 0.8), ("c_a", 2.0), ("c_b", 0.5), ("a", 1.3)):
        cols[k][s3] = v
    cols["p"][s3] = rng.uniform(-3, 3, s3.sum())
    cols["Phi"] = 1 / (1 + np.exp(-rng.uniform(-13.8, 13.8, n)))
    cols["fill"] = rng.uniform(0.01, 0.99, n)
    return cols


def test_success_is_within_the_tolerance():
    rng = np.random.default_rng(20261216)
    n = 64
    cols = _tolerance_columns(rng, n)
    outs = list(K_TOL)
    m = np.minimum(cols["Phi"], 1 - cols["Phi"])
    scale = {k: (1.0 if k in ("index", "lacey") else m) for k in outs}
    # converged: rtol 1e-12 with two methods; a point counts where both succeed and agree
    # (the wall limit, for one, jumps where u ends at an unstable fixed point)
    a = _core.solve_batch(cols, outs, rtol=1e-12, method="rk8pd", workers=2, nmax=50000)
    b = _core.solve_batch(cols, outs, rtol=1e-12, method="msbdf", workers=2, nmax=50000)
    agree = (a["status"] >= 0) & (b["status"] >= 0)
    for k in outs:
        agree &= np.abs(a[k] - b[k]) <= 1e3 * 1e-12 * scale[k] + 1e-14
    assert agree.sum() >= 0.75 * n, agree.sum()
    worst = {}
    for rtol in (1e-4, 1e-6, 1e-8, 1e-10):
        r = _core.solve_batch(cols, outs, rtol=rtol, workers=2)
        ok = agree & (r["status"] >= 0)
        assert ok.sum() >= 0.7 * n, (rtol, dict(zip(*np.unique(r["status"], return_counts=True))))
        for k in outs:
            # the reference of the other method where auto ran rk8pd
            ref = np.where(a["status"] >= 0, a[k], b[k])
            ratio = np.abs(r[k] - ref)[ok] / (rtol * np.broadcast_to(scale[k], n)[ok] + 1e-14 / K_TOL[k])
            worst[k] = max(worst.get(k, 0.0), float(ratio.max()))
            bad = np.flatnonzero(ok)[ratio > K_TOL[k]]
            assert bad.size == 0, (k, rtol, [(cols["p"][i], cols["Phi"][i], cols["fill"][i], r[k][i], ref[i])
                                             for i in bad[:3]])
    print("worst error / (rtol scale):", worst)


@pytest.mark.parametrize("fill", [0.5, 0.3])
@pytest.mark.parametrize("nmax", [10, 50])
def test_undefined_velocity_does_not_hide_a_failure(fill, nmax):
    # A composition-dependent flow on a size mixture whose closure breaks on the erosion half
    # (v(x) undefined: status 2, a success) and a step limit that fails the profile: the point
    # is a failure. Until 2026-12-16 the velocity's status 2 replaced the failure at half fill,
    # so a success came back with NaN metrics.
    import drumseg

    m = drumseg.Mixture.size(theta=0.3)
    flow = drumseg.Flow(g=9.81, theta_r=(0.6, 0.5), mu=(0.3, 0.2))
    full = drumseg.solve(m, Phi=0.4, drum=drumseg.Drum(fill=fill), flow=flow, x=np.linspace(-0.9, 0.9, 7))
    assert full.status == 2 and np.isfinite(full.index)  # the velocity undefined, the metrics fine
    s = drumseg.solve(m, Phi=0.4, drum=drumseg.Drum(fill=fill), flow=flow, x=np.linspace(-0.9, 0.9, 7), nmax=nmax)
    assert s.status < 0 and not s.success, (s.status, s.index)
