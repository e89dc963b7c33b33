"""Parameter maps: many model points at once, as an :class:`xarray.Dataset`.

:func:`sweep` evaluates the segregation metrics of one scene over the outer product
of 1-D parameter arrays, in bounded-memory chunks, on all cores (``backend="threads"``)
or on a ``dask.distributed`` cluster (``backend="dask"``). Every point goes through the
same C++ point solver as :func:`drumseg.solve` (``drumseg._core.solve_batch``, which
releases the GIL and runs a thread pool, one GSL workspace per thread); the results do
not depend on the number of threads, the chunk size or the backend. :func:`save` writes
a map to Zarr or NetCDF.

Example::

    import numpy as np
    from drumseg.sweep import sweep, save
    ds = sweep("surface", s=np.geomspace(1, 100, 1000), Phi=np.linspace(0.01, 0.99, 1000))
    ds.index.sel(s=10, Phi=0.3, method="nearest")
    save(ds, "surface.zarr")
"""

from __future__ import annotations

import math
import numbers
import os
import sys
import uuid
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from .solution import _check_rtol  # one rule for rtol across solve() and sweep()

__all__ = ["sweep", "save", "Grid", "SCENES", "OUTPUTS", "FLOW_PARAMETERS", "DEFAULT_CHUNK_SIZE", "solve_chunk"]

#: Parameters of each scene (besides ``Phi`` and ``fill``, which every scene takes).
SCENES: Dict[str, Tuple[str, ...]] = {
    "identical": ("a",),
    "surface": ("s", "gamma_a", "gamma_c", "a"),
    "size": ("theta", "gamma_a", "gamma_c", "a"),
    "percolation": ("p", "gamma_a", "gamma_c", "a"),
    "general": ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "p", "a"),
}

#: Parameters that must be given (they define the scene).
REQUIRED: Dict[str, Tuple[str, ...]] = {"surface": ("s",), "size": ("theta",), "percolation": ("p",)}

#: Defaults of the optional parameters (those of :class:`drumseg.Mixture` and :class:`drumseg.Drum`).
DEFAULTS: Dict[str, float] = {"gamma_a": 1.0, "gamma_c": 1.0, "a": 1.0, "g_aa": 1.0, "g_ab": 1.0,
                              "g_ba": 1.0, "g_bb": 1.0, "c_a": 1.0, "c_b": 1.0, "p": 0.0,
                              "Phi": 0.5, "fill": 0.5}

#: Flow parameters (:class:`drumseg.Flow`): they do not enter the species profile.
FLOW_PARAMETERS = ("g", "theta_r", "mu", "lam")

#: Outputs :func:`sweep` can compute (those of ``drumseg._core.output_names()``).
OUTPUTS: Tuple[str, ...] = tuple(_core.output_names())

#: Largest default chunk (points): ~5 MB of parameter columns, ~30 MB in all while it is solved.
DEFAULT_CHUNK_SIZE = 1 << 16

BACKENDS = ("threads", "dask")

#: Fewest Phi values (on the last axis) for which a map shares one ODE per mixture.
VARIANCE_TABLE_MIN_PHI = 16

# columns of _core.solve_batch, in its order
_COLUMNS = ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "p", "a", "Phi", "fill")

# (kind, long_name); kind: "pos" > 0, "frac" in (0, 1), "theta" in (-1, 1), "real" finite
_PARAM_INFO: Dict[str, Tuple[str, str]] = {
    "s": ("pos", "capture ratio gamma^c_alpha / gamma^c_beta (roughness of alpha relative to beta)"),
    "theta": ("theta", "size-difference parameter (beta larger for theta > 0)"),
    "p": ("real", "percolation screening exponent (m_alpha = exp(p u_alpha))"),
    "gamma_a": ("pos", "amplification coefficient gamma^a"),
    "gamma_c": ("pos", "capture coefficient gamma^c"),
    "a": ("pos", "slope-function amplitude A L / d_p"),
    "g_aa": ("pos", "amplification coefficient gamma^a_alpha,alpha"),
    "g_ab": ("pos", "amplification coefficient gamma^a_alpha,beta"),
    "g_ba": ("pos", "amplification coefficient gamma^a_beta,alpha"),
    "g_bb": ("pos", "amplification coefficient gamma^a_beta,beta"),
    "c_a": ("pos", "capture coefficient gamma^c_alpha"),
    "c_b": ("pos", "capture coefficient gamma^c_beta"),
    "Phi": ("frac", "mean number fraction of alpha"),
    "fill": ("frac", "filled fraction of cross-section"),
}

