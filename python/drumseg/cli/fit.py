"""``drumseg fit PROFILE.nc --scene SCENE [--free p,Phi] [--json FILE] [--plot FILE.png]``: a scene's
parameters fitted to a measured profile (drumseg.fit; docs/fit.md)."""

from __future__ import annotations

import json
from pathlib import Path

from .common import add_verb

__all__ = ["register", "run"]


def _assignments(text: str, option: str) -> dict:
    """'k=v,k2=v2' as {k: float(v)}."""
    out = {}
    for part in (t.strip() for t in str(text).split(",")):
        if not part:
            continue
        name, eq, value = part.partition("=")
        if not eq:
            raise ValueError(f"{option} takes NAME=VALUE[,NAME=VALUE...], got {part!r}")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise ValueError(f"{option}: {name.strip()} must be a number, got {value!r}") from None
    return out


def register(subparsers):
    from ..registry import SCENES

    p = add_verb(subparsers, "fit", "fit a scene's parameters to a measured profile",
                 "Fit the free parameters of a scene to a measured profile (a Dataset written by drumseg "
                 "measure) by weighted least squares; Phi and fill are fixed from the data unless freed, e.g. "
                 "drumseg fit profile.nc --scene percolation --free p,Phi --json fit.json --plot fit.png")
    p.add_argument("profile", type=Path, help="PROFILE.nc (NetCDF) or .zarr with phi_alpha, phi_alpha_err against x")
    p.add_argument("--scene", required=True, choices=tuple(SCENES), help="the scene to fit")
    p.add_argument("--free", help="comma-separated parameters to fit [the scene's required ones: s, p or theta]")
    p.add_argument("--fixed", help="NAME=VALUE,...: values of parameters that are not free [registry defaults]")
    p.add_argument("--start", help="NAME=VALUE,...: start values of free parameters [a coarse grid]")
    p.add_argument("--use", help="comma-separated observables to fit: phi_alpha and/or index, lacey, phi_core, "
                   "phi_wall [phi_alpha]")
    p.add_argument("--json", type=Path, help="FILE: write the result as JSON")
    p.add_argument("--plot", type=Path, help="FILE.png: data, model and residuals")
    p.set_defaults(func=run)
    return p


def _open(path: Path):
    import xarray as xr

    if not path.exists():
        raise ValueError(f"profile {str(path)!r} does not exist")
    from .common import need

    if path.suffix == ".zarr" or path.is_dir():
        need("zarr", "io", "reading a Zarr profile")
    else:
        need("netCDF4", "io", "reading a NetCDF profile")
    try:
        if path.suffix == ".zarr" or path.is_dir():
            return xr.open_zarr(path).load()
        with xr.open_dataset(path) as ds:
            return ds.load()
    except (OSError, ValueError, TypeError) as exc:
        raise ValueError(f"cannot read {str(path)!r} as a profile Dataset: {exc}") from None


def run(args) -> int:
    from ..fitting import fit

    ds = _open(args.profile)
    free = None if args.free is None else [v.strip() for v in args.free.split(",") if v.strip()]
    fixed = {} if args.fixed is None else _assignments(args.fixed, "--fixed")
    start = {} if args.start is None else _assignments(args.start, "--start")
    use = None if args.use is None else [v.strip() for v in args.use.split(",") if v.strip()]
    res = fit(ds, args.scene, free=free, fixed=fixed, use=use, **start)
    print(res)
    if args.json is not None:
        args.json.write_text(json.dumps(res.to_dict(), indent=2) + "\n")
        print(f"wrote {args.json}")
    if args.plot is not None:
        res.plot().savefig(args.plot, dpi=110)
        print(f"wrote {args.plot}")
    return 0 if res.success else 1
