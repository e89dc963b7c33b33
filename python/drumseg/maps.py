"""The main job's parameter maps: heatmaps with contours of the segregation index.

Three design-space maps from :func:`drumseg.sweep` (issue: reproduce the paper and draw
what users would rather look at):

- surface scene over (s, Phi): the large one (n x n points, 10^6 at n = 1000), also
  written as a NetCDF dataset;
- percolation over (p, Phi);
- small size difference over (theta, gamma_c / gamma_a), Phi = 0.5.
"""

from __future__ import annotations

import pathlib
from typing import List

import numpy as np

from . import plot
from . import save, sweep  # the public functions (drumseg.save, drumseg.sweep)

__all__ = ["make_maps"]


def _draw(ds, var: str, path: pathlib.Path, title: str) -> pathlib.Path:
    ax = plot.heatmap(ds, var=var, title=title)
    if bool(np.isnan(ds[var].values).any()):
        # Points where the model has no physical solution (status says why) stay blank.
        ax.text(0.99, 0.01, "blank: no physical solution (see the status variable)", transform=ax.transAxes,
                ha="right", va="bottom", fontsize=8, color="0.3")
    ax.figure.savefig(path, dpi=120, bbox_inches="tight")
    return path


def make_maps(out_dir, n: int = 1000, n_small: int = 80, progress: bool = True) -> List[pathlib.Path]:
    """Write the three maps (PNG) and the large one's dataset (NetCDF) into out_dir.

    Parameters
    ----------
    n : int
        Points per axis of the (s, Phi) map of the surface scene (n^2 points).
    n_small : int
        Points per axis of the percolation and size maps.
    """
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths: List[pathlib.Path] = []
    ds = sweep("surface", s=np.geomspace(1.0, 100.0, n), Phi=np.linspace(0.01, 0.99, n),
               outputs=("index", "phi_core", "phi_wall"), progress=progress)
    paths.append(pathlib.Path(save(ds, out / "map_surface.nc")))
    paths.append(_draw(ds, "index", out / "map_surface_index.png",
                       f"Surface scene: segregation index over (s, Phi), {n * n:,} points"))
    ds = sweep("percolation", p=np.linspace(0.05, 10.0, n_small), Phi=np.linspace(0.02, 0.98, n_small),
               outputs=("index",), progress=progress)
    paths.append(_draw(ds, "index", out / "map_percolation_index.png",
                       "Percolation: segregation index over (p, Phi)"))
    ds = sweep("size", theta=np.linspace(0.01, 0.5, n_small), gamma_c=np.geomspace(0.05, 20.0, n_small),
               outputs=("index",), progress=progress)
    paths.append(_draw(ds, "index", out / "map_size_index.png",
                       "Small size difference: segregation index over (theta, gamma_c/gamma_a), Phi = 0.5"))
    return paths
