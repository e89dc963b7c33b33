"""``drumseg evolve SCENE --PARAM VALUE ... --revolutions N``: the approach to steady segregation.

Example::

    drumseg evolve percolation --p 3 --Phi 0.4 --fill 0.3 --revolutions 20 --out run.nc --plot run.png \\
        --json run.json
"""

from __future__ import annotations

import json
import math
import os

import numpy as np

from .common import add_scene_parsers, add_verb, need, scene_params

__all__ = ["register", "run"]


def _options(p) -> None:
    p.add_argument("--revolutions", type=float, default=10.0, help="length of the run in turns, > 0 (default 10)")
    p.add_argument("--out", metavar="FILE.nc", default=None, help="write the Dataset (*.nc or *.zarr)")
    p.add_argument("--plot", metavar="FILE.png", default=None, help="index against revolutions and bed profiles")
    p.add_argument("--json", metavar="FILE", default=None,
                   help="write {scene, revolution, index, t50, t63, t90, ...} as JSON ('-': standard output)")
    p.add_argument("--against", metavar="PROFILE.nc", default=None,
                   help="a measured profile whose index series has revolutions (drumseg measure --dt): its own rise "
                        "times (with errors) beside the prediction, and its series in the plot")
    p.add_argument("--n-out", dest="n_out", type=int, default=101, help="output times (default 101)")
    p.add_argument("--cells", type=int, default=200, help="bed cells of the thin-layer transient (default 200)")
    p.add_argument("--rtol", type=float, default=None,
                   help="thin scenes: the deposition half's ODE tolerance (default 1e-8); thick: the local error per "
                        "time step (default 1e-3)")
    p.set_defaults(func=run)


def register(subparsers):
    p = add_verb(subparsers, "evolve", "index and bed profile against revolutions from a mixed start",
                 "The approach of the bed to its steady segregation from a uniform start: the index and the "
                 "bed profile against revolutions, and the revolutions to 50, 63 and 90 % of the rise "
                 "(docs/evolve.md).")
    add_scene_parsers(p, "evolve", _options)
    return p


def _finite_or_none(v):
    return None if (isinstance(v, float) and not math.isfinite(v)) else v


def _summary(ds) -> dict:
    out = {"scene": ds.attrs.get("scene"), "mixture": ds.attrs.get("mixture"), "Phi": ds.attrs.get("Phi"),
           "fill": ds.attrs.get("fill"), "success": bool(ds.attrs.get("success")), "message": ds.attrs.get("message"),
           "revolution": [float(v) for v in ds["revolution"].values],
           "index": [_finite_or_none(float(v)) for v in ds["index"].values]}
    if "index_drum" in ds:  # the thick layer: the index over the whole cross-section too
        out["index_drum"] = [_finite_or_none(float(v)) for v in ds["index_drum"].values]
        out["inventory_error"] = ds.attrs.get("inventory_error")
    for k in ("t50", "t63", "t90", "index_steady", "index_drum_steady"):
        if k in ds:
            out[k] = _finite_or_none(float(ds[k]))
    if "t_note" in ds.attrs and ds.attrs["t_note"]:
        out["t_note"] = ds.attrs["t_note"]
    return out


def _check_writable(path: str, option: str) -> None:
    folder = os.path.dirname(os.path.abspath(path))
    if not (os.path.isdir(folder) and os.access(folder, os.W_OK)):
        raise ValueError(f"{option}: cannot write {path!r}: the folder {folder!r} does not exist or is not writable")


def _measured(path: str):
    """(measured Dataset, its ClockResult) of ``--against``: the series' own rise times."""
    from pathlib import Path

    from ..measurement.clock import clock
    from .fit import _open

    prof = _open(Path(path))
    if "revolution" not in prof.coords:
        raise ValueError(f"--against: {path!r} has no revolution coordinate on its index series: measure it with "
                         "--dt (the time per timestep) and, if known, --omega")
    return prof, clock(prof)


