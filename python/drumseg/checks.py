"""Input checks shared by every entry point: one rule and one message per kind of value.

Every public function (``Mixture``, ``Drum``, ``solve``, ``sweep``, the CLI, ``fit``) checks its
numbers here, so that the same bad value gets the same ``ValueError`` wherever it is given:
the message names the parameter, the allowed range and the value (printed in full, ``repr``).
Strings, bytes, booleans (NumPy's too) and complex numbers are refused as numbers.
"""

from __future__ import annotations

import math
import numbers
from typing import Callable, Dict, Optional, Tuple

import numpy as np

__all__ = ["RANGES", "real", "in_range", "values", "integer", "rtol", "describe"]

#: kind -> (text of the range, vectorised predicate on finite float64 values)
RANGES: Dict[str, Tuple[str, Callable[[np.ndarray], np.ndarray]]] = {
    "pos": ("a finite number > 0", lambda v: v > 0),
    "nonneg": ("a finite number >= 0", lambda v: v >= 0),
    "frac": ("in (0, 1)", lambda v: (v > 0) & (v < 1)),
    "theta": ("in (-1, 1)", lambda v: (v > -1) & (v < 1)),
    "real": ("a finite number", lambda v: np.ones(np.shape(v), dtype=bool)),
}


def describe(name: str, kind: str, note: str = "") -> str:
    """'<name> must be <range>[ (note)]': the head of every range message."""
    text = RANGES[kind][0]
    return f"{name} must be {text}" + (f" ({note})" if note else "")


def _is_refused(value) -> bool:
    """Values that NumPy or float() would turn into a number but are not one."""
    return isinstance(value, (str, bytes, bool, np.bool_, complex, np.complexfloating))


def real(value, name: str, kind: str = "real", note: str = "") -> float:
    """One number of the given kind as a float, or a ValueError naming ``name`` and the range."""
    head = describe(name, kind, note)
    if _is_refused(value) or not isinstance(value, (numbers.Real, np.ndarray)):
        raise ValueError(f"{head}, got {value!r}")
    if isinstance(value, np.ndarray):
        if value.ndim != 0 or value.dtype.kind not in "iuf":
            raise ValueError(f"{head}, got {value!r}")
        value = value[()]
    v = float(value)
    if not (math.isfinite(v) and bool(RANGES[kind][1](np.float64(v)))):
        raise ValueError(f"{head}, got {v!r}")
    return v


in_range = real  # the name reads better at some call sites: in_range(fill, "fill", "frac")


def values(value, name: str, kind: str = "real", note: str = "") -> np.ndarray:
    """A parameter given as a number or a 1-D array: float64 of ndim 0 or 1, every value checked."""
    head = describe(name, kind, note)
    if _is_refused(value):
        raise ValueError(f"{head}, given as a number or a 1-D array of numbers; got {value!r}")
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):
        raise ValueError(f"{head}, given as a number or a 1-D array of numbers; got {value!r}") from None
    if raw.dtype.kind not in "iuf":
        raise ValueError(f"{head}, given as a number or a 1-D array of numbers; got {value!r}")
    arr = raw.astype(np.float64)
    if arr.ndim > 1:
        raise ValueError(f"{name} must be a number or a 1-D array, got shape {arr.shape}")
    if arr.ndim == 1 and arr.size == 0:
        raise ValueError(f"{name} is an empty array: give at least one value")
    flat = np.atleast_1d(arr)
    ok = np.isfinite(flat)
    ok[ok] = RANGES[kind][1](flat[ok])
    if not np.all(ok):
        bad = float(flat[~ok][0])
        raise ValueError(f"{head}, got {bad!r}")
    return arr


def integer(value, name: str, minimum: int = 1, allow_none: bool = False) -> Optional[int]:
    """An integer >= minimum (NumPy integers too, never bool), or None when allowed."""
    if value is None and allow_none:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        extra = " or None" if allow_none else ""
        raise ValueError(f"{name} must be an integer >= {minimum}{extra}, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def rtol(value) -> float:
    """The requested accuracy, in (0, 1)."""
    return real(value, "rtol", "frac", "requested relative accuracy")
