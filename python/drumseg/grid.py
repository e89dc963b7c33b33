"""A parameter map's grid: its swept axes, its scalars and its solver options, all checked.

:func:`make_grid` refuses a bad request before any allocation (issue: "requests that should
be refused before work starts"): unknown scene or parameter, values out of range, axes
that repeat or are not sorted, a map too large for this machine's memory. A :class:`Grid`
is small (only its 1-D axes) and picklable; it builds the core's columns of any range of
flat indices on demand, so that no full-size parameter array ever exists.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from . import _core, checks
from .registry import Scene, scene as get_scene

__all__ = ["Grid", "make_grid", "OUTPUTS", "VARIANCE_TABLE_MIN_PHI", "PHI_TABLE_MIN_PHI", "FILL_TABLE_MIN_PHI",
           "check_method", "check_outputs", "scene_outputs"]

#: Outputs a map can compute (those of ``drumseg._core.output_names()`` with one value per point).
OUTPUTS: Tuple[str, ...] = tuple(o for o in _core.output_names() if o not in ("u_alpha", "phi_alpha"))

#: Fewest Phi values (on the last axis) for which a map shares one ODE per mixture.
VARIANCE_TABLE_MIN_PHI = 16

#: Fewest Phi values (on the last axis) for which a size/general map builds one interpolant in Phi
#: per mixture (docs/methods.md): its nodes cost 65-129 per-point solves, so it pays from ~200 values.
PHI_TABLE_MIN_PHI = 200

#: Fewest Phi values (on the last axis) for which a map of a drum not half full builds one interpolant
#: in u0 per mixture and fill (docs/methods.md): its 34-130 nodes cost one deposition half each, a
#: point's shooting ~7, so it pays from ~50 values; 200 as for the Phi interpolant.
FILL_TABLE_MIN_PHI = 200

#: Bytes a map keeps per point and output (float64) and for its status (int32).
_BYTES_PER_OUTPUT, _BYTES_STATUS = 8, 4


def check_outputs(outputs, OUTPUTS: Sequence[str] = OUTPUTS) -> Tuple[str, ...]:
    """``outputs`` as a tuple of names among ``OUTPUTS`` (the scene's map outputs)."""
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


def check_method(method, sc: Scene, values: Mapping[str, np.ndarray]) -> str:
    """A method name the core knows; 'closed-form' only where it holds at every point."""
    if not isinstance(method, str):
        raise ValueError(f"method must be a string, got {method!r}")
    try:
        canonical = _core.method_name(method)
    except ValueError as e:
        raise ValueError(str(e)) from None
    if canonical == "closed-form":
        ok = sc.closed_form
        if not ok and all(np.ndim(values[k]) == 0 for k in sc.names):
            c = sc.coefficients(values)  # e.g. a general mixture that happens to be a surface one
            ok = bool(c["g_aa"] == c["g_ba"] and c["g_ab"] == c["g_bb"] and c["p"] == 0.0)
        if not ok:
            raise ValueError("method 'closed-form' needs the surface scene (equal amplification, "
                             f"g_aa == g_ba and g_ab == g_bb, and p = 0) at every point; scene {sc.name!r} "
                             "does not: use 'auto' or an ODE stepper")
    return method


#: Outputs of the transient (drumseg.evolve): revolutions to 50, 63, 90 % of the steady rise of the index.
EVOLVE_OUTPUTS = ("t50", "t63", "t90")


def scene_outputs(sc: Scene) -> Tuple[str, ...]:
    """The outputs a map of scene ``sc`` can compute (the thin scenes' transient times too)."""
    if sc.thick:
        from .thick import OUTPUTS as THICK_OUTPUTS

        return THICK_OUTPUTS + EVOLVE_OUTPUTS
    return OUTPUTS + EVOLVE_OUTPUTS


def _check_thick_method(method) -> str:
    from .thick import METHOD

    if method not in ("auto", METHOD):
        raise ValueError(f"method must be 'auto' or {METHOD!r} for the thick-layer scene, got {method!r}")
    return METHOD


def _check_axis(name: str, axis: np.ndarray) -> None:
    """A swept axis must be strictly monotonic: a repeated or shuffled value is a mistake."""
    if axis.size > 1:
        d = np.diff(axis)
        if not (np.all(d > 0) or np.all(d < 0)):
            k = int(np.flatnonzero(~(d > 0) if d[0] > 0 else ~(d < 0))[0])
            what = "repeats a value" if d[k] == 0 else "is not sorted"
            raise ValueError(f"{name} {what} at positions {k} and {k + 1} ({float(axis[k])!r}, {float(axis[k + 1])!r}): a swept "
                             "axis must be strictly increasing or strictly decreasing")


def _available_memory() -> int:
    """Bytes of physical memory (the most a map may hold)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - non-POSIX
        return 1 << 34


def _check_size(dims: Sequence[str], axes: Sequence[np.ndarray], n_outputs: int) -> int:
    size = 1
    for a in axes:  # Python integers: no overflow, whatever the axes
        size *= int(a.size)
    need = size * (n_outputs * _BYTES_PER_OUTPUT + _BYTES_STATUS)
    have = _available_memory()
    if need > have // 2:
        shape = " x ".join(f"{d}: {a.size}" for d, a in zip(dims, axes))
        raise ValueError(f"the map has {size:,} points ({shape}): its outputs alone need {need / 2**30:.3g} GiB, "
                         f"more than half this machine's {have / 2**30:.3g} GiB; split it into smaller maps "
                         "(or a dask cluster with several maps)")
    return size


@dataclass(frozen=True, eq=False)
class Grid:
    """A validated map: the swept axes, the scalars and the solver options."""

    scene: str
    dims: Tuple[str, ...]
    axes: Tuple[np.ndarray, ...]
    scalars: Tuple[Tuple[str, float], ...]
    outputs: Tuple[str, ...]
    rtol: float
    method: str
    nmax: int
    hmin: float
    revolutions: float = 20.0  # how long the transient runs for the outputs t50, t63, t90

    @property
    def evolve_outputs(self) -> Tuple[str, ...]:
        """The outputs that need the transient (:data:`EVOLVE_OUTPUTS`), in the order asked."""
        return tuple(o for o in self.outputs if o in EVOLVE_OUTPUTS)

    @property
    def variance_tables(self) -> bool:
        """Let the core share one ODE between the points of a mixture (docs/methods.md): when Phi
        is the last axis, with at least :data:`VARIANCE_TABLE_MIN_PHI` values, so that consecutive
        points share a mixture. A property of the map, not of a chunk: results do not depend on
        chunking."""
        return bool(self.dims) and self.dims[-1] == "Phi" and self.axes[-1].size >= VARIANCE_TABLE_MIN_PHI

    @property
    def phi_tables(self) -> bool:
        """Let the core serve size/general points (p = 0) of a mixture from one interpolant in Phi
        (docs/methods.md): when Phi is the last axis with at least :data:`PHI_TABLE_MIN_PHI` values.
        A property of the map, not of a chunk: results do not depend on chunking."""
        return bool(self.dims) and self.dims[-1] == "Phi" and self.axes[-1].size >= PHI_TABLE_MIN_PHI

    @property
    def fill_tables(self) -> bool:
        """Let the core serve points of a drum not half full (fill != 1/2) from one interpolant in u0
        per mixture and fill, without shooting (docs/methods.md): when Phi is the last axis with at
        least :data:`FILL_TABLE_MIN_PHI` values and the method is auto (the core checks). A property
        of the map, not of a chunk: results do not depend on chunking."""
        return bool(self.dims) and self.dims[-1] == "Phi" and self.axes[-1].size >= FILL_TABLE_MIN_PHI

    @property
    def shape(self) -> Tuple[int, ...]:
        return tuple(int(a.size) for a in self.axes)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    def values(self, start: int, stop: int) -> Dict[str, np.ndarray]:
        """Every parameter (scalar or array) at the flat indices [start, stop)."""
        cols: Dict[str, np.ndarray] = {k: np.float64(v) for k, v in self.scalars}
        if self.dims:
            idx = np.unravel_index(np.arange(start, stop, dtype=np.int64), self.shape)
            for name, axis, i in zip(self.dims, self.axes, idx):
                cols[name] = axis[i]
        return cols

    def core_columns(self, start: int, stop: int) -> Dict[str, np.ndarray]:
        """The columns of ``_core.solve_batch`` at the flat indices [start, stop), by the registry's
        coefficients: the same floating-point operations as :class:`drumseg.Mixture`, so a map
        point equals :func:`drumseg.solve` bit for bit."""
        return get_scene(self.scene).core_columns(self.values(start, stop), stop - start)

    @property
    def phi_last(self) -> bool:
        """Phi is the last axis: a chunk's columns are one value per row (every other axis) and the
        core takes Phi from the axis (:meth:`row_columns`, ``solve_batch(phi_axis=...)``)."""
        return bool(self.dims) and self.dims[-1] == "Phi"

    def row_columns(self, start: int, stop: int) -> Tuple[Dict[str, np.ndarray], int]:
        """The columns of ``_core.solve_batch`` in its axis form for the flat indices [start, stop) of a
        map whose last axis is Phi: one value per row of the map that the range meets (Phi, not read
        by the core, is the row's first value) and the offset of ``start`` in its row. The same
        coefficients, by the same operations, as :meth:`core_columns` gives every point of a row."""
        n_phi = int(self.axes[-1].size)
        r0, r1 = start // n_phi, (stop - 1) // n_phi + 1
        cols: Dict[str, np.ndarray] = {k: np.float64(v) for k, v in self.scalars}
        rows = r1 - r0
        if len(self.dims) > 1:
            idx = np.unravel_index(np.arange(r0, r1, dtype=np.int64), self.shape[:-1])
            for name, axis, i in zip(self.dims[:-1], self.axes[:-1], idx):
                cols[name] = axis[i]
        cols["Phi"] = np.broadcast_to(self.axes[-1][:1], (rows,))
        return get_scene(self.scene).core_columns(cols, rows), start - r0 * n_phi


def make_grid(scene, params: Mapping[str, object], outputs, rtol, method, nmax, hmin, revolutions=20.0) -> Grid:
    """Check a map request and return its :class:`Grid`; ValueError before any work."""
    revolutions = checks.real(revolutions, "revolutions", "pos", "length of the transient for t50, t63, t90")
    sc = get_scene(scene)
    values = sc.check(params)
    outs = check_outputs(outputs, scene_outputs(sc))
    rtol = checks.rtol(rtol)
    method = _check_thick_method(method) if sc.thick else check_method(method, sc, values)
    nmax = checks.integer(nmax, "nmax")
    hmin = checks.real(hmin, "hmin", "nonneg", "smallest ODE step")
    dims = tuple(k for k in params if values[k].ndim == 1)
    axes = tuple(values[k] for k in dims)
    for d, ax in zip(dims, axes):
        _check_axis(d, ax)
        ax.setflags(write=False)
    _check_size(dims, axes, len(outs))
    scalars = tuple((p.name, float(values[p.name])) for p in sc.all_params if values[p.name].ndim == 0)
    return Grid(scene=sc.name, dims=dims, axes=axes, scalars=scalars, outputs=outs, rtol=rtol, method=method,
                nmax=nmax, hmin=hmin, revolutions=revolutions)