_RANGE_TEXT = {"pos": "> 0", "frac": "in (0, 1)", "theta": "in (-1, 1)", "real": "finite"}

_OUTPUT_INFO: Dict[str, str] = {
    "u0": "u_alpha at x = 0 (active layer at the centre of the free surface)",
    "index": "intensity of segregation over the bed (0 well mixed, 1 fully segregated)",
    "lacey": "Lacey mixing index, continuum limit, 1 - index^2 (1 well mixed, 0 segregated)",
    "phi_core": "phi_alpha on the innermost circulating streamline (x -> 0+)",
    "phi_wall": "phi_alpha on the outermost streamline, at the wall (x -> 1)",
    "asymmetry": "max over the valid band of |phi_alpha(x) - phi_alpha(-x)|",
    "loading_residual": "error of the loading condition at the returned u0",
    "nfev": "right-hand-side evaluations spent on the point",
}

_STATUS_DOC = ("0 success; 1 success, but the closure has no root on part of the erosion half (model limit, "
               "MODEL.md section 2; only detected when 'asymmetry' is among the outputs); < 0 the point failed "
               "and its outputs are NaN: " +
               "; ".join(f"{c} {_core.status_message(c)}" for c in range(-1, -8, -1)) +
               " (drumseg._core.status_message(code))")


# ------------------------------------------------------------------ validation
def _as_values(name: str, value) -> np.ndarray:
    """A parameter as a float64 array of ndim 0 (scalar) or 1 (swept), all checks done."""
    kind, _ = _PARAM_INFO[name]
    if isinstance(value, (str, bytes, bool, np.bool_)):
        raise ValueError(f"{name} must be a number or a 1-D array of numbers, got {value!r}")
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or a 1-D array of numbers, got {value!r}") from None
    if arr.ndim > 1:
        raise ValueError(f"{name} must be a scalar or a 1-D array, got shape {arr.shape}")
    if arr.ndim == 1 and arr.size == 0:
        raise ValueError(f"{name} is an empty array: give at least one value")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (no NaN or inf), range {_RANGE_TEXT[kind]}")
    ok = {"pos": lambda v: v > 0, "frac": lambda v: (v > 0) & (v < 1),
          "theta": lambda v: (v > -1) & (v < 1), "real": lambda v: np.ones_like(v, dtype=bool)}[kind](arr)
    if not np.all(ok):
        bad = arr[~np.asarray(ok)].ravel()[0]
        extra = {"Phi": " (mean number fraction of species alpha)",
                 "fill": " (filled fraction of the drum cross-section)",
                 "theta": " so that every amplification coefficient stays > 0"}.get(name, "")
        raise ValueError(f"{name} must be {_RANGE_TEXT[kind]}{extra}, got {float(bad)!r}")
    return arr


def _check_outputs(outputs) -> Tuple[str, ...]:
    if isinstance(outputs, str):
        outputs = (outputs,)
    try:
        outs = tuple(outputs)
    except TypeError:
        raise ValueError(f"outputs must be a sequence of names among {list(OUTPUTS)}, got {outputs!r}") from None
    if not outs:
        raise ValueError(f"outputs must name at least one of {list(OUTPUTS)}")
    for o in outs:
        if not isinstance(o, str) or o not in OUTPUTS:
            hint = " ('status' is always included)" if o == "status" else ""
            raise ValueError(f"unknown output {o!r}{hint}: outputs must be among {list(OUTPUTS)}")
    if len(set(outs)) != len(outs):
        raise ValueError(f"outputs has duplicates: {list(outs)}")
    return outs


