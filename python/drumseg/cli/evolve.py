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

from .common import ORDER, add_scene_parsers, add_verb, need, scene_params

__all__ = ["register", "run"]


def _options(p) -> None:
    p.add_argument("--revolutions", type=float, default=10.0, help="length of the run in turns, > 0 (default 10)")
    p.add_argument("--out", metavar="FILE.nc", default=None, help="write the Dataset (*.nc or *.zarr)")
    p.add_argument("--plot", metavar="FILE.png", default=None, help="index against revolutions and bed profiles")
    p.add_argument("--json", metavar="FILE", default=None,
                   help="write {scene, revolution, index, t50, t63, t90, ...} as JSON ('-': standard output)")
    p.add_argument("--against", metavar="PROFILE.nc", default=None,
                   help="a measured profile whose index series has revolutions (drumseg measure --dt): its own rise "
                        "times (with errors) beside the prediction, the factor k by which the prediction must be "
                        "slowed to follow it (measurement.clock.time_scale: issue 19's fallback), and its series in "
                        "the plot; at least 20 output times a revolution are then used")
    p.add_argument("--from-fit", dest="from_fit", metavar="FIT.json", default=None,
                   help="take the scene's parameters, Phi and fill from a fit's JSON (drumseg fit ... --json) of the "
                        "same scene, so the fitted steady state predicts the approach with no further parameter; "
                        "an option given here as well is refused")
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


def _plot_measured(ax, prof, clk, ds=None, scale=None) -> None:
    ax.plot(prof["revolution"].values, prof["index_series"].values, color="k", lw=0.8, alpha=0.7,
            label=f"measured (t63 = {clk.t63:.3g} +- {clk.t63_err:.2g} rev)")
    ax.axvline(clk.t63, color="k", ls="-.", lw=0.8)
    if scale is not None and ds is not None and np.isfinite(scale.k):
        # the prediction slowed by the fitted k, drawn between the measured start and plateau
        m = ds["index"].values
        z = (m - m[0]) / (m[-1] - m[0])
        ax.plot(ds["revolution"].values * scale.k, clk.start + (clk.plateau - clk.start) * z, color="C2", ls="--",
                lw=1.0, label=f"prediction slowed {scale.k:.3g} +- {scale.k_err:.2g} times (fit)")


def _take_fit(args) -> None:
    """Sets the scene's options from a fit's JSON (its values and fixed parameters), refusing a clash."""
    from ..registry import SCENES

    try:
        with open(args.from_fit) as f:
            fit = json.load(f)
    except (OSError, ValueError) as e:
        raise ValueError(f"--from-fit: cannot read {args.from_fit!r} as a fit's JSON: {e}") from None
    if not isinstance(fit, dict) or fit.get("scene") != args.scene or not fit.get("success"):
        raise ValueError(f"--from-fit: {args.from_fit!r} is not a successful fit of scene {args.scene!r} "
                         f"(scene {fit.get('scene') if isinstance(fit, dict) else None!r})")
    names = [p.name for p in SCENES[args.scene].all_params]
    for k, v in {**fit.get("fixed", {}), **fit.get("values", {})}.items():
        if k not in names:
            continue
        if getattr(args, k, None) is not None:
            raise ValueError(f"--{k} is given and also in --from-fit {args.from_fit!r}: give one of them")
        setattr(args, k, float(v))
        setattr(args, ORDER, [*(getattr(args, ORDER, None) or []), k])  # as if given on the command line


def _time_scale(prof, ds):
    """The fitted k of the prediction against the measured series (None when the prediction has no rise)."""
    from ..measurement.clock import time_scale

    index = ds["index"].values
    if not (np.all(np.isfinite(index)) and index[-1] != index[0]):
        return None
    return time_scale(prof, ds["revolution"].values, index)


def _plot(ds, path: str, against=None, scale=None) -> None:
    from ..plot import new_figure

    fig = new_figure((10.0, 4.2))
    ax, bx = fig.subplots(1, 2)
    rev = ds["revolution"].values
    if against is not None:
        _plot_measured(ax, *against, ds=ds, scale=scale)
        ax.set_xlim(0, max(rev[-1], float(against[0]["revolution"].values[-1])))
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

    if args.from_fit is not None:
        _take_fit(args)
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
    n_out = args.n_out if against is None else max(args.n_out, int(math.ceil(20 * args.revolutions)) + 1)
    ds = evolve(mixture, Phi, drum=Drum(fill), revolutions=args.revolutions, n_out=n_out, rtol=args.rtol,
                **extra)
    summary = _summary(ds)
    scale = None
    if against is not None:
        clk = against[1]
        summary["measured"] = {k: _finite_or_none(getattr(clk, k)) for k in ("t50", "t63", "t90", "t50_err", "t63_err",
                                                                            "t90_err", "start", "plateau")}
        scale = _time_scale(against[0], ds)
        if scale is not None:
            summary["measured"]["time_scale"] = {k: _finite_or_none(float(v)) for k, v in scale.as_dict().items()}
    if out is not None:
        save(ds, out)
    if args.plot is not None:
        _plot(ds, args.plot, against, scale)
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
        if against is not None:
            m = summary["measured"]
            print(f"  measured: t50 = {m['t50']:.3g} +- {m['t50_err']:.2g}, t63 = {m['t63']:.3g} +- {m['t63_err']:.2g}, "
                  f"t90 = {m['t90']:.3g} +- {m['t90_err']:.2g} revolutions")
            if scale is not None:
                print(f"  the prediction slowed k = {scale.k:.4g} +- {scale.k_err:.2g} times follows the measured rise "
                      f"(chi2/ndf = {scale.chi2:.1f}/{scale.ndf}; measurement.clock.time_scale)")
    return 0 if summary["success"] else 1
