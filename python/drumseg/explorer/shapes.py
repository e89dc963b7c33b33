"""The page's pictures as columns of numbers (bokeh ColumnDataSource data), from a PointResult.

The same geometry as :func:`drumseg.plot.drum` (:mod:`drumseg.cross_section`: rings, dead core,
flowing layer, validity band) and :func:`drumseg.plot.profile` (the band's intervals), laid out
as plain dicts of lists so the browser draws them: a slider move sends numbers, not a PNG.
No bokeh here; :mod:`drumseg.explorer.views` owns the figures.
"""

from __future__ import annotations

import functools
import math
from typing import Dict, List, Tuple

import numpy as np

from .. import cross_section, plot
from .state import PointResult

__all__ = ["TILT", "bed", "bed_values", "validity_band", "geometry_key", "dead_core", "dead_core_edge",
           "flowing_layer", "outline", "profiles", "band", "printed_curves", "measured", "EMPTY_PATCHES"]

#: The drawn cross-section is tilted by a 30 degree repose angle (as the figures' fig_drum).
TILT = math.radians(30.0)
#: Points per side of each drawn ring.
_ARC_POINTS = 48
#: Height of the validity band's shading in the profile plots.
_BAND_BOTTOM, _BAND_TOP = -0.05, 1.05

EMPTY_PATCHES: Dict[str, list] = {"xs": [], "ys": [], "value": []}


def _patches(outlines: List[np.ndarray], values) -> Dict[str, list]:
    return {"xs": [o[:, 0] for o in outlines], "ys": [o[:, 1] for o in outlines], "value": [float(v) for v in values]}


@functools.lru_cache(maxsize=16)
def _bed_discs(rho_edges: Tuple[float, ...], cot_beta: float) -> Tuple[list, list]:
    """For each ring, outermost first, the bed inside its outer streamline (the arc, closed by the chord).

    Drawn in this order each ring covers the inner part of the one before, so the picture shows
    the rings with no hairline seams between neighbours and no outlines to stroke. The outlines
    depend on the fill only, so a move of any other slider reuses them.
    """
    rho = np.asarray(rho_edges[1:], float)[::-1]
    s = np.linspace(-1.0, 1.0, 2 * _ARC_POINTS)
    ang = -0.5 * np.pi + s[None, :] * cross_section.half_arc(rho, cot_beta)[:, None]
    X, Y = cross_section.rotate(rho[:, None] * np.cos(ang), rho[:, None] * np.sin(ang), TILT)
    return list(X), list(Y)


def geometry_key(result: PointResult):
    """What the drawn outlines depend on (the rings' radii, the chord): equal keys, equal outlines."""
    sec = result.section
    return None if sec is None else (tuple(sec.rho_edges), sec.cot_beta)


def bed_values(result: PointResult) -> List[float]:
    """phi_alpha(+x) of each ring in the drawing order of :func:`bed` (outermost first)."""
    return [float(v) for v in result.section.phi_ring[::-1]]


def bed(result: PointResult) -> Dict[str, list]:
    """The circulating bed: one patch per streamline ring (outermost first), valued phi_alpha(+x)."""
    sec = result.section
    if sec is None:
        return dict(EMPTY_PATCHES)
    xs, ys = _bed_discs(tuple(sec.rho_edges), sec.cot_beta)
    return {"xs": xs, "ys": ys, "value": bed_values(result)}


def validity_band(result: PointResult) -> Dict[str, list]:
    """One outline per run of rings deposited outside the validity band 0 < F < 1 (hatched on the
    page), as :func:`drumseg.plot.draw_validity_band` hatches them."""
    sec = result.section
    if sec is None:
        return {"xs": [], "ys": []}
    outlines = [cross_section.annulus_outline(sec.rho_edges[i], sec.rho_edges[j + 1], sec.cot_beta, TILT,
                                              n=_ARC_POINTS) for i, j in cross_section.invalid_runs(sec.valid_ring)]
    return {"xs": [o[:, 0] for o in outlines], "ys": [o[:, 1] for o in outlines]}


def dead_core(result: PointResult) -> Dict[str, list]:
    """For fill > 1/2 the dead core rho < |cot beta|, valued Phi (MODEL.md section 4); else empty."""
    sec = result.section
    if sec is None or not sec.has_dead_core:
        return dict(EMPTY_PATCHES)
    disk = cross_section.annulus_outline(0.0, -sec.cot_beta, sec.cot_beta, TILT, n=2 * _ARC_POINTS)
    return _patches([disk], [sec.Phi])


