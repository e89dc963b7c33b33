"""Command line: ``drumseg solve|map|figures|bench`` (also ``python -m drumseg``)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import List, Optional

import numpy as np

__all__ = ["main"]

# Scene -> (constructor parameter names). "general" takes the full coefficient set.
SCENE_PARAMS = {
    "identical": (),
    "surface": ("s", "gamma_a", "gamma_c"),
    "size": ("theta", "gamma_a", "gamma_c"),
    "percolation": ("p", "gamma_a", "gamma_c"),
    "general": ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "p", "a"),
}
REQUIRED = {"surface": ("s",), "size": ("theta",), "percolation": ("p",)}


def make_mixture(scene: str, params: dict):
    """Build a Mixture from a scene name and its parameters (CLI and scripts)."""
    from .scenes import Mixture

    if scene not in SCENE_PARAMS:
        raise ValueError(f"scene must be one of {', '.join(SCENE_PARAMS)}, got {scene!r}")
    unknown = set(params) - set(SCENE_PARAMS[scene])
    if unknown:
        raise ValueError(f"scene {scene!r} takes parameters {SCENE_PARAMS[scene] or '(none)'}, "
                         f"got {sorted(unknown)}")
    missing = [k for k in REQUIRED.get(scene, ()) if k not in params]
    if missing:
        raise ValueError(f"scene {scene!r} needs --{' --'.join(missing)}")
    if scene == "identical":
        return Mixture.identical()
    if scene == "general":
        g = {k: params.get(k, 1.0) for k in ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b")}
        return Mixture(gamma_a=((g["g_aa"], g["g_ab"]), (g["g_ba"], g["g_bb"])), gamma_c=(g["c_a"], g["c_b"]),
                       p=params.get("p", 0.0), a=params.get("a", 1.0))
    return getattr(Mixture, scene)(**params)


def _solve_parser(sub) -> None:
    p = sub.add_parser("solve", help="one parameter point: metrics and a profile table (or JSON)",
                       description="Solve one mixture in one drum and print its metrics and profile.")
    p.add_argument("scene", choices=sorted(SCENE_PARAMS))
    for name in sorted({n for names in SCENE_PARAMS.values() for n in names}):
        p.add_argument(f"--{name}", type=float, help=f"scene parameter {name}")
    p.add_argument("--Phi", type=float, default=0.5, help="mean number fraction of alpha, in (0,1) [0.5]")
    p.add_argument("--fill", type=float, default=0.5, help="filled fraction of the cross-section, in (0,1) [0.5]")
    p.add_argument("--g", type=float, help="flow: dimensionless gravity g/(omega^2 L); with --theta-r and --mu")
    p.add_argument("--theta-r", type=float, help="flow: dynamic angle of repose, radians")
    p.add_argument("--mu", type=float, help="flow: Coulomb friction coefficient")
    p.add_argument("--lam", type=float, default=0.0, help="flow: collisional loss lambda [0]")
    p.add_argument("--rtol", type=float, default=1e-8, help="requested accuracy [1e-8]")
    p.add_argument("--method", default="auto", help="auto, closed-form, rk8pd, rkck, rkf45, rk4imp, msbdf")
    p.add_argument("--points", type=int, default=21, help="profile points on (-1, 1) [21]")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=_run_solve)


def _run_solve(args) -> int:
    from .scenes import Drum, Flow
    from .solution import solve

    names = SCENE_PARAMS[args.scene]
    params = {k: getattr(args, k) for k in names if getattr(args, k) is not None}
    mixture = make_mixture(args.scene, params)
    flow = None
    if args.g is not None or args.theta_r is not None or args.mu is not None:
        if args.g is None or args.theta_r is None or args.mu is None:
            raise ValueError("a flow needs all of --g, --theta-r and --mu")
        flow = Flow(args.g, args.theta_r, args.mu, args.lam)
    if args.points < 1:
        raise ValueError(f"--points must be >= 1, got {args.points}")
    x = np.linspace(-1, 1, args.points + 2)[1:-1]
    sol = solve(mixture, args.Phi, drum=Drum(args.fill), flow=flow, x=x, rtol=args.rtol, method=args.method)
    columns = ["x", "u_alpha", "phi_alpha", "F", "valid"] + (["v", "R"] if flow is not None else [])
    if args.json:
        out = {"mixture": repr(mixture), "Phi": sol.Phi, "fill": sol.drum.fill, "method": sol.method,
               "success": sol.success, "message": sol.message, "nfev": sol.nfev, **sol.metrics(),
               "profile": {c: [None if (isinstance(v, float) and not np.isfinite(v)) else v
                               for v in np.asarray(getattr(sol, c)).tolist()] for c in columns}}
        print(json.dumps(out, indent=2))
        return 0 if sol.success else 1
    print(f"{mixture!r}  Phi={sol.Phi}  fill={sol.drum.fill}  method={sol.method}  "
          f"success={sol.success}  nfev={sol.nfev}")
    if not sol.success or sol.status != 0:
        print(f"message: {sol.message}")
    for k, v in sol.metrics().items():
        print(f"  {k:17s} {v: .10g}")
    print("  " + "".join(f"{c:>13s}" for c in columns))
    for k in range(len(sol.x)):
        print("  " + "".join(f"{float(getattr(sol, c)[k]):13.6g}" for c in columns))
    return 0 if sol.success else 1


def _figures_parser(sub) -> None:
    p = sub.add_parser("figures", help="the paper's figures 3-10 (with errata), drum pictures and a map",
                       description="Reproduce the paper's figures 3-10 as PNG, with the errata drawn, "
                                   "drum cross-sections and a parameter map.")
    p.add_argument("--out", required=True, type=Path, help="output folder (created)")
    p.add_argument("--map-points", type=int, default=1000,
                   help="points per axis of the (s, Phi) map; 1000 gives a 10^6-point map [1000]; 0: no map")
    p.set_defaults(func=_run_figures)


def _run_figures(args) -> int:
    from . import figures

    args.out.mkdir(parents=True, exist_ok=True)
    paths = list(figures.make_figures(args.out))
    if args.map_points > 0:
        from .maps import make_maps

        paths += make_maps(args.out, n=args.map_points)
    print(f"wrote {len(paths)} files to {args.out.resolve()}:")
    for p in paths:
        print(f"  {p}")
    return 0


def _optional(sub, module: str, verb: str, help_text: str) -> None:
    """Verbs implemented in their own modules (map: mapcli.py, bench: benchmark.py)."""
    import importlib

    try:
        mod = importlib.import_module(f".{module}", __package__)
    except ImportError as exc:  # keep the other verbs usable
        p = sub.add_parser(verb, help=f"{help_text} (unavailable: {exc})")
        p.set_defaults(func=lambda args: (print(f"drumseg {verb}: unavailable: {exc}", file=sys.stderr), 2)[1])
        return
    mod.add_parser(sub)


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(prog="drumseg", description="Radial segregation in a rotating drum "
                                     "(Chakraborty, Nott & Ravi Prakash model).")
    parser.add_argument("--version", action="version", version=f"drumseg {__version__}")
    sub = parser.add_subparsers(dest="verb", required=True, metavar="{solve,map,figures,bench}")
    _solve_parser(sub)
    _optional(sub, "mapcli", "map", "a parameter map with a progress bar")
    _figures_parser(sub)
    _optional(sub, "benchmark", "bench", "speed/accuracy table against the plain SciPy way")
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ValueError as exc:
        print(f"drumseg {args.verb}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
