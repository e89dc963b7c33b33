"""The reference of each case, from :mod:`drumseg.references`, kept in memory and on disk.

The surface scene (any s and fill) is measured against pred8 in mpmath
(:func:`drumseg.references.pred8.surface_reference`), every other scene against SciPy in t
(:func:`drumseg.references.ode.ode_reference`). References depend only on the case, never on
the drumseg core, so they are cached (``$DRUMSEG_BENCH_CACHE`` or
``~/.cache/drumseg/bench_references.json``).
"""

from __future__ import annotations

import json
import os
import time
from typing import Dict, Optional, Sequence

import numpy as np

from ..references.ode import ode_reference
from ..references.pred8 import surface_reference
from .cases import Case

__all__ = ["REF_VERSION", "reference", "cache_path"]

_REF_CACHE: Dict[str, dict] = {}
#: Bump when a reference computation changes: it invalidates the disk cache. 2: the general
#: closure by its bracketed root (not the core's root choice), the geometry from the segment area.
REF_VERSION = 2


def cache_path() -> str:
    return os.environ.get("DRUMSEG_BENCH_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "drumseg",
        "bench_references.json")


def _load_disk_cache() -> Dict[str, dict]:
    try:
        with open(cache_path()) as fh:
            data = json.load(fh)
        return data if isinstance(data, dict) else {}
    except (OSError, ValueError):
        return {}


def _store_disk_cache(key: str, value: dict) -> None:
    path = cache_path()
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        data = _load_disk_cache()
        data[key] = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in value.items()}
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "w") as fh:
            json.dump(data, fh)
        os.replace(tmp, path)
    except OSError:
        pass  # a read-only home only costs recomputation


def reference(case: Case, xs: Optional[Sequence[float]] = None, method: str = "DOP853", *,
              use_cache: bool = True, dps: int = 30) -> dict:
    """The independent reference of a case: {"u0", "index", "u" (at xs), "kind", "seconds"}.

    The surface scene (any s and fill) uses mpmath's pred8 at ``dps`` digits; the others scipy
    in t (``method`` "DOP853" or "Radau" -- the second serves as a check of the first).
    Kept in memory, and on disk when ``use_cache``.
    """
    xs = case.x_points() if xs is None else np.asarray(xs, dtype=float)
    c = case.coefficients
    kind = f"mp{dps}" if case.closed_form else method
    key = json.dumps([REF_VERSION, [c.g_aa, c.g_ab, c.g_ba, c.g_bb, c.c_a, c.c_b, c.p, c.a], case.Phi,
                      case.fill, [float(x).hex() for x in xs], kind])
    if key in _REF_CACHE:
        return _REF_CACHE[key]
    if use_cache:
        hit = _load_disk_cache().get(key)
        if hit is not None:
            hit["u"] = np.array(hit["u"], dtype=float)
            hit["cached"] = True
            _REF_CACHE[key] = hit
            return hit
    t0 = time.perf_counter()
    if case.closed_form:
        r = surface_reference(c.c_a / c.c_b, case.Phi, case.fill, xs, dps=dps)
    else:
        r = ode_reference(case.closure, case.Phi, case.fill, xs, method=method)
    r["seconds"] = time.perf_counter() - t0
    r["cached"] = False
    _REF_CACHE[key] = r
    if use_cache:
        _store_disk_cache(key, r)
    return r
