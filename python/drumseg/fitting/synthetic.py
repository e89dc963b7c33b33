"""Synthetic measurements drawn from the model at known parameters (for coverage tests and docs).

:func:`synthetic_profile` returns a Dataset of the shape ``drumseg.measure`` writes (coord
``x``, ``phi_alpha``, ``phi_alpha_err``, ``count``, ``x_lo``, ``x_hi``, scalar ``Phi``;
attributes ``fill``, ``fraction``): the model's bed-area mean of each bin plus Gaussian noise
of a known sigma.
"""

from __future__ import annotations

from typing import Mapping, Optional

import numpy as np

from .. import registry
from .data import Block, FitData
from .model import NODES, predict_many

__all__ = ["bin_edges", "true_bins", "synthetic_profile", "coverage"]


def bin_edges(bins: int = 8, x_range=(0.05, 0.95)) -> np.ndarray:
    """Equal-width bins in x on the deposition half."""
    return np.linspace(x_range[0], x_range[1], int(bins) + 1)


def true_bins(scene: str, params: Mapping[str, float], edges: np.ndarray, Phi: float = 0.5, fill: float = 0.5,
              nodes: int = 64) -> np.ndarray:
    """The model's bed-area mean of phi_alpha over each bin (no noise; 64 nodes, independent of
    the fit's quadrature)."""
    sc = registry.scene(scene)
    full = {k: float(v) for k, v in sc.check(dict(params), point=False).items()}
    x_lo, x_hi = edges[:-1], edges[1:]
    blk = Block(0, "phi_alpha", np.zeros(x_lo.size), np.ones(x_lo.size), (x_lo + x_hi) / 2, x_lo, x_hi)
    fd = FitData((blk,), ({"Phi": float(Phi), "fill": float(fill)},))
    from .model import layout

    p = predict_many(sc, fd, [full], layout(fd, nodes))
    if not p.ok[0]:
        raise ValueError(f"the model fails at {dict(params)}: {p.message[0]}")
    return p.values[0]


def synthetic_profile(scene: str, params: Mapping[str, float], *, Phi: float = 0.5, fill: float = 0.5,
                      bins: int = 8, x_range=(0.05, 0.95), sigma: float = 0.01,
                      rng: Optional[np.random.Generator] = None, truth: Optional[np.ndarray] = None):
    """A measured-profile Dataset drawn from the model: bin means plus N(0, sigma^2) noise.

    ``truth``: the noise-free bin means when already known (saves the model call in loops).
    """
    import xarray as xr

    rng = np.random.default_rng(0) if rng is None else rng
    edges = bin_edges(bins, x_range)
    mean = true_bins(scene, params, edges, Phi, fill) if truth is None else np.asarray(truth)
    y = mean + rng.normal(0.0, sigma, mean.size)
    x = (edges[:-1] + edges[1:]) / 2
    err = np.full(mean.size, float(sigma))
    return xr.Dataset(
        {"phi_alpha": ("x", y), "phi_alpha_err": ("x", err), "count": ("x", np.full(mean.size, 100)),
         "x_lo": ("x", edges[:-1]), "x_hi": ("x", edges[1:]), "Phi": ((), float(Phi)), "Phi_err": ((), 0.0)},
        coords={"x": x},
        attrs={"fill": float(fill), "fraction": "number", "source": f"synthetic: scene {scene}, {dict(params)}, "
               f"sigma {sigma}"})


def coverage(scene: str, truth: Mapping[str, float], free, *, reps: int = 200, sigma: float = 0.01, bins: int = 6,
             Phi: float = 0.5, fill: float = 0.5, x_range=(0.05, 0.95), seed: int = 0, start_at_truth: bool = True,
             intervals: bool = False):
    """Fit ``reps`` noisy copies of the model's profile at ``truth`` and count how often each
    free parameter's stated 1-sigma interval (value +- error) holds the truth.

    ``truth`` holds the scene's parameters (and Phi, fill when they are free: their true values
    are ``Phi``, ``fill``). ``start_at_truth``: start each fit at the truth (the fits' own
    start grid is tested elsewhere; this keeps the loop fast). Returns a dict with per
    parameter: 'covered' (fraction), 'pull_mean', 'pull_std' ((value - truth)/error), the
    number of failed fits and of fits, and the median p-value. ``intervals``: also count how
    often the profile-likelihood interval (``res.interval(k, 0.6827)``) holds the truth
    ('covered_profile'; slower: a minimisation per end).
    """
    from .engine import fit

    rng = np.random.default_rng(seed)
    sc_params = {k: v for k, v in truth.items() if k not in ("Phi", "fill")}
    mean = true_bins(scene, sc_params, bin_edges(bins, x_range), Phi, fill)
    free = tuple(free)
    true = dict(sc_params, Phi=Phi, fill=fill)
    fixed = {k: v for k, v in sc_params.items() if k not in free}
    pulls = {k: [] for k in free}
    inside = {k: [] for k in free}
    pvals, failed = [], 0
    for _ in range(reps):
        ds = synthetic_profile(scene, sc_params, Phi=Phi, fill=fill, bins=bins, x_range=x_range, sigma=sigma,
                               rng=rng, truth=mean)
        start = {k: true[k] for k in free} if start_at_truth else {}
        res = fit(ds, scene, free=free, fixed=fixed, **start)
        if not res.success:
            failed += 1
            continue
        pvals.append(res.pvalue)
        for k in free:
            pulls[k].append((res.values[k] - true[k]) / res.errors[k])
            if intervals:
                lo, hi = res.interval(k, 0.6827)
                inside[k].append(lo <= true[k] <= hi)
    out = {"reps": reps, "failed": failed, "median_pvalue": float(np.median(pvals)) if pvals else float("nan")}
    for k, p in pulls.items():
        p = np.asarray(p)
        out[k] = {"covered": float(np.mean(np.abs(p) <= 1.0)), "pull_mean": float(np.mean(p)),
                  "pull_std": float(np.std(p, ddof=1))}
        if intervals:
            out[k]["covered_profile"] = float(np.mean(inside[k]))
    return out
