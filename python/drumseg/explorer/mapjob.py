"""The map tab's computation: the segregation index over two parameters, in the background.

A :class:`MapJob` runs :func:`drumseg.sweep` in a thread, a few rows of the map per call so
that it can report progress (``done`` of ``total`` points) and be cancelled between calls;
the page polls it. Every point is the same C++ point solver as :func:`drumseg.solve`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional, Tuple

import numpy as np

from .background import BackgroundJob
from .state import Point, scene_params, slider_spec

__all__ = ["MapSpec", "MapJob", "axis_values", "map_params"]


@dataclass(frozen=True)
class MapSpec:
    """Which map: the point it is drawn around, the two parameters across and up, points per axis.

    ``around``: each axis spans half its slider's range centred on the point (clipped to the
    range), else the whole range. ``ranges``: the sliders' (start, end) as the page shows them
    (a range widened to hold a fitted value), by default :func:`slider_spec`'s.
    """

    point: Point
    xname: str
    yname: str
    n: int = 25
    around: bool = True
    ranges: Optional[Dict[str, Tuple[float, float]]] = None

    def __post_init__(self):
        names = map_params(self.point.scene)
        for k in (self.xname, self.yname):
            if k not in names:
                raise ValueError(f"map axes must be parameters of scene {self.point.scene!r}: {names}, got {k!r}")
        if self.xname == self.yname:
            raise ValueError(f"the two map axes must differ, got {self.xname!r} twice")
        if not (2 <= int(self.n) <= 400):
            raise ValueError(f"points per map axis must be in [2, 400], got {self.n}")


    def axis(self, name: str) -> np.ndarray:
        """The values of axis ``name`` (:func:`axis_values` in this map's ranges)."""
        window = (self.ranges or {}).get(name)
        return axis_values(name, self.n, self.point.value(name) if self.around else None, window)

    def off_map(self, point: Point) -> Tuple[str, ...]:
        """The parameters held fixed on this map at other values than ``point``'s (so the map's
        cross at ``point`` would mark a point the map does not hold)."""
        if point.scene != self.point.scene:
            return tuple(map_params(point.scene))
        fixed = [k for k in map_params(point.scene) if k not in (self.xname, self.yname)]
        return tuple(k for k in fixed if point.value(k) != self.point.value(k))


def map_params(scene: str) -> Tuple[str, ...]:
    """Parameters a map can sweep: the scene's own, Phi and fill."""
    return tuple(scene_params(scene)) + ("Phi", "fill")


def axis_values(name: str, n: int, centre: Optional[float] = None,
                window: Optional[Tuple[float, float]] = None) -> np.ndarray:
    """The map's values of ``name``: n points across its slider's range (``window``, by default
    :func:`slider_spec`'s), or across half of it centred on ``centre`` (shifted to stay inside)."""
    if window is None:
        spec = slider_spec(name)
        window = (spec.start, spec.end)
    lo, hi = float(window[0]), float(window[1])
    if centre is not None:
        half = 0.25 * (hi - lo)
        c = min(max(float(centre), lo + half), hi - half)
        lo, hi = c - half, c + half
    return np.linspace(lo, hi, int(n))


class MapJob(BackgroundJob):
    """One map computed in a background thread.

    Attributes
    ----------
    spec : MapSpec
    x, y : ndarray
        The values across and up.
    index : ndarray
        (len(y), len(x)), NaN until computed (and where the model has no solution).
    status : ndarray
        (len(y), len(x)) status codes of :func:`drumseg.sweep` (-99: not computed).
    done, total : int
        Points computed so far, and in all.
    error : str
        Why the map stopped, when it did ("" otherwise).
    """

    #: Rows computed per sweep call (the unit of progress and cancelling).
    ROWS_PER_CALL = 5

    THREAD_NAME = "drumseg-explore-map"

    def __init__(self, spec: MapSpec):
        super().__init__()
        self.spec = spec
        self.x, self.y = spec.axis(spec.xname), spec.axis(spec.yname)
        self.index = np.full((self.y.size, self.x.size), np.nan)
        self.status = np.full((self.y.size, self.x.size), -99, dtype=np.int32)
        self.done = 0
        self.total = self.index.size

    def _fixed(self) -> dict:
        """The point's values of the parameters that are not swept."""
        p = self.spec.point
        fixed = dict(p.params, Phi=p.Phi, fill=p.fill)
        for k in (self.spec.xname, self.spec.yname):
            fixed.pop(k)
        return fixed

    def _run(self) -> None:
        import drumseg

        fixed = self._fixed()
        try:
            for r0 in range(0, self.y.size, self.ROWS_PER_CALL):
                if self._cancel.is_set():
                    self.error = "cancelled"
                    return
                rows = self.y[r0:r0 + self.ROWS_PER_CALL]
                ds = drumseg.sweep(self.spec.point.scene, outputs=("index",), progress=False,
                                   **{self.spec.xname: self.x, self.spec.yname: rows}, **fixed)
                self.index[r0:r0 + rows.size] = ds["index"].transpose(self.spec.yname, self.spec.xname).values
                self.status[r0:r0 + rows.size] = ds["status"].transpose(self.spec.yname, self.spec.xname).values
                self.done += rows.size * self.x.size
        except ValueError as exc:  # e.g. a derived coefficient out of range somewhere on the map
            self.error = str(exc)
