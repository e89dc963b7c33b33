"""The shared DEM run's bed profile as a fit's Dataset, from the table in its README.

Provenance: ``/work/shared/data/dem/README.md`` (a LAMMPS run of a 2-D bidisperse drum, size
ratio 2, half full, rolling, counter-clockwise; small grains = alpha). Its authors' independent
analysis of the steady window (snapshots 140-300, revolutions 7-15) lists the small grains'
AREA fraction of the bed (flowing layer excluded) in radial bins of width R/12 with standard
errors from 8 one-revolution blocks; the numbers below are copied from that table. The drum:
R = 40 d_s, free surface 0.25 d_s below the centre (fill 0.496), chord half-length L = 40 = R
(as the README takes it), so a bin at radius r maps to x = sqrt(rho^2 - cot^2 beta) with
rho = r / L and cot beta = 0.25 / L (MODEL.md section 4).

``fraction="number"`` converts each bin to the number fraction with the species' mean grain
areas (diameters uniform in [0.9, 1.1] and 1.0013 x [1.8, 2.2]: area ratio 4.010), errors by
the derivative; Phi is then 1276 / 1595 = 0.800 (the README: 0.500 by area, 0.800 by number).
"""

from __future__ import annotations

import numpy as np

__all__ = ["dem_readme_profile", "AREA_RATIO"]

#: The README's table (r/R of the bin centres, small-grain area fraction, its standard error,
#: bed grains per snapshot).
R_OVER_R = np.array([0.375, 0.458, 0.542, 0.625, 0.708, 0.792, 0.875, 0.958])
PHI_SMALL = np.array([0.975, 0.942, 0.874, 0.769, 0.633, 0.457, 0.259, 0.129])
STDERR = np.array([0.006, 0.007, 0.009, 0.010, 0.012, 0.005, 0.006, 0.006])
GRAINS = np.array([24.7, 86.0, 125.8, 152.6, 167.4, 162.8, 139.3, 124.5])
R_OVER_BINS = 12          # bins of width R/12
R, D, FILL = 40.0, 0.25, 0.496
L = 40.0                  # = R, as the README takes it
N_SMALL, N_LARGE = 1276, 319


def _mean_d2(lo: float, hi: float) -> float:
    """E[d^2] of a diameter uniform in [lo, hi]."""
    return (lo * lo + lo * hi + hi * hi) / 3.0


#: Mean large-grain area over mean small-grain area.
AREA_RATIO = (1.0013 ** 2 * _mean_d2(1.8, 2.2)) / _mean_d2(0.9, 1.1)


def dem_readme_profile(fraction: str = "area"):
    """The README's profile as a Dataset for :func:`drumseg.fit` ("area" or "number" fraction)."""
    import xarray as xr

    if fraction not in ("area", "number"):
        raise ValueError(f"fraction must be 'area' or 'number', got {fraction!r}")
    cot = D / L
    half = 0.5 / R_OVER_BINS
    r_lo, r_hi = (R_OVER_R - half) * R, (R_OVER_R + half) * R

    def x_of(r):
        return np.sqrt((r / L) ** 2 - cot * cot)

    phi, err = PHI_SMALL.copy(), STDERR.copy()
    Phi = 0.5
    if fraction == "number":
        k = AREA_RATIO
        den = k * phi + 1.0 - phi
        phi, err = k * phi / den, k / den ** 2 * err
        Phi = N_SMALL / (N_SMALL + N_LARGE)
    return xr.Dataset(
        {"phi_alpha": ("x", phi), "phi_alpha_err": ("x", err), "count": ("x", GRAINS),
         "x_lo": ("x", x_of(r_lo)), "x_hi": ("x", x_of(r_hi)), "r_lo": ("x", r_lo), "r_hi": ("x", r_hi),
         "Phi": ((), Phi)},
        coords={"x": x_of(R_OVER_R * R), "r": ("x", R_OVER_R * R)},
        attrs={"fill": FILL, "fraction": fraction, "L": L, "beta": float(np.arctan2(1.0, cot)), "drum_radius": R,
               "alpha": 1, "source": "/work/shared/data/dem/README.md, table of the steady window (small grains = "
               "alpha)" + ("; converted to number fractions with the mean grain areas" if fraction == "number" else "")})
