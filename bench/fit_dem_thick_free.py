"""The thick scene's fit to a measured profile with one more parameter freed (docs/fit.md section 6).

Fits (Lambda, Pe), then (Lambda, Pe, eps) and (Lambda, Pe, Phi), and prints values, chi^2/ndf and the
residuals (data - model)/err, so the misfit at the measured eps and the drum's Phi can be read as a level.

    python3 bench/fit_dem_thick_free.py PROFILE.nc
"""

import sys

import numpy as np
import xarray as xr

import drumseg


def main():
    prof = xr.open_dataset(sys.argv[1])
    for free in [("Lambda", "Pe"), ("Lambda", "Pe", "eps"), ("Lambda", "Pe", "Phi")]:
        r = drumseg.fit(prof, "thick", free=free)
        values = {k: f"{v:.4g} +- {r.errors[k]:.2g}" for k, v in r.values.items()}
        print(free, values, f"chi2/ndf {r.chi2:.2f}/{r.ndf}", "success" if r.success else r.message,
              np.round(r.residuals, 2))


if __name__ == "__main__":
    main()
