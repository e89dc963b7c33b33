"""Fit the model's scenes to the shared DEM run and draw docs/img/fit_dem.png.

    python3 bench/fit_dem.py [--dump /work/shared/data/dem/dump.drum.gz] [--out docs/img/fit_dem.png]

Data: the bed profile of the README's table (drumseg.fitting.dem_table: small grains = alpha,
area fraction, and the same converted to number fractions). With --dump, also the profiles
drumseg.measure makes from the full dump (steady_from=140, 12 radial bins, area and number
fraction), fitted the same way (printed, not drawn).

Fits per data set: surface (s), percolation (p), size (theta, gamma_c) with Phi and fill fixed
from the data, then percolation with Phi free; the ranking by AIC. Prints one table per data set.
"""

from __future__ import annotations

import argparse
import time

from drumseg.fitting import compare, fit
from drumseg.fitting.dem_table import dem_readme_profile
from drumseg.fitting.plotting import plot_fits

FITS = (("surface", ("s",)), ("percolation", ("p",)), ("size", ("theta", "gamma_c")), ("percolation", ("p", "Phi")))


def fits_of(ds, label: str):
    t = time.perf_counter()
    cmp = compare(ds, ("surface", "percolation", "size"), free={"size": ("theta", "gamma_c")})
    free_phi = fit(ds, "percolation", free=("p", "Phi"))
    dt = time.perf_counter() - t
    print(f"\n== {label}: {ds.attrs.get('fraction')} fraction, Phi = {float(ds['Phi']):.4g}, "
          f"fill = {ds.attrs['fill']:.4g}, {ds.sizes['x']} bins ({dt:.1f} s for the fits)")
    print(cmp)
    print(f"percolation, Phi free: " + ", ".join(f"{k} = {free_phi.values[k]:.4g} +- {free_phi.errors[k]:.2g}"
                                                  for k in free_phi.free)
          + f"; chi2/ndf = {free_phi.chi2:.4g}/{free_phi.ndf}")
    for name in cmp.ranking + ("percolation+Phi",):
        r = free_phi if name == "percolation+Phi" else cmp.results[name]
        print(f"  {name}: {r.message}")
        print(f"    residuals: " + " ".join(f"{v:+.1f}" for v in r.residuals))
    return [cmp.results["surface"], cmp.results["percolation"], free_phi, cmp.results["size"]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dump", help="also measure and fit the full LAMMPS dump")
    ap.add_argument("--out", default="docs/img/fit_dem.png")
    args = ap.parse_args()
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13.5, 6.2), layout="constrained")
    subs = fig.subfigures(1, 2)
    for sub, frac in zip(subs, ("area", "number")):
        ds = dem_readme_profile(frac)
        res = fits_of(ds, f"README table, {frac} fraction")
        labels = []
        for r in res:
            tag = r.scene + (" (Φ free)" if "Phi" in r.free else "")
            vals = ", ".join(f"{k} = {r.values[k]:.3g}" for k in r.free)
            labels.append(f"{tag}: {vals}; χ²/ndf = {r.chi2:.3g}/{r.ndf}")
        plot_fits(res, fig=sub, labels=labels,
                  title=f"DEM drum (README table), small grains, {frac} fraction: Φ = {float(ds['Phi']):.3g}, "
                        f"fill = {ds.attrs['fill']:.3g}")
    fig.savefig(args.out, dpi=110)
    print(f"\nwrote {args.out}")
    if args.dump:
        from drumseg.measurement import measure, read_lammps

        snaps = read_lammps(args.dump)
        for frac in ("area", "number"):
            ds = measure(snaps, drum_radius=40.0, centre=(0.0, 0.0), rotation="ccw", steady_from=140,
                         fraction=frac, bins=12)
            fits_of(ds, f"drumseg.measure of {args.dump}")


if __name__ == "__main__":
    main()