def _check_int(value, name: str, allow_none: bool, minimum: int = 1) -> Optional[int]:
    if value is None and allow_none:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer >= {minimum}{' or None' if allow_none else ''}, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def _check_method(method, scene: str, values: Dict[str, np.ndarray]) -> str:
    if not isinstance(method, str):
        raise ValueError(f"method must be a string, got {method!r}")
    try:
        canonical = _core.method_name(method)
    except ValueError as e:
        raise ValueError(str(e)) from None
    if canonical == "closed-form":
        ok = scene in ("identical", "surface")
        if scene == "general":
            v = values
            ok = all(v[k].ndim == 0 for k in ("g_aa", "g_ab", "g_ba", "g_bb", "p")) and \
                v["g_aa"] == v["g_ba"] and v["g_ab"] == v["g_bb"] and v["p"] == 0.0
        if not ok:
            raise ValueError("method 'closed-form' needs the surface scene (equal amplification, "
                             f"g_aa == g_ba and g_ab == g_bb, and p = 0) at every point; scene {scene!r} "
                             "does not: use 'auto' or an ODE stepper")
    return method


# ------------------------------------------------------------------ the grid
@dataclass(frozen=True, eq=False)
class Grid:
    """A validated map: the swept axes, the scalars and the solver options.

    Small (only 1-D axes), picklable; builds the parameter columns of any flat index
    range on demand, so that no full-size parameter array ever exists.
    """

    scene: str
    dims: Tuple[str, ...]
    axes: Tuple[np.ndarray, ...]
    scalars: Tuple[Tuple[str, float], ...]
    outputs: Tuple[str, ...]
    rtol: float
    method: str
    nmax: int
    hmin: float

    @property
    def variance_tables(self) -> bool:
        """Let the core share one ODE between the points of a mixture (docs/methods.md): when Phi
        is the last axis, with at least :data:`VARIANCE_TABLE_MIN_PHI` values, so that consecutive
        points share a mixture. A property of the map, not of a chunk: results do not depend on
        chunking."""
        return bool(self.dims) and self.dims[-1] == "Phi" and self.axes[-1].size >= VARIANCE_TABLE_MIN_PHI

    @property
    def shape(self) -> Tuple[int, ...]:
        return tuple(int(a.size) for a in self.axes)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    def scene_columns(self, start: int, stop: int) -> Dict[str, np.ndarray]:
        """The scene's parameters (scalars or arrays) at the flat indices [start, stop)."""
        cols: Dict[str, Union[float, np.ndarray]] = dict(self.scalars)
        if self.dims:
            idx = np.unravel_index(np.arange(start, stop, dtype=np.int64), self.shape)
            for name, axis, i in zip(self.dims, self.axes, idx):
                cols[name] = axis[i]
        return cols

    def core_columns(self, start: int, stop: int) -> Dict[str, np.ndarray]:
        """The columns of ``_core.solve_batch`` at the flat indices [start, stop).

        The coefficients follow :class:`drumseg.Mixture`'s scene constructors exactly
        (same floating-point operations), so a map point equals :func:`drumseg.solve`.
        """
        n = stop - start
        v = self.scene_columns(start, stop)
        sc = self.scene
        if sc == "general":
            c = {k: v[k] for k in ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "p")}
        elif sc == "identical":
            c = {"g_aa": 1.0, "g_ab": 1.0, "g_ba": 1.0, "g_bb": 1.0, "c_a": 1.0, "c_b": 1.0, "p": 0.0}
        else:
            g, gc = v["gamma_a"], v["gamma_c"]
            c = {"g_aa": g, "g_ab": g, "g_ba": g, "g_bb": g, "c_a": gc, "c_b": gc, "p": 0.0}
            if sc == "surface":
                c["c_a"] = np.multiply(v["s"], gc)
            elif sc == "size":
                th = v["theta"]
                c["g_ab"] = np.multiply(g, np.add(1.0, th))
                c["g_ba"] = np.multiply(g, np.subtract(1.0, th))
            elif sc == "percolation":
                c["p"] = v["p"]
        c["a"], c["Phi"], c["fill"] = v["a"], v["Phi"], v["fill"]
        out = {}
        for k in _COLUMNS:
            col = np.asarray(c[k], dtype=np.float64)
            out[k] = np.ascontiguousarray(np.broadcast_to(col, (n,)) if col.ndim == 0 else col)
        return out


