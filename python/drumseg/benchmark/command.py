"""One work-precision run: every (case, method, rtol), its error, time and nfev, and the
baseline's, measured side by side; the records returned and written as JSON.

What ``auto`` chooses is asked of the core (``_core.choose_method`` at the case's point): the
benchmark never re-implements the rule.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from typing import Iterable, List, Optional, Sequence

import numpy as np

from .. import _core
from .cases import ALL_CASES, BASELINES_FULL, BASELINES_QUICK, CASES, RTOLS_FULL, RTOLS_QUICK, STIFF_CASES, \
    TARGET_ERROR, Case
from .diagnostics import stiffness, wall_fixed_point
from .errors import baseline_errors, drumseg_errors
from .refcache import reference
from .report import summary_json
from .timing import MAP_METHOD, map_table_applies, time_baseline, time_drumseg, time_map_table, warm_up

__all__ = ["run", "core_auto_method"]


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _baselines_for(case: Case, rtol: float, quick: bool, requested: Optional[Sequence[str]]) -> List[str]:
    if requested is not None:
        return list(requested)
    if case.baselines:
        return list(case.baselines)
    if case.stiff:
        return ["LSODA"]  # explicit solve_ivp on a stiff case is what nobody should wait for
    out = list(BASELINES_QUICK if quick else BASELINES_FULL)
    if quick and case.fill != 0.5 and rtol < 1e-10:
        out = [m for m in out if m == "LSODA"]  # shooting with RK45/DOP853 at 1e-12: seconds a point
    return out


def _methods_for(case: Case, quick: bool, requested: Optional[Sequence[str]]) -> List[str]:
    ms = [m for m in (requested or case.methods) if m != "closed-form" or case.closed_form]
    if quick and requested is None and case.stiff:
        ms = [m for m in ms if m != "rk4imp"]  # up to 1e7 right-hand sides: seconds a point
    return ms


def run(quick: bool = True, json_path: Optional[str] = None, *, _scenes: Optional[Iterable[str]] = None,
        _rtols: Optional[Sequence[float]] = None, _methods: Optional[Sequence[str]] = None,
        _baselines: Optional[Sequence[str]] = None, _target: Optional[float] = None,
        _repeats: Optional[int] = None, _use_cache: bool = True, _log=None) -> List[dict]:
    """Measure every (scene, method, rtol); return the records (and write them as JSON).

    Each record: {scene, method, rtol, error, seconds_per_point, baseline_seconds_per_point,
    nfev} plus details (success, message, points, repeats, stiff, kappa, error_index,
    error_u0, error_profile). ``error`` is None when the method failed or returned NaN where
    the reference has a value. ``baseline_seconds_per_point`` is the plain SciPy way with
    solve_ivp's default RK45 (LSODA for the stiff extremes) at the same rtol in the same run;
    the baselines' own records have method "scipy-RK45", "scipy-DOP853", "scipy-LSODA".

    quick: rtol 1e-4, 1e-6, ..., 1e-12, three repeats of short batches, the stiff extremes
    at 1e-6 and 1e-8 only, mpmath references from the disk cache when present -- one to two
    minutes on two cores. Full: every decade 1e-4 ... 1e-12, longer batches, five repeats,
    the stiff extremes down to 1e-10, and a Radau cross-check of every scipy reference.

    The leading-underscore keywords shrink or steer a run (tests, experiments).
    """
    log = _log if _log is not None else (lambda msg: print(msg, file=sys.stderr, flush=True))
    rtols = list(_rtols if _rtols is not None else (RTOLS_QUICK if quick else RTOLS_FULL))
    names = list(_scenes) if _scenes is not None else list(CASES) + list(STIFF_CASES)
    target = _target if _target is not None else (0.05 if quick else 0.2)
    repeats = _repeats if _repeats is not None else (3 if quick else 5)
    records: List[dict] = []
    refs_meta = {}
    t_start = time.perf_counter()
    warm_up()
    for name in names:
        case = ALL_CASES[name]
        ref, refs_meta[name] = _reference(case, quick, _use_cache)
        log(f"[bench] {name}: reference ({ref['kind']}{', cached' if ref.get('cached') else ''}) "
            f"in {ref['seconds']:.1f} s")
        methods = _methods_for(case, quick, _methods)
        u_inf, lam = wall_fixed_point(case.closure, ref["u0"])
        case_info = {"stiff": case.stiff, "kappa": stiffness(case.closure), "u_inf": u_inf, "lam_wall": lam}
        for rtol in _rtols_for(case, rtols, quick, explicit=_rtols is not None):
            info = dict(case_info, auto_method=core_auto_method(case, rtol))
            base = {bm: time_baseline(case, rtol, bm, budget=0.3 if quick else 1.0, repeats=repeats)
                    for bm in _baselines_for(case, rtol, quick, _baselines)}
            records += [_baseline_record(case, rtol, bm, tb, ref, info) for bm, tb in base.items()]
            b_main = base.get("RK45") or base.get("LSODA") or next(iter(base.values()), None)
            b_sec = b_main["seconds_per_point"] if b_main else None
            for m in methods:
                records.append(_drumseg_record(case, m, rtol, ref, info, b_sec, target, repeats))
            if map_table_applies(case) and (_methods is None or MAP_METHOD in _methods):
                records.append(_map_record(case, rtol, ref, info, b_sec, repeats))
            log(f"[bench] {name} rtol={rtol:.0e} done ({time.perf_counter() - t_start:.0f} s)")
    on_disk = _core_fingerprint()
    if on_disk != _CORE_LOADED:
        log(f"[bench] note: these records measure the core loaded at import (built {_CORE_LOADED.get('mtime')}); "
            f"a newer build is on disk now ({on_disk.get('mtime')})")
    if json_path:
        meta = {"quick": quick, "load_average": os.getloadavg(), "drumseg": _core.__version__,
                "core": _CORE_LOADED, "core_on_disk_at_end": on_disk,
                "cpus": os.cpu_count(), "seconds": time.perf_counter() - t_start,
                "target_error": TARGET_ERROR, "x_points": {n: ALL_CASES[n].x_points().tolist() for n in names},
                "references": refs_meta, "summary": summary_json(records)}
        with open(json_path, "w") as fh:
            json.dump({"records": records, "meta": meta}, fh, indent=1)
    return records


def _reference(case: Case, quick: bool, use_cache: bool):
    """The case's reference (20 digits and the disk cache in a quick run) and what the JSON
    says of it; a full run also measures the SciPy reference against Radau (radau_check)."""
    ref = reference(case, use_cache=use_cache if quick else False, dps=20 if quick else 30)
    meta = {"kind": ref["kind"], "seconds": ref["seconds"], "cached": ref.get("cached", False),
            "u0": ref["u0"], "index": ref["index"]}
    if not quick and not case.closed_form:
        check = reference(case, method="Radau", use_cache=False)
        meta["radau_check"] = float(max(np.max(np.abs(check["u"] - ref["u"])), abs(check["index"] - ref["index"]),
                                        abs(check["u0"] - ref["u0"])))
    return ref, meta


def _rtols_for(case: Case, rtols: List[float], quick: bool, explicit: bool) -> List[float]:
    """The stiff extremes at 1e-6 ... 1e-10 only (1e-6, 1e-8, 1e-10 in a quick run)."""
    if not case.stiff or explicit:
        return rtols
    return [r for r in rtols if r in (1e-6, 1e-8, 1e-10)] if quick else [r for r in rtols if r >= 1e-10]


def _baseline_record(case: Case, rtol: float, bm: str, tb: dict, ref: dict, info: dict) -> dict:
    eb = baseline_errors(case, rtol, bm, ref) if "failed" not in tb else \
        {"error": math.inf, "success": False, "message": tb["failed"]}
    return {"scene": case.name, "method": f"scipy-{bm}", "rtol": rtol, "error": _clean(eb["error"]),
            "seconds_per_point": tb["seconds_per_point"], "baseline_seconds_per_point": tb["seconds_per_point"],
            "nfev": tb["nfev"], "success": eb["success"], "message": eb["message"], "repeats": tb["repeats"],
            "points": 1, **info}


def _drumseg_record(case: Case, m: str, rtol: float, ref: dict, info: dict, b_sec: Optional[float],
                    target: float, repeats: int) -> dict:
    td = time_drumseg(case, m, rtol, target=target, repeats=repeats)
    e = drumseg_errors(case, m, rtol, ref, batch=td)
    return {"scene": case.name, "method": m, "rtol": rtol, "error": _clean(e["error"]),
            "seconds_per_point": td["seconds_per_point"], "baseline_seconds_per_point": b_sec,
            "nfev": td["nfev"], "success": e["success"], "message": e["message"],
            "repeats": td["repeats"], "points": td["points"], **info,
            "error_index": _clean(e.get("error_index", math.nan)),
            "error_u0": _clean(e.get("error_u0", math.nan)),
            "error_profile": _clean(e.get("error_profile", math.nan))}


def _map_record(case: Case, rtol: float, ref: dict, info: dict, b_sec: Optional[float], repeats: int) -> dict:
    tm = time_map_table(case, rtol, ref, repeats=repeats)
    return {"scene": case.name, "method": MAP_METHOD, "rtol": rtol, "error": _clean(tm["error"]),
            "seconds_per_point": tm["seconds_per_point"], "baseline_seconds_per_point": b_sec,
            "nfev": tm["nfev"], "success": tm["success"], "message": tm["message"],
            "repeats": tm["repeats"], "points": tm["points"], **info,
            "error_index": _clean(tm["error_index"]), "error_u0": 0.0, "error_profile": None}


def core_auto_method(case: Case, rtol: float) -> Optional[str]:
    """The path the core's method="auto" takes for this case, asked of the core
    (``_core.choose_method``: 'closed-form', 'ode-rk8pd', ...; None when the core refuses the point)."""
    try:
        return _core.choose_method(case.coefficients, case.Phi, case.fill, rtol)
    except ValueError:
        return None


def _core_fingerprint() -> dict:
    """The compiled core on disk now: path, size, mtime (the core changes under development;
    records are only comparable for one build)."""
    path = getattr(_core, "__file__", "")
    try:
        st = os.stat(path)
        return {"file": path, "bytes": st.st_size, "mtime": time.strftime("%Y-%m-%dT%H:%M:%S",
                                                                        time.localtime(st.st_mtime))}
    except OSError:
        return {"file": path}


# The build this process loaded (a replaced file on disk does not change the mapped one).
_CORE_LOADED = _core_fingerprint()

