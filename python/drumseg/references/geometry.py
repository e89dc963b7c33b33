"""The drum's fill geometry (MODEL.md section 4), from the segment-area formula, once.

f = (beta - sin beta cos beta) / pi fixes the chord half-angle beta; in units of L^2 (L the
half chord) the bed is R^2 (beta - sin beta cos beta) with R = 1 / sin beta, the dead core
(f > 1/2) pi cot^2 beta, and a streamline leaving the surface at x has the loading weight
w(x) = x arccos(cot beta / sqrt(x^2 + cot^2 beta)) = x atan2(x, cot beta).
"""

from __future__ import annotations

import functools
import math

import mpmath as mp

__all__ = ["mp_beta", "mp_weight", "mp_geometry", "fill_geometry"]


def mp_beta(f):
    """Chord half-angle beta of fill f: f = (beta - sin beta cos beta)/pi, by bisection
    (at the working precision; beta - sin beta cos beta is increasing on (0, pi))."""
    f = mp.mpf(f)
    lo, hi = mp.mpf(0), mp.pi
    for _ in range(mp.mp.prec + 20):
        mid = (lo + hi) / 2
        if mid - mp.sin(mid) * mp.cos(mid) - mp.pi * f > 0:
            hi = mid
        else:
            lo = mid
    return (lo + hi) / 2


def mp_weight(beta):
    """w(x) = x arccos(cot beta / sqrt(x^2 + cot^2 beta)) (loading weight, MODEL.md 4)."""
    cb = mp.cot(beta) if beta != mp.pi / 2 else mp.mpf(0)

    def w(x):
        return x * mp.acos(cb / mp.sqrt(x * x + cb * cb))

    return w


def mp_geometry(f):
    """beta, cot beta and the areas in units of L^2 from the segment-area formula."""
    beta = mp_beta(f)
    R = 1 / mp.sin(beta)
    cb = mp.cos(beta) / mp.sin(beta)
    bed = R**2 * (beta - mp.sin(beta) * mp.cos(beta))
    dead = mp.pi * cb**2 if f > 0.5 else mp.mpf(0)
    return {"beta": beta, "cot_beta": cb, "area_bed": bed, "area_dead": dead, "area_circ": bed - dead}


@functools.lru_cache(maxsize=None)
def fill_geometry(fill: float):
    """(beta, cot beta, bed area, circulating area) in float64: :func:`mp_geometry` at 30 digits,
    rounded; exactly (pi/2, 0, pi/2, pi/2) at half fill, where beta = pi/2 is exact."""
    if fill == 0.5:
        return math.pi / 2, 0.0, math.pi / 2, math.pi / 2
    with mp.workdps(30):
        g = mp_geometry(fill)
        return float(g["beta"]), float(g["cot_beta"]), float(g["area_bed"]), float(g["area_circ"])
