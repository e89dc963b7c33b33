"""The flowing layer told apart from the bed (the grains in solid-body rotation).

Both criteria define an interface depth ``delta(s)`` below the fitted surface line, as a
function of the position s along the chord (s = 0 at the chord's midpoint, |s| <= L);
a grain is in the **bed** when its depth below its snapshot's surface line exceeds
``delta(s)``, otherwise it is in the flowing layer (or above the surface).

- ``layer="velocity"`` (:func:`velocity_interface`): the steady snapshots' grains are put
  on a grid of cells (s / L in 20 columns across the chord, depth in steps of half the
  mean grain diameter). In each cell the mean velocity along the surface <v_s> (up-slope
  positive) is compared with that of solid-body rotation there, v_sb = omega (depth + d)
  (d: the line's distance below the centre): a cell is **bed** when its velocity relative
  to solid-body rotation is no more downslope than ``(1 - threshold) |v_sb|``,

      <v_s> - v_sb  >=  -(1 - threshold) |v_sb|,

  and ``delta(s)`` is the top of the first bed cell, going down a column from the surface,
  that has a bed cell below it (cells with < 20 grain visits are skipped). Below the
  centre's level (v_sb > 0) the default ``threshold = 0`` is "the mean downslope
  velocity changes sign", the usual definition of the flowing layer's thickness;
  ``threshold = 0.5`` asks for at least half the solid-body speed and moves the interface
  down into the creeping zone. (Above the centre's level, fill > 1/2, solid-body rotation
  itself moves downslope and the rule asks the bed not to outrun it by more than
  ``(1 - threshold)`` of its speed.)
- ``layer="depth"`` (:func:`depth_interface`): ``delta(s) = layer_depth sqrt(1 - (s/L)^2)``,
  thickest (``layer_depth``) at mid-chord and thinning to zero at the chord's ends - the
  shape the velocity criterion finds in the shared DEM run (docs/measure.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Interface", "depth_interface", "velocity_interface", "estimate_omega"]


@dataclass(frozen=True)
class Interface:
    """delta(s): tabulated at ``s_over_L`` (ascending, in [-1, 1]), zero beyond the chord."""

    s_over_L: np.ndarray
    delta: np.ndarray
    method: str
    threshold: float = math.nan

    def __call__(self, s_over_L: np.ndarray) -> np.ndarray:
        out = np.interp(s_over_L, self.s_over_L, self.delta)
        return np.where(np.abs(s_over_L) < 1.0, out, 0.0)

    @property
    def mid_depth(self) -> float:
        """delta at the chord's midpoint."""
        return float(self(np.array([0.0]))[0])


def depth_interface(layer_depth: float) -> Interface:
    """delta(s) = layer_depth sqrt(1 - (s/L)^2) (a documented parameter, no velocities needed)."""
    t = np.linspace(-1.0, 1.0, 201)
    return Interface(t, layer_depth * np.sqrt(np.clip(1.0 - t ** 2, 0.0, None)), "depth")


def estimate_omega(h_list, u_list, vh_list, vu_list, drum_radius: float, empty_ok: bool = False) -> float:
    """The drum's angular velocity, as the median angular velocity of the grains in the
    outer annulus r > 0.7 R over the given snapshots (mostly bed grains, turning with the
    wall; with a bumpy wall they slip little)."""
    vals = []
    for h, u, vh, vu in zip(h_list, u_list, vh_list, vu_list):
        r2 = h * h + u * u
        m = r2 > (0.7 * drum_radius) ** 2
        vals.append((h[m] * vu[m] - u[m] * vh[m]) / r2[m])
    allv = np.concatenate(vals) if vals else np.empty(0)
    if allv.size == 0:
        if empty_ok:
            return 0.0
        raise ValueError("no grain in the outer annulus r > 0.7 drum_radius to estimate the drum's "
                         "angular velocity: give omega=, or check centre and drum_radius")
    return float(np.median(allv))


def velocity_interface(s_over_L: np.ndarray, depth: np.ndarray, v_s: np.ndarray, v_sb: np.ndarray,
                       cell_depth: float, threshold: float = 0.0, columns: int = 20,
                       min_count: int = 10) -> Interface:
    """delta(s) from the grains' mean velocity along the surface (see the module's docstring).

    Parameters
    ----------
    s_over_L, depth : ndarray
        Pooled over the steady snapshots: position along the chord / L and depth below the
        snapshot's surface line.
    v_s, v_sb : ndarray
        Each grain's velocity along the surface (up-slope positive) and that of solid-body
        rotation at its place, omega (depth + d).
    cell_depth : float
        Depth step of the grid (half the mean grain diameter).
    threshold : float
        In [0, 1): a cell is bed when ``<v_s> - <v_sb> >= -(1 - threshold) |<v_sb>|``.
    columns : int
        Columns across the chord.
    min_count : int
        Cells with fewer grain visits are skipped (too noisy to judge).
    """
    if not 0 <= threshold < 1:
        raise ValueError(f"layer_threshold must be in [0, 1), got {threshold}")
    inside = (np.abs(s_over_L) < 1) & (depth > 0)
    col = np.floor((s_over_L[inside] + 1) * 0.5 * columns).astype(np.int64)
    row = np.floor(depth[inside] / cell_depth).astype(np.int64)
    nrow = int(row.max()) + 1 if row.size else 1
    flat = col * nrow + row
    size = columns * nrow
    cnt = np.bincount(flat, minlength=size).reshape(columns, nrow)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_v = np.bincount(flat, weights=v_s[inside], minlength=size).reshape(columns, nrow) / cnt
        mean_sb = np.bincount(flat, weights=v_sb[inside], minlength=size).reshape(columns, nrow) / cnt
    ok = cnt >= min_count
    bed = ok & (mean_v - mean_sb >= -(1.0 - threshold) * np.abs(mean_sb))
    delta = np.zeros(columns)
    for c in range(columns):
        rows = np.nonzero(ok[c])[0]
        if rows.size == 0:
            continue
        found = None
        for i, r in enumerate(rows):  # the first bed cell from the top that has a bed cell below it
            nxt = rows[i + 1] if i + 1 < rows.size else None
            if bed[c, r] and (nxt is None or bed[c, nxt]):
                found = r
                break
        delta[c] = (found if found is not None else rows[-1] + 1) * cell_depth
    centres = -1 + (np.arange(columns) + 0.5) * 2.0 / columns
    t = np.r_[-1.0, centres, 1.0]
    return Interface(t, np.r_[0.0, delta, 0.0], "velocity", float(threshold))