def dead_core_edge(result: PointResult) -> Dict[str, np.ndarray]:
    """The dead core's edge rho = |cot beta| (a circle; drawn dashed), empty without a dead core."""
    sec = result.section
    if sec is None or not sec.has_dead_core:
        return {"x": np.array([]), "y": np.array([])}
    th = np.linspace(0.0, 2.0 * np.pi, 241)
    return {"x": -sec.cot_beta * np.cos(th), "y": -sec.cot_beta * np.sin(th)}


def flowing_layer(result: PointResult, thickness: float = 0.07) -> Dict[str, list]:
    """One quadrilateral per cell of the flowing layer on the chord, valued u_alpha(x)."""
    sec = result.section
    if sec is None:
        return dict(EMPTY_PATCHES)
    xa = sec.xa_edges
    top = -sec.cot_beta + cross_section.flowing_layer_thickness(sec, thickness)
    outlines = []
    for k in range(xa.size - 1):
        X = np.array([xa[k], xa[k + 1], xa[k + 1], xa[k]])
        Y = np.array([-sec.cot_beta, -sec.cot_beta, top[k + 1], top[k]])
        outlines.append(np.column_stack(cross_section.rotate(X, Y, TILT)))
    return _patches(outlines, sec.u_active)


def outline(result: PointResult) -> Dict[str, Dict[str, np.ndarray]]:
    """The wall (radius 1/sin beta) and the free surface's chord, as line coordinates."""
    sec = result.section
    if sec is None:
        empty = {"x": np.array([]), "y": np.array([])}
        return {"wall": empty, "chord": empty}
    th = np.linspace(0.0, 2.0 * np.pi, 361)
    wx, wy = cross_section.rotate(sec.wall_radius * np.cos(th), sec.wall_radius * np.sin(th), TILT)
    cx, cy = cross_section.rotate(np.array([-1.0, 1.0]), np.array([-sec.cot_beta] * 2), TILT)
    return {"wall": {"x": wx, "y": wy}, "chord": {"x": cx, "y": cy}}


def profiles(result: PointResult) -> Dict[str, np.ndarray]:
    """x (sorted), u_alpha, phi_alpha of the solution (NaN where undefined: a gap)."""
    sol = result.solution
    if sol is None:
        return {"x": np.array([]), "u_alpha": np.array([]), "phi_alpha": np.array([])}
    order = np.argsort(sol.x)
    return {"x": np.asarray(sol.x)[order], "u_alpha": np.asarray(sol.u_alpha)[order],
            "phi_alpha": np.asarray(sol.phi_alpha)[order]}


def band(result: PointResult) -> Dict[str, list]:
    """Intervals of x outside the validity band 0 < F < 1 (those of :func:`drumseg.plot.profile`)."""
    sol = result.solution
    if sol is None:
        return {"left": [], "right": [], "bottom": [], "top": []}
    order = np.argsort(sol.x)
    runs = plot.intervals(np.asarray(sol.x)[order], ~np.asarray(sol.valid, bool)[order])
    return {"left": [a for a, _ in runs], "right": [b for _, b in runs], "bottom": [_BAND_BOTTOM] * len(runs),
            "top": [_BAND_TOP] * len(runs)}


def printed_curves(result: PointResult, quantity: str, printed: bool = True) -> Dict[str, list]:
    """The closed forms at the point (:func:`drumseg.printed.curves`), one line each: those printed
    in the paper (``printed``), or those derived from the model (the first-order solution)."""
    sol = result.solution
    curves = [c for c in result.curves if c.printed == printed]
    if sol is None or not curves:
        return {"xs": [], "ys": [], "label": []}
    order = np.argsort(sol.x)
    x = np.asarray(sol.x)[order]
    return {"xs": [x for _ in curves], "ys": [np.asarray(getattr(c, quantity))[order] for c in curves],
            "label": [c.label for c in curves]}


def measured(ds) -> Dict[str, np.ndarray]:
    """A measured profile's bins with data (count > 0): x, phi_alpha and its error bar."""
    if ds is None:
        return {"x": np.array([]), "phi_alpha": np.array([]), "lo": np.array([]), "hi": np.array([])}
    keep = np.asarray(ds["count"].values) > 0
    x = np.asarray(ds["x"].values, float)[keep]
    phi = np.asarray(ds["phi_alpha"].values, float)[keep]
    err = np.asarray(ds["phi_alpha_err"].values, float)[keep]
    return {"x": x, "phi_alpha": phi, "lo": phi - err, "hi": phi + err}
