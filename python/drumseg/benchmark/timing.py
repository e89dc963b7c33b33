"""Seconds per point: drumseg's batch of identical points, the map path, the SciPy baseline.

drumseg: ``_core.solve_batch`` with outputs (u0, index, nfev), one worker thread, batches sized
to about ``target`` seconds, median of ``repeats``, divided by the batch size (no Python
overhead per point). The baseline: one call per point, median of up to ``repeats`` calls.
Both are measured alternately in one process, so ratios are side by side.
"""

from __future__ import annotations

import math
import statistics
import time
import warnings
from typing import Sequence

import numpy as np

from .. import _core
from .baseline import scipy_baseline_solve
from .cases import CASES, Case

__all__ = ["time_drumseg", "time_baseline", "time_map_table", "map_table_applies", "warm_up", "MAP_METHOD",
           "MAP_PHI_POINTS"]


def time_drumseg(case: Case, method: str, rtol: float, target: float = 0.15, repeats: int = 3,
                 outputs: Sequence[str] = ("u0", "index", "nfev"), max_points: int = 20000) -> dict:
    """Seconds per point of ``_core.solve_batch`` (one worker thread, identical points; median
    of ``repeats`` batches sized to take about ``target`` seconds each) and nfev per point.
    A configuration whose 2-point probe already takes > 4 target (or fails) is not repeated."""
    outputs = list(outputs)
    n = 2
    cols = case.columns(n)
    t0 = time.perf_counter()
    r = _core.solve_batch(cols, outputs, rtol=rtol, method=method, workers=1)
    probe = time.perf_counter() - t0
    status = int(r["status"][0])
    times = [probe / n]
    if probe < 4 * target and status >= 0:
        n = int(min(max_points, max(2, target / max(probe / 2, 1e-7))))
        cols = case.columns(n)
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            r = _core.solve_batch(cols, outputs, rtol=rtol, method=method, workers=1)
            times.append((time.perf_counter() - t0) / n)
        status = int(r["status"].min())
    return {"seconds_per_point": statistics.median(times), "points": n, "repeats": len(times),
            "nfev": float(np.median(r["nfev"])), "status": status,
            "index_batch": float(r["index"][0]), "u0_batch": float(r["u0"][0])}


#: The map path of :func:`drumseg.sweep` for percolation-like scenes in a half-filled drum: one
#: ODE per mixture shared by the points of a map (the variance table, docs/methods.md). Timed on
#: a map column of MAP_PHI_POINTS values of Phi at the case's mixture (its own Phi among them),
#: per point and one thread; its error is that of the index at the case's Phi (the table serves
#: the profile-free outputs of a map: index, lacey, phi_core, phi_wall, u0).
MAP_METHOD = "map-table"
MAP_PHI_POINTS = 1000


def map_table_applies(case: Case) -> bool:
    return case.fill == 0.5 and case.symmetric and 0.0 < case.coefficients.p <= 700.0


def time_map_table(case: Case, rtol: float, ref: dict, repeats: int = 3) -> dict:
    """Seconds per point of a map column through the variance table, and the index error."""
    Phi = np.unique(np.append(np.linspace(0.01, 0.99, MAP_PHI_POINTS - 1), case.Phi))
    k = int(np.searchsorted(Phi, case.Phi))
    cols = case.columns(Phi.size)
    cols["Phi"] = Phi
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = _core.solve_batch(cols, ["index", "nfev"], rtol=rtol, method="auto", workers=1, variance_tables=True)
        times.append((time.perf_counter() - t0) / Phi.size)
    status, index = int(r["status"][k]), float(r["index"][k])
    ok = status >= 0 and math.isfinite(index)
    return {"seconds_per_point": statistics.median(times), "points": int(Phi.size), "repeats": repeats,
            # the points' own evaluations (the table's shared ones are in the time, not here)
            "nfev": float(np.median(r["nfev"])), "success": ok,
            "message": "success" if ok else _core.status_message(status),
            "error": abs(index - ref["index"]) if ok else math.inf, "error_index": abs(index - ref["index"])}


def time_baseline(case: Case, rtol: float, method: str = "RK45", budget: float = 0.5, repeats: int = 3) -> dict:
    """Seconds per point of :func:`scipy_baseline_solve` for the timed outputs (u0, index):
    median of up to ``repeats`` runs, fewer when they exceed ``budget`` seconds together."""
    c = case.coefficients
    times = []
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                out = scipy_baseline_solve(c, case.Phi, case.fill, rtol=rtol, method=method)
        except Exception as exc:  # noqa: BLE001
            return {"seconds_per_point": time.perf_counter() - t0, "repeats": 1, "nfev": None,
                    "failed": f"{type(exc).__name__}: {exc}"}
        times.append(time.perf_counter() - t0)
        if sum(times) > budget:
            break
    return {"seconds_per_point": statistics.median(times), "repeats": len(times), "nfev": out["nfev"]}


_WARM = []


def warm_up() -> None:
    """First calls pay for lazy imports and caches: do them before any timing."""
    if not _WARM:
        sc = CASES["general"]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for m in ("RK45", "DOP853", "LSODA"):
                scipy_baseline_solve(sc.coefficients, sc.Phi, 0.5, rtol=1e-4, method=m)
        _core.solve_batch(sc.columns(4), ["u0", "index", "nfev"], rtol=1e-4, method="rk8pd", workers=1)
        _WARM.append(True)

