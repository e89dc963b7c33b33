"""``drumseg map``: a parameter map from the command line.

::

    drumseg map surface --s 1:100:200:log --Phi 0.01:0.99:200 --out surface.zarr --plot surface.png
    drumseg map size --theta=-0.5:0.5:101 --fill 0.3 --outputs index,asymmetry --out size.nc

Each ``--PARAM`` is a number, ``LO:HI:N`` (``numpy.linspace``), ``LO:HI:N:log``
(``numpy.geomspace``) or a comma-separated list of values; the map's dimensions follow
the order of the options on the command line. Write negative ranges with ``=``
(``--theta=-0.5:0.5:11``) so that they are not taken for options.

The main CLI wires it with :func:`add_parser` (on its subparsers) and :func:`run`.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import sys
import time

import numpy as np

# the module object, even if drumseg/__init__ binds the name `sweep` to the function
_sw = importlib.import_module(__package__ + ".sweep")

__all__ = ["add_parser", "run", "parse_values"]

#: Every scene parameter, in a stable order, with the scenes that take it.
PARAMETERS = ("s", "theta", "p", "gamma_a", "gamma_c", "g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "a",
              "Phi", "fill")

_ORDER = "_map_param_order"


def parse_values(text: str, name: str = "value"):
    """A number, ``LO:HI:N`` (linspace), ``LO:HI:N:log`` (geomspace) or ``v1,v2,...``.

    Returns a float (scalar) or a 1-D float64 array. ValueError on malformed input.
    """
    t = str(text).strip()
    if not t:
        raise ValueError(f"--{name}: empty value")
    if ":" in t:
        parts = t.split(":")
        log = False
        if len(parts) == 4:
            if parts[3].strip().lower() != "log":
                raise ValueError(f"--{name}: the 4th field of LO:HI:N:log must be 'log', got {parts[3]!r}")
            log = True
            parts = parts[:3]
        if len(parts) != 3:
            raise ValueError(f"--{name}: expected LO:HI:N or LO:HI:N:log, got {t!r}")
        try:
            lo, hi = float(parts[0]), float(parts[1])
        except ValueError:
            raise ValueError(f"--{name}: LO and HI must be numbers, got {t!r}") from None
        try:
            n = int(parts[2])
        except ValueError:
            raise ValueError(f"--{name}: N must be an integer >= 1, got {parts[2]!r}") from None
        if n < 1:
            raise ValueError(f"--{name}: N must be an integer >= 1, got {n}")
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError(f"--{name}: LO and HI must be finite, got {t!r}")
        if log:
            if not (lo > 0 and hi > 0):
                raise ValueError(f"--{name}: a log range needs LO > 0 and HI > 0, got {t!r}")
            return np.geomspace(lo, hi, n)
        return np.linspace(lo, hi, n)
    if "," in t:
        try:
            return np.array([float(v) for v in t.split(",") if v.strip()], dtype=np.float64)
        except ValueError:
            raise ValueError(f"--{name}: expected a comma-separated list of numbers, got {t!r}") from None
    try:
        return float(t)
    except ValueError:
        raise ValueError(f"--{name}: expected a number, LO:HI:N[:log] or v1,v2,..., got {t!r}") from None


class _Ordered(argparse.Action):
    """Stores the raw text and remembers the order in which parameters were given."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, values)
        order = [d for d in (getattr(namespace, _ORDER, None) or []) if d != self.dest]
        order.append(self.dest)
        setattr(namespace, _ORDER, order)


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``map`` verb to an ``argparse`` subparsers object; returns its parser."""
    scenes = list(_sw.SCENES)
    p = subparsers.add_parser(
        "map",
        help="a parameter map (Zarr or NetCDF) with a progress bar",
        description=("Compute a parameter map of one scene: the outer product of the swept parameters, "
                     "written to Zarr (*.zarr) or NetCDF (*.nc). Each --PARAM is a number, LO:HI:N "
                     "(linspace), LO:HI:N:log (geomspace) or v1,v2,...; dimensions follow the order on the "
                     "command line. Negative values: --theta=-0.5:0.5:11."),
        allow_abbrev=False,
    )
    p.add_argument("scene", choices=scenes, help="the mixture: " + ", ".join(scenes))
    g = p.add_argument_group("scene parameters (each NUMBER, LO:HI:N, LO:HI:N:log or v1,v2,...)")
    helps = {
        "s": "surface: capture ratio c_alpha/c_beta (> 0)",
        "theta": "size: size difference, in (-1, 1)",
        "p": "percolation, general: screening exponent",
        "gamma_a": "surface, size, percolation: amplification coefficient (> 0, default 1)",
        "gamma_c": "surface, size, percolation: capture coefficient (> 0, default 1)",
        "a": "slope-function amplitude (> 0, default 1)",
        "Phi": "mean number fraction of alpha, in (0, 1) (default 0.5)",
        "fill": "filled fraction of the cross-section, in (0, 1) (default 0.5)",
    }
    for name in PARAMETERS:
        flags = ["--" + name]
        if "_" in name:
            flags.append("--" + name.replace("_", "-"))
        g.add_argument(*flags, dest=name, action=_Ordered, default=None, metavar="SPEC",
                       help=helps.get(name, "general: coefficient (> 0, default 1)"))
    for name in _sw.FLOW_PARAMETERS:  # accepted by the parser so that sweep() can explain why not
        flags = ["--" + name] + (["--" + name.replace("_", "-")] if "_" in name else [])
        g.add_argument(*flags, dest=name, action=_Ordered, default=None, help=argparse.SUPPRESS)
    p.add_argument("--out", required=True, metavar="FILE", help="output file, *.zarr or *.nc")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="heatmap with contour lines of the first output (2-D maps only)")
    p.add_argument("--outputs", default="index,phi_core,phi_wall",
                   help="comma-separated, among " + ",".join(_sw.OUTPUTS) + " (default index,phi_core,phi_wall)")
    p.add_argument("--rtol", type=float, default=1e-8, help="requested accuracy, in (0, 1) (default 1e-8)")
    p.add_argument("--method", default="auto", help="auto, closed-form, rk8pd, rkck, rkf45, rk4imp, msbdf")
    p.add_argument("--workers", type=int, default=None, help="threads (default: all cores)")
    p.add_argument("--chunk-size", dest="chunk_size", type=int, default=None, help="points per chunk (default 65536)")
    p.add_argument("--backend", choices=list(_sw.BACKENDS), default="threads",
                   help="threads (default) or dask (needs --address)")
    p.add_argument("--address", default=None, help="dask scheduler address, e.g. tcp://host:8786")
    p.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    p.set_defaults(func=run)
    return p


def _plot(ds, path: str) -> None:
    from . import plot as dplot

    var = list(ds.data_vars)[0]
    da = ds[var]
    xdim, ydim = da.dims
    title = f"drumseg map: {ds.attrs.get('scene')} scene, {var}"
    scal = [f"{k} = {ds.attrs[k]:g}" for k in _sw.SCENES[ds.attrs["scene"]] + ("Phi", "fill")
            if k in ds.attrs]
    if scal:
        title += "\n" + ", ".join(scal)
    xlabel = f"{xdim}: {ds[xdim].attrs.get('long_name', xdim)}"
    ylabel = f"{ydim}: {ds[ydim].attrs.get('long_name', ydim)}"
    heatmap = getattr(dplot, "heatmap", None)
    if heatmap is not None:
        fig = dplot.new_figure((7.5, 5.8)) if hasattr(dplot, "new_figure") else None
        ax = heatmap(da, ax=None if fig is None else fig.add_subplot(), xdim=xdim, ydim=ydim,
                     clabel=f"{var}: {da.attrs.get('long_name', var)}", xlabel=xlabel, ylabel=ylabel, title=title)
        ax.title.set_fontsize(9)
        ax.figure.savefig(path, dpi=150, bbox_inches="tight")
        return
    # fallback: matplotlib directly, off-screen
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 5.8))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    Z = np.ma.masked_invalid(da.transpose(ydim, xdim).values.astype(float))
    x, y = ds[xdim].values, ds[ydim].values
    pm = ax.pcolormesh(x, y, Z, shading="nearest")
    if Z.count() and x.size > 1 and y.size > 1:
        cs = ax.contour(x, y, Z, levels=8, colors="k", linewidths=0.7)
        ax.clabel(cs, fontsize=7, fmt="%.3g")
    fig.colorbar(pm, ax=ax).set_label(var)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    fig.savefig(path, dpi=150, bbox_inches="tight")


def _error(msg: str) -> int:
    print(f"drumseg map: error: {msg}", file=sys.stderr)
    return 2


def run(args: argparse.Namespace) -> int:
    """Run ``drumseg map`` from parsed arguments; returns the exit code (0 ok, 2 bad input)."""
    names = list(PARAMETERS) + list(_sw.FLOW_PARAMETERS)
    given = [d for d in (getattr(args, _ORDER, None) or []) if getattr(args, d, None) is not None]
    given += [d for d in names if getattr(args, d, None) is not None and d not in given]
    try:
        params = {d: parse_values(getattr(args, d), d) for d in given}
        outputs = [o.strip() for o in str(args.outputs).split(",") if o.strip()]
        out = str(args.out)
        ext = os.path.splitext(out.rstrip("/\\"))[1].lower()
        if ext not in (".zarr", ".nc"):
            raise ValueError(f"--out must end in .zarr or .nc, got {out!r}")
        if args.plot is not None:
            pext = os.path.splitext(args.plot)[1].lower().lstrip(".")
            from matplotlib.figure import Figure
            from matplotlib.backends.backend_agg import FigureCanvasAgg

            if pext not in FigureCanvasAgg(Figure()).get_supported_filetypes():
                raise ValueError(f"--plot needs an image file name (e.g. map.png), got {args.plot!r}")
            ndim = sum(1 for v in params.values() if np.ndim(v) == 1)
            if ndim != 2:
                raise ValueError(f"--plot needs a 2-D map (two swept parameters), this one has {ndim}")
        import xarray

        xarray.Dataset({"warm": ("d", np.zeros(1))})  # xarray's one-time set-up (~1 s) off the clock

        t0 = time.perf_counter()
        ds = _sw.sweep(args.scene, outputs=outputs, rtol=args.rtol, method=args.method, backend=args.backend,
                       workers=args.workers, progress=bool(args.progress), chunk_size=args.chunk_size,
                       address=args.address, **params)
    except ValueError as e:
        return _error(str(e))
    elapsed = time.perf_counter() - t0
    n = int(ds.status.size)
    failed = int((ds.status.values < 0).sum())
    print(f"{n} points in {elapsed:.3g} s ({n / max(elapsed, 1e-12):.4g} points/s), "
          f"dims {dict(ds.sizes)}", file=sys.stderr)
    if failed:
        codes, counts = np.unique(ds.status.values[ds.status.values < 0], return_counts=True)
        detail = "; ".join(f"{c}: {k} ({_sw._core.status_message(int(c))})" for c, k in zip(codes, counts))
        print(f"warning: {failed} of {n} points failed (NaN outputs): {detail}", file=sys.stderr)
    written = [_sw.save(ds, out)]
    if args.plot is not None:
        _plot(ds, args.plot)
        written.append(args.plot)
    for path in written:
        print(path)
    return 0
