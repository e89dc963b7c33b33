"""Parameter maps: many model points at once, as an :class:`xarray.Dataset`.

:func:`sweep` evaluates the segregation metrics of one scene over the outer product
of 1-D parameter arrays, in bounded-memory chunks, on all cores (``backend="threads"``)
or on a ``dask.distributed`` cluster (``backend="dask"``). Every point goes through the
same C++ point solver as :func:`drumseg.solve` (``drumseg._core.solve_batch``, which
releases the GIL and runs a thread pool, one GSL workspace per thread); the results do
not depend on the number of threads, the chunk size or the backend.
:func:`drumseg.save` writes a map to Zarr or NetCDF. The scenes and their parameters are
those of :mod:`drumseg.registry`; the grid and its checks live in :mod:`drumseg.grid`.

Ctrl-C stops a map within about a second (the core checks a flag between points) and raises
:class:`MapInterrupted`, which says how much was done; nothing half-computed is returned.

Example::

    import numpy as np
    from drumseg import sweep, save
    ds = sweep("surface", s=np.geomspace(1, 100, 1000), Phi=np.linspace(0.01, 0.99, 1000))
    ds.index.sel(s=10, Phi=0.3, method="nearest")
    save(ds, "surface.zarr")
"""

from __future__ import annotations

import os
import sys
import uuid
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _core, checks
from .grid import OUTPUTS, Grid, make_grid
from .registry import scene as scene_spec

__all__ = ["sweep", "solve_chunk", "MapInterrupted", "OUTPUTS", "DEFAULT_CHUNK_SIZE", "BACKENDS"]

#: Largest default chunk (points): ~5 MB of parameter columns, ~30 MB in all while it is solved.
DEFAULT_CHUNK_SIZE = 1 << 16

BACKENDS = ("threads", "dask")

_OUTPUT_INFO: Dict[str, str] = {
    "u0": "u_alpha at x = 0 (active layer at the centre of the free surface)",
    "index": "intensity of segregation over the bed (0 well mixed, 1 fully segregated)",
    "lacey": "Lacey mixing index, continuum limit, 1 - index^2 (1 well mixed, 0 segregated)",
    "phi_core": "phi_alpha on the innermost circulating streamline (x -> 0+)",
    "phi_wall": "phi_alpha on the outermost streamline, at the wall (x -> 1)",
    "asymmetry": "max over the valid band of |phi_alpha(x) - phi_alpha(-x)|",
    "loading_residual": "error of the loading condition at the returned u0",
    "nfev": "right-hand-side evaluations spent on the point",
    "t50": "revolutions from a mixed start to 50 % of the steady rise of the index (drumseg.evolve)",
    "t63": "revolutions from a mixed start to 63 % of the steady rise of the index (drumseg.evolve)",
    "t90": "revolutions from a mixed start to 90 % of the steady rise of the index (drumseg.evolve)",
    "index_drum": "intensity of segregation over the whole cross-section, layer included (thick scene)",
    "x_min": "label of the innermost bed circle that reaches the layer (thick scene)",
    "inventory_error": "relative error of the alpha inventory (thick scene)",
    "newton_iterations": "Newton iterations of the steady solve (thick scene)",
}


def _status_doc() -> str:
    """Every status code the core knows, with its message (for the Dataset's status variable)."""
    codes = [c for c in range(-20, 20) if _core.status_message(c) != "unknown status"]
    return ("status >= 0: success (> 0: success with a model limit named by its message); < 0: the point failed "
            "and its outputs are NaN. " + "; ".join(f"{c}: {_core.status_message(c)}" for c in codes) +
            " (drumseg._core.status_message(code))")


def solve_chunk(grid: Grid, start: int, stop: int, workers: int = 1, cancel=None,
                out: Optional[Dict[str, np.ndarray]] = None) -> Dict[str, np.ndarray]:
    """Solve the points [start, stop) of ``grid`` (flat C-order indices).

    A module-level function so that dask can ship it to workers. Returns a dict with one
    float64 array per output and "status" (int32); failed points are NaN. ``cancel``: a
    ``_core.CancelToken`` that stops the chunk between points (``_core.Cancelled``). ``out``:
    the arrays to write into (views of the map's outputs), returned in the dict.
    """
    if scene_spec(grid.scene).thick:
        return _thick_chunk(grid, start, stop, workers)
    if grid.evolve_outputs:
        return _evolve_chunk(grid, start, stop, workers, cancel)
    kw = _chunk_form(grid, start, stop, out)
    cols = kw.pop("columns")
    if cancel is not None:
        kw["cancel"] = cancel
    if grid.phi_tables:
        kw["phi_tables"] = True
    if grid.fill_tables:
        kw["fill_tables"] = True
    r = _core.solve_batch(cols, list(grid.outputs), rtol=grid.rtol, method=grid.method, workers=int(workers),
                          nmax=grid.nmax, hmin=grid.hmin, variance_tables=grid.variance_tables, **kw)
    r["start"] = start
    return r