def solve_chunk(grid: Grid, start: int, stop: int, workers: int = 1) -> Dict[str, np.ndarray]:
    """Solve the points [start, stop) of ``grid`` (flat C-order indices).

    A module-level function so that dask can ship it to workers. Returns a dict with one
    float64 array per output and "status" (int32); failed points are NaN.
    """
    cols = grid.core_columns(start, stop)
    r = _core.solve_batch(cols, list(grid.outputs), rtol=grid.rtol, method=grid.method, workers=int(workers),
                          nmax=grid.nmax, hmin=grid.hmin, variance_tables=grid.variance_tables)
    r["start"] = start
    return r


def _make_grid(scene, params: dict, outputs, rtol, method, nmax, hmin) -> Grid:
    if not isinstance(scene, str) or scene not in SCENES:
        raise ValueError(f"unknown scene {scene!r}: scene must be one of {list(SCENES)}")
    allowed = SCENES[scene] + ("Phi", "fill")
    flow = [k for k in params if k in FLOW_PARAMETERS]
    if flow:
        raise ValueError(
            f"flow parameters ({', '.join(flow)}) do not affect the segregation outputs: in this model the "
            "species profile depends on the flow only through vR = (1 - x^2)/2 (pred2), so u, phi and every "
            "map output are the same for any g, theta_r, mu, lam. Leave them out (use drumseg.solve(..., "
            f"flow=drumseg.Flow(...)) for velocity profiles). Parameters of scene {scene!r}: {list(allowed)}")
    for k in params:
        if k not in allowed:
            raise ValueError(f"unknown parameter {k!r} for scene {scene!r}: valid parameters are {list(allowed)}")
    for k in REQUIRED.get(scene, ()):
        if k not in params:
            raise ValueError(f"scene {scene!r} needs the parameter {k!r} (a number or a 1-D array)")
    values = {k: _as_values(k, v) for k, v in params.items()}
    for k in allowed:
        if k not in values:
            values[k] = np.array(DEFAULTS[k])
    outs = _check_outputs(outputs)
    rtol = _check_rtol(rtol)
    method = _check_method(method, scene, values)
    nmax = _check_int(nmax, "nmax", allow_none=False)
    try:
        hmin = float(hmin)
    except (TypeError, ValueError):
        raise ValueError(f"hmin must be a number >= 0, got {hmin!r}") from None
    if not (math.isfinite(hmin) and hmin >= 0):
        raise ValueError(f"hmin must be finite and >= 0, got {hmin}")
    # derived coefficients (products) must stay finite and > 0 in float64
    if scene == "surface":
        for ext in (np.max, np.min):
            prod = float(ext(values["s"])) * float(ext(values["gamma_c"]))
            if not (math.isfinite(prod) and prod > 0):
                raise ValueError(f"s * gamma_c (the capture coefficient of alpha) must be finite and > 0 in "
                                 f"float64, got {prod} for s = {float(ext(values['s']))!r}, "
                                 f"gamma_c = {float(ext(values['gamma_c']))!r}")
    if scene == "size":
        for ext in (np.max, np.min):
            g = float(ext(values["gamma_a"]))
            for th in (float(np.max(values["theta"])), float(np.min(values["theta"]))):
                for prod in (g * (1 + th), g * (1 - th)):
                    if not (math.isfinite(prod) and prod > 0):
                        raise ValueError(f"gamma_a * (1 +- theta) must be finite and > 0 in float64, got {prod} "
                                         f"for gamma_a = {g!r}, theta = {th!r}")
    dims = tuple(k for k in params if values[k].ndim == 1)
    axes = tuple(values[k] for k in dims)
    for d, ax in zip(dims, axes):
        ax.setflags(write=False)
    scalars = tuple((k, float(values[k])) for k in allowed if values[k].ndim == 0)
    return Grid(scene=scene, dims=dims, axes=axes, scalars=scalars, outputs=outs, rtol=rtol, method=method,
                nmax=nmax, hmin=hmin)


# ------------------------------------------------------------------ backends
class _Assembler:
    """Full-size output arrays, filled chunk by chunk."""

    def __init__(self, grid: Grid):
        n = grid.size
        self.grid = grid
        self.out = {o: np.empty(n, dtype=np.float64) for o in grid.outputs}
        self.status = np.empty(n, dtype=np.int32)

    def put(self, r: dict) -> int:
        start = int(r["start"])
        st = np.asarray(r["status"])
        stop = start + st.size
        self.status[start:stop] = st
        for o in self.grid.outputs:
            self.out[o][start:stop] = r[o]
        return st.size