def _plot_measured(ax, prof, clk) -> None:
    ax.plot(prof["revolution"].values, prof["index_series"].values, color="k", lw=0.8, alpha=0.7,
            label=f"measured (t63 = {clk.t63:.3g} +- {clk.t63_err:.2g} rev)")
    ax.axvline(clk.t63, color="k", ls="-.", lw=0.8)


def _plot(ds, path: str, against=None) -> None:
    from ..plot import new_figure

    fig = new_figure((10.0, 4.2))
    ax, bx = fig.subplots(1, 2)
    rev = ds["revolution"].values
    if against is not None:
        _plot_measured(ax, *against)
    ax.plot(rev, ds["index"].values, color="C0", label="index (bed)")
    if "index_steady" in ds:
        ax.axhline(float(ds["index_steady"]), color="0.5", ls=":", label="steady (fixed point)")
    for k, ls in (("t50", "--"), ("t63", "-."), ("t90", ":")):
        if k in ds and np.isfinite(float(ds[k])):
            ax.axvline(float(ds[k]), color="C3", ls=ls, lw=0.8, label=f"{k} = {float(ds[k]):.3g} rev")
    ax.set_xlabel("revolutions")
    ax.set_ylabel("index of segregation")
    ax.set_title(f"{ds.attrs.get('mixture')}, Phi = {ds.attrs.get('Phi'):g}, fill = {ds.attrs.get('fill'):g}",
                 fontsize=9)
    ax.legend(fontsize=8)
    for k in np.unique(np.linspace(0, rev.size - 1, 6).round().astype(int)):
        bx.plot(ds["x"].values, ds["phi_alpha"].values[k], label=f"{rev[k]:.3g} rev")
    bx.set_xlabel("x (bed circle)")
    bx.set_ylabel("phi_alpha (arc mean)")
    bx.legend(fontsize=8)
    fig.savefig(path, dpi=150, bbox_inches="tight")


def run(args) -> int:
    from ..evolution import evolve
    from ..files import check_destination, save
    from ..registry import scene
    from ..scenes import Drum

    params = scene_params(args)
    Phi, fill = params.pop("Phi", 0.5), params.pop("fill", 0.5)
    mixture = scene(args.scene).mixture(**params)
    out = None
    if args.out is not None:
        try:
            out = check_destination(args.out)
        except ValueError as e:
            raise ValueError(f"--out: {e}") from None
    if args.plot is not None:
        need("matplotlib", "plot", "--plot")
        _check_writable(args.plot, "--plot")
    if args.json not in (None, "-"):
        _check_writable(args.json, "--json")
    against = None if args.against is None else _measured(args.against)
    extra = {"cells": args.cells} if args.scene != "thick" else {}
    ds = evolve(mixture, Phi, drum=Drum(fill), revolutions=args.revolutions, n_out=args.n_out, rtol=args.rtol,
                **extra)
    summary = _summary(ds)
    if against is not None:
        clk = against[1]
        summary["measured"] = {k: _finite_or_none(getattr(clk, k)) for k in ("t50", "t63", "t90", "t50_err", "t63_err",
                                                                            "t90_err", "start", "plateau")}
    if out is not None:
        save(ds, out)
    if args.plot is not None:
        _plot(ds, args.plot, against)
    if args.json == "-":
        print(json.dumps(summary, indent=2))
    elif args.json is not None:
        with open(args.json, "w") as f:
            json.dump(summary, f, indent=2)
    if args.json != "-":
        t = ", ".join(f"{k} = {summary.get(k)}" for k in ("t50", "t63", "t90"))
        print(f"{ds.attrs.get('mixture')}  Phi={summary['Phi']}  fill={summary['fill']}  "
              f"success={summary['success']}\n  revolutions to 50/63/90 % of the rise: {t}\n"
              f"  index: start {summary['index'][0]}, end {summary['index'][-1]}, "
              f"steady {summary.get('index_steady')}")
        if ds.attrs.get("t_note"):
            print(f"  note: {ds.attrs['t_note']}")
    return 0 if summary["success"] else 1
