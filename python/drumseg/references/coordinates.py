"""The surface coordinate t = -ln(1 - x^2) and the slope q(t) (MODEL.md sections 1-3).

On each half of the surface x dx = e^{-t} dt / 2; q = 2x / (1 - x^2) is the slope term of
pred7 (side +1: deposition half, x > 0; side -1: erosion half).
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np

__all__ = ["mp_t_of_x", "np_t_of_x", "q_of_t"]


def mp_t_of_x(x):
    """t = -ln(1 - x^2) with x the exact binary value of the double x."""
    x = mp.mpf(x)
    return -mp.log((1 - x) * (1 + x))


def np_t_of_x(x):
    """t = -ln((1 - |x|)(1 + |x|)) in float64 (no cancellation near |x| = 1)."""
    x = np.abs(np.asarray(x, dtype=float))
    return -np.log((1.0 - x) * (1.0 + x))


def q_of_t(t: float, side: int) -> float:
    """q = 2x / (1 - x^2) at t on the half ``side``: x = sqrt(1 - e^{-t}), 1 - x^2 = e^{-t}."""
    return side * 2.0 * math.sqrt(-math.expm1(-t)) * math.exp(t)