def _ranges(n: int, chunk: int) -> List[Tuple[int, int]]:
    return [(i, min(n, i + chunk)) for i in range(0, n, chunk)]


def _progress_bar(total: int, progress: bool, desc: str):
    from tqdm import tqdm

    return tqdm(total=total, unit="pt", unit_scale=True, delay=1.0, disable=not progress, file=sys.stderr,
                desc=desc, dynamic_ncols=True, leave=True)


def _run_threads(grid: Grid, asm: _Assembler, chunk: int, workers: Optional[int], bar) -> None:
    w = (os.cpu_count() or 1) if workers is None or workers == 0 else workers
    ranges = _ranges(grid.size, chunk)
    if w == 1 or len(ranges) < 8 * w:
        # few chunks (a thread idle at the end would cost up to 1/8 of the map): one at a
        # time, each on all w threads of the C++ pool (64-point blocks)
        for start, stop in ranges:
            bar.update(asm.put(solve_chunk(grid, start, stop, w)))
        return
    # many chunks: w side by side, one C++ thread each (solve_batch releases the GIL), so no
    # thread waits at the end of every chunk for the slowest block of its neighbour
    from concurrent.futures import ThreadPoolExecutor, as_completed

    with ThreadPoolExecutor(max_workers=w) as pool:
        futures = [pool.submit(solve_chunk, grid, start, stop, 1) for start, stop in ranges]
        for fut in as_completed(futures):
            bar.update(asm.put(fut.result()))


def _get_client(client, address):
    try:
        import distributed
    except ImportError:  # pragma: no cover - dask is an optional dependency
        raise ValueError("backend='dask' needs dask.distributed: pip install 'drumseg[dask]'") from None
    if client is not None:
        if not isinstance(client, distributed.Client):
            raise ValueError(f"client must be a distributed.Client, got {type(client).__name__}")
        return client, False
    if address is not None:
        if not isinstance(address, str):
            raise ValueError(f"address must be a scheduler address string (e.g. 'tcp://host:8786'), got {address!r}")
        return distributed.Client(address, set_as_default=False), True
    try:
        return distributed.default_client(), False
    except ValueError:
        raise ValueError("backend='dask' needs a dask.distributed cluster: pass client= or address=, or start a "
                         "distributed.Client first (no current client found)") from None


def _run_dask(grid: Grid, asm: _Assembler, chunk: int, workers: Optional[int], bar, client, address) -> None:
    client, owned = _get_client(client, address)
    try:
        from distributed import as_completed

        # each task solves one chunk on `workers` threads (default 1: dask's own worker
        # threads run chunks side by side; solve_batch releases the GIL)
        w = 1 if workers is None else workers
        tag = uuid.uuid4().hex  # unique keys: a repeated map never touches a previous one's data
        [grid_future] = client.scatter([grid], broadcast=True, hash=False)
        ranges = _ranges(grid.size, chunk)
        futures = client.map(solve_chunk, [grid_future] * len(ranges), [a for a, _ in ranges],
                             [b for _, b in ranges], [w] * len(ranges), pure=False,
                             key=[f"drumseg-sweep-{tag}-{a}" for a, _ in ranges])
        try:
            for fut in as_completed(futures, loop=client.loop):
                bar.update(asm.put(fut.result()))
                fut.release()
        finally:
            client.cancel(futures)
            client.cancel([grid_future])
    finally:
        if owned:
            client.close()


