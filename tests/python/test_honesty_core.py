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
def test_ctrl_c_stops_a_batch(workers):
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
