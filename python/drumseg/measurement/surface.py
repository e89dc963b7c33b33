"""The free surface of a snapshot, fitted as a straight line, and the drum geometry it implies.

Coordinates here are the drum's cross-section plane relative to the drum centre:
``h`` horizontal, ``u`` up (against gravity), both in data units. A line is given by its
inclination ``theta`` (radians, positive when it rises towards +h) and its signed
distance ``d`` from the centre, positive when the line passes *below* the centre
(MODEL.md section 4: the chord lies at d = L cot(beta) below the axis, d < 0 for fill > 1/2).

How the line is found (:func:`fit_surface`): in a frame aligned with the current guess,
the grains are binned along the surface; in each bin the highest grain top (centre +
radius) is a surface point; a Theil-Sen line (median of pairwise slopes, robust to
29 % of outliers, e.g. saltating grains) is fitted to the surface points of the middle
``span`` of the chord only, so the S-shaped ends of a real drum's surface (steeper near
the upper wall, flatter at the toe) do not bend the line. The frame is then rotated to
the new line and the fit repeated (a few passes converge, because the chord's middle is
then found along the line itself).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["SurfaceLine", "fit_surface", "chord_geometry", "surface_frame"]


@dataclass(frozen=True)
class SurfaceLine:
    """A fitted free surface: inclination theta (rad) and signed distance d below the centre."""

    theta: float
    d: float
    n_points: int


def surface_frame(h, u, theta: float, d: float):
    """Along-surface coordinate s (0 at the chord's midpoint, + up-slope for theta > 0)
    and the depth below the line (positive inside the charge)."""
    c, s_ = math.cos(theta), math.sin(theta)
    s = h * c + u * s_
    depth = -(-h * s_ + u * c) - d
    return s, depth


def chord_geometry(d: float, drum_radius: float) -> dict:
    """Fill, chord half-angle beta and half-length L of a surface line at distance d below the centre.

    fill = (beta - sin(beta) cos(beta)) / pi with cos(beta) = d / R (MODEL.md section 4),
    L = R sin(beta), cot(beta) = d / L.
    """
    if not abs(d) < drum_radius:
        raise ValueError(f"the fitted surface line passes {d:.4g} below the centre, outside the drum "
                         f"(drum_radius {drum_radius:.4g}): check centre and drum_radius")
    beta = math.acos(d / drum_radius)
    fill = (beta - math.sin(beta) * math.cos(beta)) / math.pi
    return {"fill": fill, "beta": beta, "L": drum_radius * math.sin(beta)}


def theil_sen(s: np.ndarray, top: np.ndarray):
    """Theil-Sen line: slope = median of the pairwise slopes, intercept = median(top) - slope
    median(s) - the estimate of ``scipy.stats.theilslopes`` (method "separate"), without its
    confidence interval, whose per-call overhead (about 3 ms) dominated a 300-snapshot
    measurement; tests/python/test_measure.py checks the two agree."""
    i, j = np.triu_indices(s.size, k=1)
    ds_ = s[j] - s[i]
    ok = ds_ != 0
    slope = float(np.median((top[j] - top[i])[ok] / ds_[ok]))
    return slope, float(np.median(top) - slope * np.median(s))


def _bin_tops(s, top, lo, hi, width):
    """(s, top) of the highest grain top in each bin of the given width over [lo, hi)."""
    keep = (s >= lo) & (s < hi)
    s, top = s[keep], top[keep]
    if s.size == 0:
        return s, top
    k = np.floor((s - lo) / width).astype(np.int64)
    order = np.lexsort((top, k))  # by bin, then by height: the last of each bin is its highest
    k_sorted = k[order]
    last = np.r_[k_sorted[1:] != k_sorted[:-1], True]
    pick = order[last]
    return s[pick], top[pick]


def fit_surface(h, u, radius, drum_radius: float, *, span: float = 0.6, bin_width=None,
                passes: int = 4) -> SurfaceLine:
    """Fit the free surface of one snapshot as a line.

    Parameters
    ----------
    h, u : ndarray
        Grain centres relative to the drum centre (horizontal, up).
    radius : ndarray
        Grain radii (zeros when unknown: the line then runs through the top centres).
    drum_radius : float
    span : float
        Fraction of the chord, centred on its midpoint, whose surface points are fitted
        (0 < span <= 1); 0.6 leaves out 20 % of the chord at each end.
    bin_width : float, optional
        Width of the bins along the surface; default 1.5 largest grain diameters (so each
        bin holds a grain of the surface).
    passes : int
        Fit-and-rotate passes.

    Returns
    -------
    SurfaceLine
    """
    if not 0 < span <= 1:
        raise ValueError(f"surface_span must be in (0, 1], got {span}")
    dmax = 2.0 * float(np.max(radius)) if np.any(radius > 0) else drum_radius / 40.0
    width = 1.5 * dmax if bin_width is None else float(bin_width)
    if not width > 0:
        raise ValueError(f"surface bin width must be > 0, got {width}")
    theta, d, half = 0.0, None, None
    n = 0
    for _ in range(passes):
        s, depth = surface_frame(h, u, theta, 0.0 if d is None else d)
        top = -depth + radius  # height of each grain top above the current line
        if d is None:  # first pass: the chord's extent from the grains themselves
            half = 0.5 * (s.max() - s.min())
            mid = 0.5 * (s.max() + s.min())
        else:
            half, mid = math.sqrt(max(drum_radius ** 2 - d ** 2, 0.0)), 0.0
        ss, tt = _bin_tops(s, top, mid - span * half, mid + span * half, width)
        n = ss.size
        if n < 3:
            raise ValueError(f"too few surface points ({n}) to fit the free surface: is the drum empty, or "
                             f"the surface bin width ({width:.3g}) too large?")
        slope, intercept = theil_sen(ss, tt)
        # the new line in the current frame: height = intercept + slope s
        dtheta = math.atan(slope)
        # signed distance of the line n = c + slope*s from the centre: c cos(dtheta), above positive
        offset = ((0.0 if d is None else -d) + intercept) * math.cos(dtheta)
        theta += dtheta
        d = -offset
    return SurfaceLine(theta=theta, d=d, n_points=int(n))
