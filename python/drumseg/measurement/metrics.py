"""The metrics of a measured bed, with the definitions of ``drumseg.solve`` (MODEL.md section 7).

- ``index`` = sqrt( <(phi - Phi)^2>_area / (Phi (1 - Phi)) ) over the whole bed, the dead
  core included at its measured composition; the area weight of a radial bin is the
  model's bed area of its annulus (the part below the chord, :func:`profile.bed_area`),
  so that a bin counts as much as its streamlines do in the model. Bins with no bed
  grains (the inner ones inside a thick flowing layer) are left out and the weights of
  the others renormalised (the Dataset's ``index_area_covered`` says how much of the
  model's bed the measured bins cover).
- ``lacey`` = 1 - index^2 (continuum Lacey index).
- ``phi_core`` = phi_alpha of the innermost measured circulating bin (the model's x -> 0+),
  ``phi_wall`` = that of the outermost bin (x -> 1).
"""

from __future__ import annotations

import numpy as np

__all__ = ["segregation_index", "metrics_of"]


def segregation_index(phi: np.ndarray, area: np.ndarray, Phi: float) -> float:
    """Area-weighted intensity of segregation of bin fractions ``phi`` about ``Phi``."""
    ok = np.isfinite(phi)
    if not np.any(ok) or not 0 < Phi < 1:
        return float("nan")
    w = area[ok] / area[ok].sum()
    return float(np.sqrt(np.sum(w * (phi[ok] - Phi) ** 2) / (Phi * (1.0 - Phi))))


def metrics_of(phi: np.ndarray, area: np.ndarray, circulating: np.ndarray, Phi: float) -> dict:
    """index, lacey, phi_core, phi_wall of one set of bin fractions (bins ordered by radius)."""
    idx = segregation_index(phi, area, Phi)
    circ = np.nonzero(circulating & np.isfinite(phi))[0]
    return {"index": idx, "lacey": 1.0 - idx ** 2,
            "phi_core": float(phi[circ[0]]) if circ.size else float("nan"),
            "phi_wall": float(phi[circ[-1]]) if circ.size else float("nan")}
