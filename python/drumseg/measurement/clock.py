"""The DEM's clock: how many revolutions a measured index series takes to rise to its plateau.

A measured Dataset's ``index_series`` (one index per snapshot, :func:`drumseg.measure`) against its
``revolution`` coordinate (``measure(..., dt=, omega=)``, or given here) rises from the start to a
plateau. The reading of the start (docs/evolve.md, "The DEM's clock"): snapshot 0 is the settled
random bed; its index is not zero but the floor of a finite random sample (a few hundred grains in
radial bins), and the rise is measured from that floor, ``start = index[0]``. The plateau is the mean
of the series over the steady window (revolutions >= ``steady_from``).

The times are read off a monotone (isotonic, non-decreasing for a rise) fit of the series, which
does not assume a shape of the approach: t_f is where the fit first reaches start + f (plateau -
start), linear between snapshots, for f = 0.5, 1 - 1/e ("63 %") and 0.9. Errors: a moving-block
bootstrap of residuals added to that fit (blocks keep the snapshots' correlation), each resample
re-reading its own start, plateau and times; the error is the resamples' standard deviation. The
residuals resampled are the plateau's (the series minus its mean over the steady window, where the
truth is flat): residuals about the monotone fit would understate the noise, which the fit follows.

:func:`time_scale` is issue 19's fallback when a model's predicted approach misses the measured one:
the model's rise stretched in time by one factor k, fitted to the measured rise (both normalised
from their start to their plateau), with the same block bootstrap for k's error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

__all__ = ["rise_times", "clock", "ClockResult", "FRACTIONS", "time_scale", "TimeScaleResult"]

#: The fractions of the rise and their names: 50 %, 63 % (1 - 1/e, one time constant), 90 %.
FRACTIONS = {"t50": 0.5, "t63": 1.0 - math.exp(-1.0), "t90": 0.9}


def rise_times(revolution, index, plateau: float, start: Optional[float] = None) -> dict:
    """First times (linear between points) at which ``index`` reaches start + f (plateau - start).

    ``start`` defaults to ``index[0]``. Returns t50, t63, t90 (NaN when not reached) and a ``note``
    saying why a time is NaN ("" when all were reached).
    """
    t = np.asarray(revolution, dtype=np.float64)
    y = np.asarray(index, dtype=np.float64)
    if t.ndim != 1 or t.shape != y.shape or t.size < 2:
        raise ValueError("revolution and index must be 1-D arrays of equal length >= 2")
    start = float(y[0]) if start is None else float(start)
    rise = plateau - start
    out = {k: math.nan for k in FRACTIONS}
    if not (np.isfinite(rise) and rise != 0):
        out["note"] = "no rise: the plateau equals the start, so the times are undefined"
        return out
    sign = 1.0 if rise > 0 else -1.0
    for name, f in FRACTIONS.items():
        target = start + f * rise
        hit = np.nonzero((y - target) * sign >= 0)[0]
        if hit.size == 0:
            continue
        k = int(hit[0])
        if k == 0:
            out[name] = float(t[0])
            continue
        a, b = y[k - 1], y[k]
        frac = (target - a) / (b - a) if b != a else 1.0
        out[name] = float(t[k - 1] + frac * (t[k] - t[k - 1]))
    missing = [k for k in FRACTIONS if not np.isfinite(out[k])]
    out["note"] = f"{', '.join(missing)} not reached within the series" if missing else ""
    return out


def _monotone(y: np.ndarray, increasing: bool) -> np.ndarray:
    from scipy.optimize import isotonic_regression

    return isotonic_regression(y, increasing=increasing).x


@dataclass(frozen=True)
class ClockResult:
    """Rise times of one index series (revolutions) with their bootstrap errors."""

    t50: float
    t63: float
    t90: float
    t50_err: float
    t63_err: float
    t90_err: float
    start: float          # the floor: index of snapshot 0
    plateau: float        # mean index over the steady window
    plateau_err: float    # its error (the bootstrap's)
    steady_from: float    # revolution where the steady window begins
    n_boot: int
    block: int            # snapshots per bootstrap block
    note: str = ""
    samples: np.ndarray = field(default=None, repr=False)  # (n_boot, 3): the resamples' t50, t63, t90

    def as_dict(self) -> dict:
        names = ("t50", "t63", "t90", "t50_err", "t63_err", "t90_err", "start", "plateau", "plateau_err",
                 "steady_from", "n_boot", "block", "note")
        return {k: getattr(self, k) for k in names}


def _series_from(data, revolution):
    """(revolution, index) arrays from a measured Dataset or arrays."""
    if hasattr(data, "data_vars"):
        name = "index_series" if "index_series" in data else "index"
        if name not in data:
            raise ValueError("the Dataset holds no 'index_series' (a drumseg.measure result) nor 'index'")
        y = np.asarray(data[name].values, dtype=np.float64)
        if revolution is None:
            da = data[name]
            if "revolution" in da.coords:
                revolution = da.coords["revolution"].values
            else:
                raise ValueError("the index series has no 'revolution' coordinate: give revolution= (e.g. "
                                 "snapshot index / snapshots per revolution) or measure(..., dt=, omega=)")
    else:
        y = np.asarray(data, dtype=np.float64)
        if revolution is None:
            raise ValueError("revolution must be given with an array series (one value per snapshot)")
    t = np.asarray(revolution, dtype=np.float64)
    if y.ndim != 1 or t.shape != y.shape or y.size < 4:
        raise ValueError(f"the index series and revolution must be 1-D of equal length >= 4, got {y.shape} "
                         f"and {t.shape}")
    keep = np.isfinite(y) & np.isfinite(t)
    if not keep[0]:
        raise ValueError("the series' first snapshot (the start) has no index")
    if np.any(np.diff(t[keep]) <= 0):
        raise ValueError("revolution must increase from snapshot to snapshot")
    return t[keep], y[keep]


def _window_and_resamples(t, steady_from, n_boot):
    """The plateau's snapshots (t >= steady_from, checked to leave a rise and a plateau) and n_boot, checked."""
    steady = t >= steady_from
    if steady.sum() < 3 or (~steady).sum() < 2:
        raise ValueError(f"steady_from must leave >= 2 snapshots of rise and >= 3 of plateau, got {steady_from!r}")
    if not (isinstance(n_boot, (int, np.integer)) and n_boot >= 10):
        raise ValueError(f"n_boot must be an integer >= 10, got {n_boot!r}")
    return steady, int(n_boot)


