"""``drumseg figures --out DIR``: the paper's figures 3-10 with the errata, drum pictures and maps."""

from __future__ import annotations

from pathlib import Path

from .common import add_verb

__all__ = ["register", "run"]


def register(subparsers):
    p = add_verb(subparsers, "figures", "the paper's figures 3-10 (with errata), drum pictures and a map",
                 "Reproduce the paper's figures 3-10 as PNG, with the errata drawn, drum cross-sections and "
                 "parameter maps.")
    p.add_argument("--out", required=True, type=Path, help="output folder (created)")
    p.add_argument("--map-points", type=int, default=1000,
                   help="points per axis of the (s, Phi) map; 1000 gives a 10^6-point map [1000]; 0: no map")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from .common import need

    if args.map_points < 0:
        raise ValueError(f"--map-points must be an integer >= 0 (0: no map), got {args.map_points}")
    if args.map_points > 0:
        need("netCDF4", "io", "drumseg figures (its map is written as NetCDF)")
    from .. import figures

    args.out.mkdir(parents=True, exist_ok=True)
    paths = list(figures.make_figures(args.out))
    if args.map_points > 0:
        from ..maps import make_maps

        paths += make_maps(args.out, n=args.map_points)
    print(f"wrote {len(paths)} files to {args.out.resolve()}:")
    for p in paths:
        print(f"  {p}")
    return 0