def _evolve_chunk(grid: Grid, start: int, stop: int, workers: int, cancel) -> Dict[str, np.ndarray]:
    """A chunk with transient outputs (t50, t63, t90: ``_core.evolve_batch``, drumseg.evolve's core) and
    the steady ones beside them; a point's status is the worse of the two."""
    cols = grid.core_columns(start, stop)
    ev = _core.evolve_batch(dict(cols, revolutions=np.full(stop - start, grid.revolutions)), rtol=grid.rtol,
                            method=grid.method, workers=int(workers), nmax=grid.nmax)
    steady = [o for o in grid.outputs if o not in grid.evolve_outputs]
    r = {o: np.asarray(ev[o], dtype=np.float64) for o in grid.evolve_outputs}
    status = np.asarray(ev["status"], dtype=np.int32)
    if steady:
        s = _core.solve_batch(cols, steady, rtol=grid.rtol, method=grid.method, workers=int(workers), nmax=grid.nmax,
                              hmin=grid.hmin, **({} if cancel is None else {"cancel": cancel}))
        r.update({o: s[o] for o in steady})
        status = np.where(np.asarray(s["status"]) < 0, np.asarray(s["status"]), status)
    r["status"], r["start"] = status, start
    return r


def _thick_chunk(grid: Grid, start: int, stop: int, workers: int) -> Dict[str, np.ndarray]:
    """A chunk of a thick-layer map: the scene's own columns to ``_core.thick_batch``; t50, t63, t90 from
    ``drumseg.evolve`` point by point (its thick default tolerance, 1e-3 a step: seconds a point)."""
    sc = scene_spec(grid.scene)
    cols = grid.core_columns(start, stop)
    steady = [o for o in grid.outputs if o not in grid.evolve_outputs] or ["index"]
    r = _core.thick_batch(*(cols[k] for k in sc.columns), outputs=steady, tol=min(grid.rtol, 1e-8),
                          threads=int(workers))
    if grid.evolve_outputs:
        r.update(_thick_rise_times(grid, cols, sc, r))
    r["start"] = start
    return r


def _thick_rise_times(grid: Grid, cols, sc, r) -> Dict[str, np.ndarray]:
    """t50, t63, t90 of each point's thick transient (drumseg.evolve); a failed transient fails the point."""
    from .evolution import evolve
    from .scenes import Drum

    n = len(r["status"])
    times = {o: np.full(n, np.nan) for o in grid.evolve_outputs}
    status = np.asarray(r["status"], dtype=np.int32).copy()
    for i in range(n):
        if status[i] < 0:
            continue
        mixture = sc.mixture(**{k: float(cols[k][i]) for k in ("eps", "Lambda", "Pe")})
        ev = evolve(mixture, float(cols["Phi"][i]), Drum(float(cols["fill"][i])), grid.revolutions)
        if not ev.attrs["success"]:
            status[i] = int(ev.attrs["status"])
            continue
        for o in grid.evolve_outputs:
            times[o][i] = float(ev[o])
    r["status"] = status
    return times


def _chunk_form(grid: Grid, start: int, stop: int, out) -> Dict[str, object]:
    """The columns of a chunk, in the core's axis form when Phi is the last axis (one value per row,
    Phi from the axis: no column per point on the Python side), and the output arrays if given."""
    kw: Dict[str, object] = {} if out is None else {"out": out}
    if grid.phi_last:
        kw["columns"], first = grid.row_columns(start, stop)
        kw.update(phi_axis=grid.axes[-1], first=first, size=stop - start)
    else:
        kw["columns"] = grid.core_columns(start, stop)
    return kw


# ------------------------------------------------------------------ backends
class _Assembler:
    """Full-size output arrays, filled chunk by chunk."""

    def __init__(self, grid: Grid):
        n = grid.size
        self.grid = grid
        self.done = 0
        self.out = {o: np.empty(n, dtype=np.float64) for o in grid.outputs}
        self.status = np.empty(n, dtype=np.int32)

    def views(self, start: int, stop: int) -> Dict[str, np.ndarray]:
        """The slices [start, stop) of the outputs, for the core to write into (``out=``)."""
        v = {o: self.out[o][start:stop] for o in self.grid.outputs}
        v["status"] = self.status[start:stop]
        return v

    def put(self, r: dict) -> int:
        start = int(r["start"])
        st = np.asarray(r["status"])
        stop = start + st.size
        if not np.shares_memory(st, self.status):  # (written in place through views())
            self.status[start:stop] = st
            for o in self.grid.outputs:
                self.out[o][start:stop] = r[o]
        self.done += st.size
        return st.size


def _ranges(n: int, chunk: int) -> List[Tuple[int, int]]:
    return [(i, min(n, i + chunk)) for i in range(0, n, chunk)]


def _progress_bar(total: int, progress: bool, desc: str):
    from tqdm import tqdm

    return tqdm(total=total, unit="pt", unit_scale=True, delay=1.0, disable=not progress, file=sys.stderr,
                desc=desc, dynamic_ncols=True, leave=True)