# ------------------------------------------------------------------ the Dataset
def _to_dataset(grid: Grid, asm: _Assembler):
    import xarray as xr

    from . import __version__

    shape = grid.shape
    data_vars = {}
    for o in grid.outputs:
        arr = asm.out[o].reshape(shape)
        attrs = {"long_name": _OUTPUT_INFO.get(o, o), "units": "1"}
        if o == "nfev":
            bad = ~np.isfinite(arr)
            arr = np.where(bad, -1.0, arr).astype(np.int64)
            attrs = {"long_name": _OUTPUT_INFO["nfev"], "units": "1", "comment": "-1 where not available"}
        data_vars[o] = (grid.dims, arr, attrs)
    data_vars["status"] = (grid.dims, asm.status.reshape(shape),
                           {"long_name": "solver status of the point", "comment": _STATUS_DOC})
    coords = {d: (d, np.array(ax), {"long_name": _PARAM_INFO[d][1], "units": "1"})
              for d, ax in zip(grid.dims, grid.axes)}
    attrs = {
        "description": (f"drumseg parameter map of the {grid.scene!r} scene (Chakraborty, Nott & Ravi Prakash "
                        "continuum model of radial segregation in a rotating drum): one value per grid point; "
                        "status < 0 marks failed points (NaN outputs)."),
        "scene": grid.scene,
        "rtol": grid.rtol,
        "method": grid.method,
        "drumseg_version": __version__,
        "swept": ",".join(grid.dims),
        "nmax": grid.nmax,
        "hmin": grid.hmin,
    }
    attrs.update({k: v for k, v in grid.scalars})
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)


