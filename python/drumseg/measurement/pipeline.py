"""``drumseg.measure``: particle snapshots of a drum -> the model's profile phi_alpha(x) and metrics.

The steps, each in its own module: the free surface of every snapshot fitted as a line
(:mod:`.surface`), the flowing layer told apart from the bed (:mod:`.layer`), the bed binned
by radius and mapped to the model's coordinate x (:mod:`.profile`), block-averaged errors,
and the metrics of ``drumseg.solve`` (:mod:`.metrics`). docs/measure.md explains the choices
and shows them on the shared DEM run.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple, Union

import numpy as np

from .layer import depth_interface, estimate_omega, velocity_interface
from .metrics import metrics_of
from .profile import block_ratios, block_slices, radial_bins
from .snapshots import Snapshot, Snapshots
from .surface import chord_geometry, fit_surface, surface_frame

__all__ = ["measure"]

_PLANE = {"z": ("x", "y", "vx", "vy"), "x": ("y", "z", "vy", "vz"), "y": ("x", "z", "vx", "vz")}
_FRACTIONS = {2: ("number", "area"), 3: ("number", "volume")}


def _check_choice(value, name: str, allowed: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


def _positive(value, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def _as_snapshots(snapshots) -> Snapshots:
    if isinstance(snapshots, Snapshots):
        return snapshots
    if isinstance(snapshots, Snapshot):
        return Snapshots([snapshots])
    if isinstance(snapshots, (list, tuple)) and snapshots and all(isinstance(s, Snapshot) for s in snapshots):
        return Snapshots(list(snapshots))
    raise ValueError("snapshots must be a drumseg.measurement.Snapshots (from read_lammps, read_csv, read_vtu "
                     f"or Snapshots.from_arrays), a Snapshot or a list of them, got {type(snapshots).__name__}")


def _dimension(snaps: Snapshots) -> int:
    if not snaps.has_z:
        return 2
    z = snaps[0].z
    return 3 if float(np.ptp(z)) > 0 else 2


class _Frame:
    """One snapshot in the drum's plane: (h, u) about the centre, u up, always turning ccw."""

    def __init__(self, snap: Snapshot, dim: int, axis: str, centre, mirror: bool, slab, weight_of):
        hname, uname, vhname, vuname = _PLANE[axis] if dim == 3 else _PLANE["z"]
        keep = np.ones(len(snap), bool)
        if slab is not None:
            a = getattr(snap, axis)
            keep = (a >= slab[0]) & (a < slab[1])
        sign = -1.0 if mirror else 1.0  # cw data mirrored in h: the algorithm sees ccw only
        self.h = sign * (getattr(snap, hname)[keep] - centre[0])
        self.u = getattr(snap, uname)[keep] - centre[1]
        self.type = snap.type[keep]
        self.radius = snap.radius[keep] if snap.radius is not None else np.zeros(self.h.size)
        self.weight = weight_of(self.radius)
        self.vh = self.vu = None
        if snap.vx is not None and getattr(snap, vhname) is not None:
            self.vh = sign * getattr(snap, vhname)[keep]
            self.vu = getattr(snap, vuname)[keep]
        self.r = np.hypot(self.h, self.u)
        self.timestep = snap.timestep


def _weight_function(fraction: str):
    if fraction == "number":
        return lambda r: np.ones_like(r)
    if fraction == "area":
        return lambda r: np.pi * r ** 2
    return lambda r: (4.0 / 3.0) * np.pi * r ** 3


