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

__all__ = ["bin_edges", "true_bins", "synthetic_profile"]


def bin_edges(bins: int = 8, x_range=(0.05, 0.95)) -> np.ndarray:
    """Equal-width bins in x on the deposition half."""
    return np.linspace(x_range[0], x_range[1], int(bins) + 1)


def true_bins(scene: str, params: Mapping[str, float], edges: np.ndarray, Phi: float = 0.5, fill: float = 0.5,
              nodes: int = NODES) -> np.ndarray:
    """The model's bed-area mean of phi_alpha over each bin (no noise)."""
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