def sweep(scene: str, *, outputs: Sequence[str] = ("index", "phi_core", "phi_wall"), rtol: float = 1e-8,
          method: str = "auto", backend: str = "threads", workers: Optional[int] = None, progress: bool = True,
          chunk_size: Optional[int] = None, client=None, address: Optional[str] = None, nmax: int = 200000,
          hmin: float = 1e-14, **params):
    """A parameter map of one scene: the segregation metrics over a grid of parameters.

    Parameters
    ----------
    scene : str
        "identical", "surface", "size", "percolation" or "general" (see
        :class:`drumseg.Mixture`).
    **params : float or 1-D array_like
        The scene's parameters (MODEL.md), each a number or a 1-D array:

        - surface: ``s`` (required, > 0; c_alpha = s gamma_c, c_beta = gamma_c), ``gamma_a``, ``gamma_c``
        - size: ``theta`` (required, in (-1, 1); g_ab = gamma_a (1+theta), g_ba = gamma_a (1-theta)),
          ``gamma_a``, ``gamma_c``
        - percolation: ``p`` (required, finite; m_alpha = exp(p u_alpha)), ``gamma_a``, ``gamma_c``
        - general: ``g_aa``, ``g_ab``, ``g_ba``, ``g_bb``, ``c_a``, ``c_b`` (> 0, default 1), ``p`` (default 0)
        - every scene: ``a`` (slope-function amplitude, > 0, default 1), ``Phi`` (mean number fraction of
          alpha, in (0, 1), default 0.5), ``fill`` (filled fraction of the cross-section, in (0, 1),
          default 0.5).

        ``gamma_a``, ``gamma_c`` default to 1. The grid is the outer product of the array-valued
        parameters, with the dimensions in keyword order; scalars are stored as attributes.
        Flow parameters (``g``, ``theta_r``, ``mu``, ``lam``) are refused with a ValueError: the
        species profile does not depend on the flow in this model (the active layer's flux is
        vR = (1 - x^2)/2 whatever the velocity, pred2), so no map output would change with them.
    outputs : sequence of str
        Among ``u0``, ``index``, ``lacey``, ``phi_core``, ``phi_wall``, ``asymmetry``,
        ``loading_residual``, ``nfev`` (MODEL.md section 7). Only what is asked for is computed.
    rtol : float
        Requested accuracy, in (0, 1), as in :func:`drumseg.solve`.
    method : str
        As in :func:`drumseg.solve`: "auto", "closed-form" (surface scene only), "rk8pd", "rkck",
        "rkf45", "rk4imp", "msbdf" (also "ode-NAME").
    backend : str
        "threads": the C++ thread pool of this process. "dask": one task per chunk on a
        ``dask.distributed`` cluster (``client``, else a new client to ``address``, else the
        current client); identical results.
    workers : int, optional
        Threads backend: threads in all (default all cores); a map of at least 8 chunks per
        thread runs its chunks side by side, one thread each, a smaller one shares every chunk
        among them. Dask backend: threads per task (default 1: dask's worker threads already
        run chunks side by side). Results do not depend on it.
    progress : bool
        A tqdm progress bar on stderr for maps that take more than about a second.
    chunk_size : int, optional
        Points per chunk (default 2**16, or size/100 but >= 8192 for smaller maps). Memory
        beyond the outputs is about 0.5 kB per point of one chunk (~30 MB at 2**16),
        whatever the size of the map.
    client : distributed.Client, optional
    address : str, optional
        Scheduler address for ``backend="dask"``.
    nmax, hmin :
        ODE step limit per integration and smallest step (as in the C++ core); a point that
        hits them is marked failed.

    Returns
    -------
    xarray.Dataset
        One float64 variable per output (``nfev`` int64), ``status`` (int32: >= 0 success,
        < 0 failed, outputs NaN; ``drumseg._core.status_message(code)``), one coordinate per
        swept parameter, and attributes ``scene``, ``rtol``, ``method``, ``drumseg_version``,
        ``description`` and the scalar parameters. A failing point never aborts the map.

    Raises
    ------
    ValueError
        For any bad input, before any point is computed, naming the parameter and its range.

    Notes
    -----
    Status 1 (the closure has no root on part of the erosion half, a model limit) is only
    detected when the erosion half is integrated, i.e. in asymmetric scenes with
    ``"asymmetry"`` among the outputs; the other outputs do not need that half.
    """
    import xarray  # noqa: F401  (needed for the result: fail before the work, not after)

    grid = _make_grid(scene, params, outputs, rtol, method, nmax, hmin)
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}: backend must be one of {list(BACKENDS)}")
    workers = _check_int(workers, "workers", allow_none=True)
    chunk = _check_int(chunk_size, "chunk_size", allow_none=True)
    if chunk is None:  # 2^16, smaller for small maps so that the progress bar moves; >= 8192 so that the
        # per-chunk barrier (thread start, last block) stays below ~1% of the chunk
        chunk = min(DEFAULT_CHUNK_SIZE, max(8192, -(-grid.size // 100)))
    if not isinstance(progress, (bool, np.bool_)):
        raise ValueError(f"progress must be True or False, got {progress!r}")
    if backend == "threads" and (client is not None or address is not None):
        raise ValueError("client and address only apply to backend='dask'")

    asm = _Assembler(grid)
    with _progress_bar(grid.size, bool(progress), f"drumseg map {grid.scene}") as bar:
        if backend == "threads":
            _run_threads(grid, asm, chunk, workers, bar)
        else:
            _run_dask(grid, asm, chunk, workers, bar, client, address)
    return _to_dataset(grid, asm)


# ------------------------------------------------------------------ files
def _chunks(shape: Tuple[int, ...], target: int = 1 << 20) -> Tuple[int, ...]:
    """A chunk shape of at most ~target elements: halve the leading dims first."""
    c = list(shape)
    k = 0
    while c and int(np.prod(c)) > target:
        while k < len(c) - 1 and c[k] == 1:
            k += 1
        c[k] = max(1, (c[k] + 1) // 2)
    return tuple(max(1, v) for v in c)


def save(ds, path: Union[str, os.PathLike]) -> str:
    """Write a map from :func:`sweep` to Zarr (``*.zarr``) or NetCDF-4 (``*.nc``).

    Zarr is written in format 2 with consolidated metadata (readable by every zarr and
    xarray version: ``xarray.open_zarr(path)``); NetCDF-4 with lossless zlib compression
    (``xarray.open_dataset(path)``). Both round-trip values (NaN included), dtypes,
    coordinates and attributes. An existing file is overwritten. Returns the path.
    """
    import xarray as xr

    if not isinstance(ds, xr.Dataset):
        raise ValueError(f"ds must be an xarray.Dataset (the result of sweep), got {type(ds).__name__}")
    p = os.fspath(path)
    ext = os.path.splitext(p.rstrip("/\\"))[1].lower()
    if ext not in (".zarr", ".nc"):
        raise ValueError(f"path must end in .zarr (Zarr) or .nc (NetCDF), got {p!r}")
    encoding = {}
    for name, var in ds.data_vars.items():
        ch = _chunks(var.shape)
        if ext == ".zarr":
            encoding[name] = {"chunks": ch} if var.ndim else {}
        else:
            enc = {"zlib": True, "complevel": 4, "shuffle": True}
            if var.ndim:
                enc["chunksizes"] = ch
            encoding[name] = enc
    if ext == ".zarr":
        ds.to_zarr(p, mode="w", zarr_format=2, consolidated=True, encoding=encoding)
    else:
        ds.to_netcdf(p, engine="netcdf4", format="NETCDF4", encoding=encoding)
    return p