def _check_drum(frames, drum_radius: float, centre) -> None:
    """The grains must lie in the drum about the given centre (else centre/radius are wrong)."""
    allh = np.concatenate([f.h for f in frames[:: max(1, len(frames) // 20)]])
    allu = np.concatenate([f.u for f in frames[:: max(1, len(frames) // 20)]])
    if not (allh.min() < 0 < allh.max()) or not allu.min() < 0:
        raise ValueError(f"centre {tuple(centre)} lies outside the grains (they span h in [{allh.min():.4g}, "
                         f"{allh.max():.4g}], u in [{allu.min():.4g}, {allu.max():.4g}] about it): check centre")
    for k, f in enumerate(frames):
        out = f.r - f.radius > drum_radius * (1 + 1e-6) + 2 * float(f.radius.max(initial=0.0))
        if np.any(out):
            raise ValueError(f"snapshot {k}: {int(out.sum())} grains lie outside the drum (up to r = "
                             f"{float(f.r.max()):.4g} from the centre {tuple(centre)}, drum_radius "
                             f"{drum_radius:.4g}): check centre and drum_radius")


def measure(snapshots, drum_radius: float, centre: Tuple[float, float] = (0.0, 0.0), rotation: str = "ccw",
            steady_from: int = 0, fraction: str = "number", alpha: Optional[int] = None, axis: str = "z",
            slab: Optional[Tuple[float, float]] = None, layer: str = "velocity",
            layer_depth: Optional[float] = None, bins: Union[int, Sequence[float]] = 12, *,
            blocks: int = 8, omega: Optional[float] = None, layer_threshold: float = 0.0,
            surface_span: float = 0.6):
    """The model's profile phi_alpha(x), its metrics and the drum geometry, from particle snapshots.

    Parameters
    ----------
    snapshots : Snapshots
        From :func:`read_lammps`, :func:`read_csv`, :func:`read_vtu` or
        :meth:`Snapshots.from_arrays`; lab-frame positions, species, radii, velocities
        (when ``layer="velocity"``), gravity along -y (along -z in 3-D with axis x or y).
    drum_radius : float
        Inner radius of the drum, data units.
    centre : (float, float)
        The drum axis in the cross-section plane: (x, y) for axis z, (y, z) for axis x,
        (x, z) for axis y.
    rotation : "ccw" or "cw"
        Sense of rotation as seen in that plane with its first coordinate to the right and
        the second up (LAMMPS' omega > 0 about +z is "ccw").
    steady_from : int
        Skip the first K snapshots (the transient) for the profile and the metrics; the
        index series covers all.
    fraction : "number", "area" (2-D) or "volume" (3-D)
        The measure of ``phi_alpha`` and ``Phi``: the paper's fractions are number
        fractions; area/volume weighs each grain by pi r^2 / (4/3) pi r^3.
    alpha : int, optional
        The species (type label) whose fraction is measured; default the type with the
        smaller mean radius.
    axis : "x", "y" or "z"
        The drum's axis (3-D data only).
    slab : (lo, hi), optional
        Keep the grains with lo <= (axis coordinate) < hi (3-D).
    layer : "velocity" or "depth"
        How the flowing layer is told from the bed (see :mod:`drumseg.measurement.layer`).
    layer_depth : float, optional
        The flowing layer's thickness at mid-chord for ``layer="depth"`` (required there).
    bins : int or array
        Number of equal radial bins on [0, drum_radius], or their edges.
    blocks : int
        Contiguous blocks of steady snapshots for the standard errors (>= 2; fewer
        snapshots than blocks: one block per snapshot). Blocks must be longer than the
        time the bed's composition stays correlated (one revolution is safe).
    omega : float, optional
        The drum's angular speed (``layer="velocity"``); default the median angular
        velocity of the grains at r > 0.7 R.
    layer_threshold : float
        In [0, 1): bed cells move along the surface, relative to solid-body rotation, no
        more downslope than ``(1 - layer_threshold)`` of the solid-body speed there.
    surface_span : float
        Middle fraction of the chord whose surface points fix the surface line.

    Returns
    -------
    xarray.Dataset
        ``phi_alpha``, ``phi_alpha_err``, ``count``, ``x_lo``, ``x_hi``, ``r_lo``, ``r_hi``,
        ``bed_area`` against ``x`` (also coordinate ``r``); scalars ``index``, ``lacey``,
        ``phi_core``, ``phi_wall``, ``Phi`` with ``*_err``; ``index_series``,
        ``surface_angle_series``, ``surface_offset_series``, ``turning`` against ``snapshot``
        (coordinate ``timestep``); ``layer_thickness`` against ``s_over_L``; the dead core (fill > 1/2)
        as ``core_phi_alpha`` (``_err``, ``core_count``) against ``r_core``; the geometry
        and settings in attributes (docs/measure.md).
    """
    import xarray as xr

    from .. import __version__

    snaps = _as_snapshots(snapshots)
    R = _positive(drum_radius, "drum_radius")
    try:
        cx, cy = (float(c) for c in centre)
    except (TypeError, ValueError):
        raise ValueError(f"centre must be a pair of numbers, got {centre!r}") from None
    if not (math.isfinite(cx) and math.isfinite(cy)):
        raise ValueError(f"centre must be finite, got {centre!r}")
    rotation = _check_choice(rotation, "rotation", ("ccw", "cw"))
    layer = _check_choice(layer, "layer", ("velocity", "depth"))
    axis = _check_choice(axis, "axis", ("x", "y", "z"))
    n = len(snaps)
    if isinstance(steady_from, bool) or not isinstance(steady_from, (int, np.integer)) or not 0 <= steady_from < n:
        raise ValueError(f"steady_from must be an integer in [0, {n - 1}] (snapshots to skip; there are {n}), "
                         f"got {steady_from!r}")
    n_steady = n - int(steady_from)
    if isinstance(blocks, bool) or not isinstance(blocks, (int, np.integer)) or blocks < 2:
        raise ValueError(f"blocks must be an integer >= 2, got {blocks!r}")
    if n_steady < 2:
        raise ValueError(f"the standard errors need >= 2 steady snapshots; steady_from={steady_from} leaves "
                         f"{n_steady} of {n}")
    dim = _dimension(snaps)
    if not isinstance(fraction, str) or fraction not in _FRACTIONS[dim]:
        raise ValueError(f"fraction must be one of {', '.join(map(repr, _FRACTIONS[dim]))} for {dim}-D data, "
                         f"got {fraction!r}")
    if slab is not None:
        if dim != 3:
            raise ValueError("slab needs 3-D data (a z coordinate that varies)")
        try:
            slab = (float(slab[0]), float(slab[1]))
        except (TypeError, ValueError, IndexError):
            raise ValueError(f"slab must be a pair (lo, hi) along the axis, got {slab!r}") from None
        if not slab[0] < slab[1]:
            raise ValueError(f"slab must have lo < hi, got {slab}")
    if fraction != "number" and not snaps.has_radius:
        raise ValueError(f"fraction={fraction!r} needs grain radii (a radius or diameter column)")
    if layer == "velocity":
        if not snaps.has_velocity or (dim == 3 and axis != "z" and snaps[0].vz is None):
            raise ValueError("layer='velocity' needs velocity columns (vx, vy[, vz]); the data has none: "
                             "use layer='depth' with layer_depth= (the flowing layer's thickness at mid-chord)")
        if layer_depth is not None:
            raise ValueError("layer_depth is for layer='depth'; layer='velocity' finds the interface itself")
    else:
        if layer_depth is None:
            raise ValueError("layer='depth' needs layer_depth (the flowing layer's thickness at mid-chord, "
                             "data units)")
        layer_depth = _positive(layer_depth, "layer_depth")

    # --- species -----------------------------------------------------------------------
    types = np.unique(np.concatenate([s.type for s in snaps.frames[:: max(1, n // 20)]] + [snaps[-1].type]))
    if types.size < 2:
        raise ValueError(f"only one species (type {types[0]}) in the data: measure needs two")
    if types.size > 2:
        raise ValueError(f"{types.size} species (types {types.tolist()}) in the data: measure needs exactly two "
                         "(select the grains first, e.g. leave wall particles out)")
    if alpha is None:
        if not snaps.has_radius:
            raise ValueError("alpha= is needed: without radii the smaller species cannot be told")
        s0 = snaps[steady_from]
        mean_r = [float(np.mean(s0.radius[s0.type == t])) if np.any(s0.type == t) else math.inf for t in types]
        alpha = int(types[int(np.argmin(mean_r))])
    elif int(alpha) not in types.tolist():
        raise ValueError(f"alpha must be one of the species in the data {types.tolist()}, got {alpha!r}")
    alpha = int(alpha)

    # --- frames, drum, surface ------------------------------------------------------------
    weight_of = _weight_function(fraction)
    frames = [_Frame(s, dim, axis, (cx, cy), rotation == "cw", slab, weight_of) for s in snaps]
    for k, f in enumerate(frames):
        if f.h.size == 0:
            raise ValueError(f"snapshot {k}: no grains{' in the slab' if slab else ''}")
    _check_drum(frames, R, (cx, cy))
    lines = [fit_surface(f.h, f.u, f.radius, R, span=surface_span) for f in frames]
    theta_k = np.array([ln.theta for ln in lines])
    d_k = np.array([ln.d for ln in lines])
    steady = slice(int(steady_from), n)
    theta, d = float(np.mean(theta_k[steady])), float(np.mean(d_k[steady]))
    if math.degrees(theta) < -1.0:
        raise ValueError(f"the free surface slopes the wrong way for rotation={rotation!r} (it falls by "
                         f"{-math.degrees(theta):.1f} degrees towards the side the bed turns to): check rotation")
    geo = chord_geometry(d, R)
    L, beta = geo["L"], geo["beta"]

    # --- flowing layer -------------------------------------------------------------------
    sL, depth = [], []
    for f, ln in zip(frames, lines):
        s, dep = surface_frame(f.h, f.u, ln.theta, ln.d)
        sL.append(s / L)
        depth.append(dep)
    omega_used = math.nan
    if layer == "velocity":
        st = range(int(steady_from), n)
        if omega is None:
            omega_used = estimate_omega([frames[k].h for k in st], [frames[k].u for k in st],
                                        [frames[k].vh for k in st], [frames[k].vu for k in st], R)
            if omega_used == 0:
                raise ValueError("the grains near the wall do not turn (median angular velocity 0): "
                                 "the drum is at rest in the steady window; check steady_from")
            if not omega_used > 0:
                raise ValueError(f"rotation={rotation!r} but the grains near the wall turn the other way "
                                 f"(median angular velocity {omega_used:.4g}): check rotation")
        else:
            omega_used = _positive(omega, "omega")
        v_s, v_sb = [], []
        for k in st:  # velocity along each snapshot's surface, and that of solid-body rotation there
            c, sn = math.cos(lines[k].theta), math.sin(lines[k].theta)
            v_s.append(frames[k].vh * c + frames[k].vu * sn)
            v_sb.append(omega_used * (depth[k] + lines[k].d))
        mean_diam = 2.0 * float(np.mean(np.concatenate([frames[k].radius for k in st])))
        cell = mean_diam if mean_diam > 0 else R / 40.0
        interface = velocity_interface(np.concatenate([sL[k] for k in st]), np.concatenate([depth[k] for k in st]),
                                       np.concatenate(v_s), np.concatenate(v_sb), cell, layer_threshold)
    else:
        interface = depth_interface(layer_depth)

    # --- bins and sums per snapshot --------------------------------------------------------
    rb = radial_bins(bins, R, d, L)
    nb = rb.edges.size - 1
    S_a = np.zeros((n, nb))
    S_t = np.zeros((n, nb))
    N_b = np.zeros((n, nb))
    W_a = np.zeros(n)
    W_t = np.zeros(n)
    # A snapshot whose outer grains turn at less than half the drum's speed (e.g. the settled bed
    # before rotation starts) has no flowing layer: all its grains below the surface are bed.
    turning = np.ones(n, dtype=np.int8)
    if layer == "velocity":
        for k, f in enumerate(frames):
            turning[k] = estimate_omega([f.h], [f.u], [f.vh], [f.vu], R, empty_ok=True) >= 0.5 * omega_used
    for k, f in enumerate(frames):
        is_a = f.type == alpha
        W_a[k], W_t[k] = f.weight[is_a].sum(), f.weight.sum()
        bed = depth[k] > (interface(sL[k]) if turning[k] else 0.0)
        b = rb.index_of(f.r)
        m = bed & (b >= 0)
        S_t[k] = np.bincount(b[m], weights=f.weight[m], minlength=nb)
        S_a[k] = np.bincount(b[m], weights=(f.weight * is_a)[m], minlength=nb)
        N_b[k] = np.bincount(b[m], minlength=nb)
    st_idx = np.arange(int(steady_from), n)
    if S_t[st_idx].sum() == 0:
        raise ValueError("no grains in the bed: every grain is in the flowing layer or above the surface "
                         f"(layer={layer!r}, interface at mid-chord {interface.mid_depth:.4g}); check layer_depth, "
                         "layer_threshold, centre and drum_radius")
    blk = [st_idx[i] for i in block_slices(n_steady, blocks)]
    B = len(blk)
    keep = np.all(np.stack([S_t[i].sum(axis=0) > 0 for i in blk]), axis=0)
    if not np.any(keep):
        raise ValueError("no radial bin holds bed grains in every block of snapshots: use fewer bins or blocks")
    dropped = [f"[{rb.edges[j]:.4g}, {rb.edges[j + 1]:.4g})" for j in range(nb) if not keep[j]]

    with np.errstate(invalid="ignore", divide="ignore"):
        phi = S_a[st_idx].sum(axis=0) / S_t[st_idx].sum(axis=0)
    phi_blocks = block_ratios(S_a, S_t, blk)  # (B, nb)
    Phi_blocks = np.array([W_a[i].sum() / W_t[i].sum() for i in blk])
    Phi = float(W_a[st_idx].sum() / W_t[st_idx].sum())
    if not 0 < Phi < 1:
        raise ValueError(f"the species alpha={alpha} makes up {Phi:g} of the charge: measure needs both species")

    def sem(values: np.ndarray) -> np.ndarray:
        return np.std(values, axis=0, ddof=1) / math.sqrt(values.shape[0])

    phi[~keep] = np.nan
    phi_err = sem(phi_blocks)
    metric = metrics_of(phi, rb.area, rb.circulating, Phi)
    per_block = [metrics_of(np.where(keep, phi_blocks[j], np.nan), rb.area, rb.circulating, Phi_blocks[j])
                 for j in range(B)]
    metric_err = {k: float(sem(np.array([m[k] for m in per_block]))) for k in metric}

    series = np.full(n, np.nan)
    for k in range(n):
        with np.errstate(invalid="ignore", divide="ignore"):
            phk = np.where(keep & (S_t[k] > 0), S_a[k] / S_t[k], np.nan)
        series[k] = metrics_of(phk, rb.area, rb.circulating, W_a[k] / W_t[k])["index"]

    # --- the Dataset -------------------------------------------------------------------------
    circ = keep & rb.circulating
    core = keep & ~rb.circulating
    count = N_b[st_idx].mean(axis=0)
    lo, hi = rb.edges[:-1], rb.edges[1:]
    sign = -1.0 if rotation == "cw" else 1.0
    theta_deg_blocks = np.array([np.mean(theta_k[i]) for i in blk])
    fill_blocks = np.array([chord_geometry(float(np.mean(d_k[i])), R)["fill"] for i in blk])
    data_vars = {
        "phi_alpha": ("x", phi[circ], {"long_name": f"bed {fraction} fraction of species alpha on the streamline"}),
        "phi_alpha_err": ("x", phi_err[circ], {"long_name": f"standard error from {B} blocks of snapshots"}),
        "count": ("x", count[circ], {"long_name": "mean bed grains per snapshot in the bin"}),
        "x_lo": ("x", rb.x_lo[circ]), "x_hi": ("x", rb.x_hi[circ]),
        "r_lo": ("x", lo[circ]), "r_hi": ("x", hi[circ]),
        "bed_area": ("x", rb.area[circ], {"long_name": "the model's bed area of the annulus (index weight)"}),
        "Phi": ((), Phi, {"long_name": f"{fraction} fraction of alpha in the whole charge"}),
        "Phi_err": ((), float(sem(Phi_blocks))),
        "index_series": ("snapshot", series, {"long_name": "index of each snapshot alone (NaN: no bed grain)"}),
        "surface_angle_series": ("snapshot", sign * np.degrees(theta_k)),
        "turning": ("snapshot", turning, {"long_name": "1: the snapshot's outer grains turn at >= half the "
                                          "drum's speed (else no flowing layer: all grains below the surface "
                                          "are bed)"}),
        "surface_offset_series": ("snapshot", d_k),
        "layer_thickness": ("s_over_L", interface.delta,
                            {"long_name": "flowing-layer thickness delta(s) below the surface line"}),
    }
    for k in ("index", "lacey", "phi_core", "phi_wall"):
        data_vars[k] = ((), metric[k])
        data_vars[k + "_err"] = ((), metric_err[k])
    coords = {"x": rb.x[circ], "r": ("x", rb.r[circ]), "snapshot": np.arange(n),
              "timestep": ("snapshot", snaps.timestep), "s_over_L": interface.s_over_L}
    if np.any(core):
        coords["r_core"] = rb.r[core]
        data_vars["core_phi_alpha"] = ("r_core", phi[core])
        data_vars["core_phi_alpha_err"] = ("r_core", phi_err[core])
        data_vars["core_count"] = ("r_core", count[core])
    total_area = rb.area.sum()
    attrs = {
        "description": (f"Bed composition of species alpha={alpha} ({fraction} fraction) on the model's streamlines "
                        "x (MODEL.md section 4), measured by drumseg.measure from particle snapshots; "
                        "metrics as drumseg.solve (MODEL.md section 7)"),
        "fill": geo["fill"], "fill_err": float(sem(fill_blocks)), "beta": beta, "L": L,
        "surface_angle": sign * math.degrees(theta), "surface_angle_err": float(np.degrees(sem(theta_deg_blocks))),
        "surface_angle_std": float(np.degrees(np.std(theta_k[steady]))), "surface_offset": d,
        "surface_span": float(surface_span),
        "drum_radius": R, "centre_x": cx, "centre_y": cy, "rotation": rotation, "fraction": fraction,
        "alpha": alpha, "beta_species": int(types[types != alpha][0]), "steady_from": int(steady_from),
        "n_snapshots": int(n), "n_steady": int(n_steady), "blocks": int(B),
        "layer": layer, "layer_depth": float(interface.mid_depth),
        "dimension": int(dim), "axis": axis if dim == 3 else "z",
        "slab": "none" if slab is None else f"{slab[0]:g},{slab[1]:g}",
        "index_area_covered": float(rb.area[keep].sum() / total_area) if total_area > 0 else math.nan,
        "dropped_bins": "; ".join(dropped) if dropped else "none",
        "source": snaps.source, "drumseg_version": __version__,
    }
    if layer == "velocity":  # only where they apply (no NaN placeholders)
        attrs["layer_threshold"] = float(layer_threshold)
        attrs["omega"] = omega_used
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)