def _blocks(rng, starts, block, n):
    """n indices into the plateau's residuals: blocks of ``block`` consecutive ones from random starts."""
    return np.concatenate([np.arange(s, s + block) for s in rng.choice(starts, n // block + 1)])[:n]


def _read(t, y, steady, increasing):
    """Start, plateau and the three times of one series."""
    plateau = float(np.mean(y[steady]))
    times = rise_times(t, _monotone(y, increasing), plateau, start=float(y[0]))
    return plateau, times


def clock(data, revolution: Optional[Sequence[float]] = None, *, steady_from: float = 7.0,
          n_boot: int = 1000, block: Optional[int] = None, seed: int = 0) -> ClockResult:
    """The series' own 50, 63 (1 - 1/e) and 90 % times of the rise from its start to its plateau.

    Parameters
    ----------
    data : xarray.Dataset or array
        A :func:`drumseg.measure` result (its ``index_series`` with a ``revolution`` coordinate), or the
        index per snapshot.
    revolution : array, optional
        Revolutions of each snapshot (when the series has no ``revolution`` coordinate).
    steady_from : float
        Revolution from which the series is on its plateau (the shared drum: 7, README).
    n_boot : int
        Bootstrap resamples for the errors.
    block : int, optional
        Snapshots per bootstrap block; default: the snapshots of one revolution (at least 5).
    seed : int
        Seed of the bootstrap (reproducible errors).
    """
    t, y = _series_from(data, revolution)
    steady, n_boot = _window_and_resamples(t, steady_from, n_boot)
    increasing = float(np.mean(y[steady])) >= y[0]
    plateau, times = _read(t, y, steady, increasing)
    per_rev = 1.0 / float(np.median(np.diff(t)))
    block = max(5, int(round(per_rev))) if block is None else int(block)
    if not 1 <= block <= y.size:
        raise ValueError(f"block must be an integer in [1, {y.size}], got {block!r}")
    # The noise: the plateau's own residuals (flat truth there), resampled in blocks onto the monotone fit.
    # Residuals about the isotonic fit itself would understate it: the fit follows the noise upward.
    fit = _monotone(y, increasing)
    pool = y[steady] - plateau
    if block > pool.size:
        raise ValueError(f"block must be at most the plateau's {pool.size} snapshots, got {block!r}")
    rng = np.random.default_rng(seed)
    samples = np.full((n_boot, 3), np.nan)
    plateaus = np.empty(n_boot)
    starts = np.arange(pool.size - block + 1)
    for b in range(n_boot):
        idx = _blocks(rng, starts, block, y.size)
        yb = fit + pool[idx]
        plateaus[b], tb = _read(t, yb, steady, increasing)
        samples[b] = [tb["t50"], tb["t63"], tb["t90"]]
    err = [float(np.nanstd(samples[:, j], ddof=1)) for j in range(3)]
    lost = int(np.isnan(samples).any(axis=1).sum())
    note = times["note"]
    if lost:
        note = (note + "; " if note else "") + f"{lost} of {n_boot} resamples did not reach a level (left out)"
    return ClockResult(t50=times["t50"], t63=times["t63"], t90=times["t90"], t50_err=err[0], t63_err=err[1],
                       t90_err=err[2], start=float(y[0]), plateau=plateau, plateau_err=float(np.std(plateaus, ddof=1)),
                       steady_from=float(steady_from), n_boot=n_boot, block=block, note=note, samples=samples)


@dataclass(frozen=True)
class TimeScaleResult:
    """The factor k by which a model's approach must be slowed to follow a measured one (t_measured = k t_model)."""

    k: float
    k_err: float
    chi2: float          # sum of squares of the normalised rise, in units of the plateau's variance
    ndf: int             # snapshots - 1
    noise: float         # the plateau's standard deviation, normalised by the rise
    n_boot: int
    block: int

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("k", "k_err", "chi2", "ndf", "noise", "n_boot", "block")}


def _normalised_model(revolution_model, index_model):
    """The model's rise from its start (index at 0) to its plateau (its last index), as a function of t."""
    tm = np.asarray(revolution_model, dtype=np.float64)
    im = np.asarray(index_model, dtype=np.float64)
    if tm.ndim != 1 or tm.shape != im.shape or tm.size < 3 or not np.all(np.isfinite(im)):
        raise ValueError("revolution_model and index_model must be 1-D finite arrays of equal length >= 3")
    if np.any(np.diff(tm) <= 0):
        raise ValueError("revolution_model must increase")
    rise = im[-1] - im[0]
    if not rise != 0:
        raise ValueError("index_model does not rise (its last value equals its first): no time scale to fit")
    z = (im - im[0]) / rise
    # beyond the model's run: its plateau (1)
    return lambda t: np.interp(t, tm, z, right=1.0)


def _best_k(t, z, model, bounds, scan=81):
    """k minimising the sum of squares of z - m(t / k) (z: the measured rise normalised, m: the model's)."""
    from scipy.optimize import minimize_scalar

    def cost(lk):
        r = z - model(t / math.exp(lk))
        return float(r @ r)

    # a scan first (the cost is not convex in k far from the optimum), then Brent's in the best cell
    grid = np.linspace(math.log(bounds[0]), math.log(bounds[1]), scan)
    j = int(np.argmin([cost(g) for g in grid]))
    lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
    r = minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": 1e-9})
    return math.exp(r.x), r.fun


def _normalise(y, steady):
    """The rise from the start (snapshot 0, the finite sample's floor: docs/evolve.md) to the plateau's mean, as 0 -> 1."""
    rise = float(np.mean(y[steady])) - y[0]
    if not rise != 0:
        raise ValueError("the measured series does not rise (its plateau equals its start): no time scale to fit")
    return (y - y[0]) / rise


def time_scale(data, revolution_model, index_model, revolution: Optional[Sequence[float]] = None, *,
               steady_from: float = 7.0, n_boot: int = 500, block: Optional[int] = None, seed: int = 0,
               bounds=(0.01, 100.0)) -> TimeScaleResult:
    """Fit the one factor k with which the model's approach follows the measured one, t_measured = k t_model.

    Both rises are normalised from their start to their plateau, read as :func:`clock` reads them (the
    measured: snapshot 0 and the mean over the steady window; the model: its first and last index), so k
    is the only parameter: it minimises the sum of squares of the measured normalised rise minus the
    model's at t / k. Its error is the standard deviation of k over a moving-block bootstrap (the
    plateau's residuals, blocks of about a revolution, added to the fitted curve, each resample
    normalised again from its own start and plateau, as :func:`clock` does). ``chi2`` is the sum of
    squares in units of the plateau's variance, to say how well the stretched shape follows the measured
    one (ndf = snapshots - 1). Shown on synthetic series (bench/time_scale_coverage.py): the interval
    covers the true k about as often as a 68 % interval should, with a small bias towards low k.
    """
    t, y = _series_from(data, revolution)
    model = _normalised_model(revolution_model, index_model)
    steady, n_boot = _window_and_resamples(t, steady_from, n_boot)
    if not (len(bounds) == 2 and 0 < bounds[0] < bounds[1] < math.inf):
        raise ValueError(f"bounds must be (low, high) with 0 < low < high, got {bounds!r}")
    z = _normalise(y, steady)
    k, cost = _best_k(t, z, model, bounds)
    pool = z[steady] - float(np.mean(z[steady]))
    noise = float(np.std(pool, ddof=1))
    per_rev = 1.0 / float(np.median(np.diff(t)))
    block = max(5, int(round(per_rev))) if block is None else int(block)
    if not 1 <= block <= pool.size:
        raise ValueError(f"block must be an integer in [1, {pool.size}] (the plateau's snapshots), got {block!r}")
    fitted = model(t / k)
    rng = np.random.default_rng(seed)
    starts = np.arange(pool.size - block + 1)
    near = (max(bounds[0], k / 4.0), min(bounds[1], k * 4.0))  # the resamples' k lie near the fit's
    ks = np.empty(n_boot)
    for i in range(n_boot):
        idx = _blocks(rng, starts, block, y.size)
        ks[i] = _best_k(t, _normalise(fitted + pool[idx], steady), model, near, scan=25)[0]
    return TimeScaleResult(k=k, k_err=float(np.std(ks, ddof=1)), chi2=cost / noise ** 2, ndf=int(t.size - 1),
                           noise=noise, n_boot=n_boot, block=block)
