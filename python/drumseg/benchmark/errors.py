"""Errors of drumseg and of the SciPy baseline against a case's independent reference.

The error of one configuration is the largest absolute error of what a user asks for: u_alpha
at the case's x on both halves, the index and, for fill != 1/2, u0 (inf when a value is missing
where the reference has one).
"""

from __future__ import annotations

import math
import warnings
from typing import Optional

import numpy as np

from .. import _core
from ..solution import solve
from .baseline import scipy_baseline_solve
from .cases import Case
from .refcache import reference

__all__ = ["drumseg_errors", "baseline_errors"]


def _max_error(values: dict, ref: dict, fill: float) -> float:
    """Largest absolute error over the profile, the index and (fill != 1/2) u0; inf when a
    requested value is missing (NaN) where the reference has one."""
    u = np.asarray(values["u"], dtype=float)
    parts = [np.abs(u - ref["u"]), [abs(values["index"] - ref["index"])]]
    if fill != 0.5:
        parts.append([abs(values["u0"] - ref["u0"])])
    err = np.concatenate([np.asarray(p, dtype=float) for p in parts])
    if np.isnan(err).any():
        return math.inf
    return float(err.max())


def drumseg_errors(case: Case, method: str, rtol: float, ref: Optional[dict] = None,
                   batch: Optional[dict] = None) -> dict:
    """Error of drumseg: the profile at the case's x on both halves from ``drumseg.solve``,
    the index and u0 from ``solve`` and (when ``batch`` values of the timed solve_batch run
    are given) from the batch too -- the largest of them all."""
    ref = reference(case) if ref is None else ref
    try:
        sol = solve(case.mixture, case.Phi, case.drum, x=case.x_points(), rtol=rtol, method=method)
    except Exception as exc:  # noqa: BLE001 - report, do not abort the benchmark
        return {"error": math.inf, "success": False, "message": f"{type(exc).__name__}: {exc}"}
    vals = {"u": sol.u_alpha, "index": sol.index, "u0": sol.u0}
    err = _max_error(vals, ref, case.fill) if sol.success else math.inf
    e_index, e_u0 = abs(sol.index - ref["index"]), abs(sol.u0 - ref["u0"])
    ok = bool(sol.success)
    message = sol.message
    if batch is not None:
        bi, bu = batch.get("index_batch"), batch.get("u0_batch")
        if batch["status"] < 0 or bi is None or not math.isfinite(bi):
            ok = False
            err = math.inf
            message = f"solve_batch: {_core.status_message(batch['status'])}"
        else:
            e_index = max(e_index, abs(bi - ref["index"]))
            if case.fill != 0.5:
                e_u0 = max(e_u0, abs(bu - ref["u0"]))
            err = max(err, e_index, e_u0 if case.fill != 0.5 else 0.0)
    with np.errstate(invalid="ignore"):
        d = np.abs(sol.u_alpha - ref["u"])
    return {"error": err, "success": ok, "message": message, "nfev_solve": int(sol.nfev),
            "error_index": e_index, "error_u0": e_u0,
            "error_profile": float(d.max()) if np.isfinite(d).all() else math.inf}


def baseline_errors(case: Case, rtol: float, method: str = "RK45", ref: Optional[dict] = None) -> dict:
    """Error of :func:`scipy_baseline_solve` (profile at the case's x, index, u0)."""
    ref = reference(case) if ref is None else ref
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = scipy_baseline_solve(case.coefficients, case.Phi, case.fill, rtol=rtol, method=method,
                                       x=case.x_points())
    except Exception as exc:  # noqa: BLE001
        return {"error": math.inf, "success": False, "message": f"{type(exc).__name__}: {exc}"}
    return {"error": _max_error(out, ref, case.fill), "success": True, "message": "",
            "index": out["index"], "u0": out["u0"]}