def _cancel_token():
    """A token the C++ batch checks between points (None with a core that has none)."""
    token = getattr(_core, "CancelToken", None)
    return None if token is None else token()


def _run_threads(grid: Grid, asm: _Assembler, chunk: int, workers: Optional[int], bar, cancel) -> None:
    w = (os.cpu_count() or 1) if workers is None or workers == 0 else workers
    ranges = _ranges(grid.size, chunk)
    if w == 1 or len(ranges) < 8 * w:
        # few chunks (a thread idle at the end would cost up to 1/8 of the map): one at a
        # time, each on all w threads of the C++ pool (64-point blocks); the core itself
        # notices Ctrl-C between points (it polls Python's signal flag while it waits)
        for start, stop in ranges:
            bar.update(asm.put(solve_chunk(grid, start, stop, w, cancel, asm.views(start, stop))))
        return
    # many chunks: w side by side, one C++ thread each (solve_batch releases the GIL), so no
    # thread waits at the end of every chunk for the slowest block of its neighbour
    from concurrent.futures import ThreadPoolExecutor, as_completed

    pool = ThreadPoolExecutor(max_workers=w)
    try:
        futures = [pool.submit(solve_chunk, grid, start, stop, 1, cancel, asm.views(start, stop))
                   for start, stop in ranges]
        for fut in as_completed(futures):
            bar.update(asm.put(fut.result()))
    except BaseException:
        # Ctrl-C (or any error) in this thread: the running chunks stop at their next point,
        # the queued ones never start
        if cancel is not None:
            cancel.cancel()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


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
                           {"long_name": "solver status of the point", "comment": _status_doc()})
    sc = scene_spec(grid.scene)
    coords = {d: (d, np.array(ax), {"long_name": sc.param(d).long_name, "units": "1"})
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
          hmin: float = 1e-14, revolutions: float = 20.0, **params):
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
        ``loading_residual``, ``nfev`` (MODEL.md section 7), and the transient's ``t50``, ``t63``,
        ``t90`` (revolutions from a mixed start to that share of the steady rise of the index,
        :func:`drumseg.evolve`; NaN where not reached within ``revolutions``). The thick scene has
        ``index``, ``lacey``, ``phi_core``, ``phi_wall``, ``index_drum``, ``x_min``,
        ``inventory_error``, ``newton_iterations``. Only what is asked for is computed.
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
    revolutions : float
        Length of the transient run for ``t50``, ``t63``, ``t90`` (default 20 revolutions).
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
    MapInterrupted
        Ctrl-C during the map (a ``KeyboardInterrupt`` saying how many points were done).

    Notes
    -----
    The status codes (the ``status`` variable's ``comment`` lists them all, docs/limits.md says
    what to do about each): 0 success; 1, 2, 3 success at a model limit on the erosion half
    (1: no closure root on part of it; 2: and a composition-dependent velocity is undefined;
    3: u_alpha driven out of [0, 1] there); -1 step limit, -2 step below hmin, -3 other ODE
    failure, -4 shooting, -5 quadrature, -6 velocity, -7 parameters out of range, -8 the loading
    identity violated, -9 no closure root on the deposition half (no bed to measure), -10 a
    metric outside its range, -11 u0 ill-conditioned beyond the ODE's precision. Codes 1-3 are
    only detected when the erosion half is integrated, i.e. in asymmetric scenes with
    ``"asymmetry"`` among the outputs; every other output, and so every status < 0, is the same
    whatever outputs are asked for.
    """
    import xarray  # noqa: F401  (needed for the result: fail before the work, not after)

    grid = make_grid(scene, params, outputs, rtol, method, nmax, hmin, revolutions)
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}: backend must be one of {list(BACKENDS)}")
    workers = checks.integer(workers, "workers", allow_none=True)
    chunk = checks.integer(chunk_size, "chunk_size", allow_none=True)
    if chunk is None:  # 2^16, smaller for small maps so that the progress bar moves; >= 8192 so that the
        # per-chunk barrier (thread start, last block) stays below ~1% of the chunk
        chunk = min(DEFAULT_CHUNK_SIZE, max(8192, -(-grid.size // 100)))
    if not isinstance(progress, (bool, np.bool_)):
        raise ValueError(f"progress must be True or False, got {progress!r}")
    if backend == "threads" and (client is not None or address is not None):
        raise ValueError("client and address only apply to backend='dask'")

    asm = _Assembler(grid)
    try:
        with _progress_bar(grid.size, bool(progress), f"drumseg map {grid.scene}") as bar:
            if backend == "threads":
                _run_threads(grid, asm, chunk, workers, bar, _cancel_token())
            else:
                _run_dask(grid, asm, chunk, workers, bar, client, address)
    except KeyboardInterrupt:
        raise MapInterrupted(asm.done, grid.size) from None
    return _to_dataset(grid, asm)


class MapInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped a map: ``done`` of ``total`` points were computed and none is returned."""

    def __init__(self, done: int, total: int):
        super().__init__(f"map interrupted: {done:,} of {total:,} points were done; nothing was returned "
                         "or written")
        self.done, self.total = done, total
