"""The particle container: :class:`Snapshot` (one time) and :class:`Snapshots` (a run).

Every reader (LAMMPS, CSV, VTU) and :meth:`Snapshots.from_arrays` returns a
:class:`Snapshots`; :func:`drumseg.measure` takes one. Positions and velocities are in
the lab frame, in the data's own units.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional, Sequence

import numpy as np

__all__ = ["Snapshot", "Snapshots"]

_FIELDS = ("id", "type", "radius", "x", "y", "z", "vx", "vy", "vz")


def _column(value, name: str, n: Optional[int], dtype=np.float64, k: int = 0) -> Optional[np.ndarray]:
    """A 1-D finite array of length n (scalars broadcast), or a ValueError naming it."""
    if value is None:
        return None
    arr = np.asarray(value)
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"snapshot {k}: column {name!r} must be numeric, got dtype {arr.dtype}")
    arr = arr.astype(dtype)
    if arr.ndim == 0 and n is not None:
        arr = np.full(n, arr[()], dtype=dtype)
    if arr.ndim != 1:
        raise ValueError(f"snapshot {k}: column {name!r} must be 1-D (one value per grain), got shape {arr.shape}")
    if n is not None and arr.size != n:
        raise ValueError(f"snapshot {k}: inconsistent columns: {name!r} has {arr.size} values, x has {n}")
    if dtype is np.float64 and not np.all(np.isfinite(arr)):
        raise ValueError(f"snapshot {k}: column {name!r} has NaN or inf values")
    return arr


@dataclass(frozen=True)
class Snapshot:
    """The grains at one time.

    Attributes
    ----------
    timestep : int
        The time label (LAMMPS step number, frame number, ...).
    type : ndarray of int
        Species label of each grain (e.g. LAMMPS atom type).
    x, y : ndarray
        Lab-frame positions.
    radius : ndarray or None
        Grain radii (needed for area/volume fractions and to tell the smaller species).
    z : ndarray or None
        Third coordinate (3-D runs).
    vx, vy, vz : ndarray or None
        Velocities (needed for ``layer="velocity"``).
    id : ndarray of int or None
        Grain identifiers.
    """

    timestep: int
    type: np.ndarray
    x: np.ndarray
    y: np.ndarray
    radius: Optional[np.ndarray] = None
    z: Optional[np.ndarray] = None
    vx: Optional[np.ndarray] = None
    vy: Optional[np.ndarray] = None
    vz: Optional[np.ndarray] = None
    id: Optional[np.ndarray] = None

    @classmethod
    def checked(cls, timestep=0, *, type, x, y, radius=None, z=None, vx=None, vy=None, vz=None, id=None,
                k: int = 0) -> "Snapshot":
        """Build a snapshot with every column checked (1-D, same length, finite)."""
        xa = _column(x, "x", None, k=k)
        n = xa.size
        if n == 0:
            raise ValueError(f"snapshot {k}: no grains")
        if (vx is None) != (vy is None):
            raise ValueError(f"snapshot {k}: inconsistent columns: give both vx and vy, or neither")
        if vz is not None and z is None:
            raise ValueError(f"snapshot {k}: inconsistent columns: vz given without z")
        t = _column(type, "type", n, dtype=np.float64, k=k)
        if np.any(t != np.round(t)):
            raise ValueError(f"snapshot {k}: column 'type' must hold integer species labels")
        r = _column(radius, "radius", n, k=k)
        if r is not None and not np.all(r > 0):
            raise ValueError(f"snapshot {k}: column 'radius' must be > 0 for every grain")
        return cls(timestep=int(timestep), type=t.astype(np.int64), x=xa, y=_column(y, "y", n, k=k), radius=r,
                   z=_column(z, "z", n, k=k), vx=_column(vx, "vx", n, k=k), vy=_column(vy, "vy", n, k=k),
                   vz=_column(vz, "vz", n, k=k),
                   id=None if id is None else _column(id, "id", n, dtype=np.float64, k=k).astype(np.int64))

    def __len__(self) -> int:
        return int(self.x.size)

    @property
    def has_velocity(self) -> bool:
        return self.vx is not None


@dataclass(frozen=True)
class Snapshots:
    """A sequence of :class:`Snapshot` of one run, in time order.

    Attributes
    ----------
    frames : list of Snapshot
    source : str
        Where they came from (file names), kept in the measured Dataset's attributes.
    """

    frames: List[Snapshot]
    source: str = "arrays"
    columns: tuple = field(default=(), compare=False)

    def __post_init__(self):
        if len(self.frames) == 0:
            raise ValueError("snapshots: no snapshot in the data")
        first = self.frames[0]
        shape = tuple(getattr(first, f) is not None for f in _FIELDS)
        for k, fr in enumerate(self.frames):
            if tuple(getattr(fr, f) is not None for f in _FIELDS) != shape:
                have = [f for f in _FIELDS if getattr(fr, f) is not None]
                want = [f for f in _FIELDS if getattr(first, f) is not None]
                raise ValueError(f"inconsistent columns: snapshot {k} has {have}, snapshot 0 has {want}")

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, k):
        if isinstance(k, slice):
            return Snapshots(self.frames[k], source=self.source)
        return self.frames[k]

    def __iter__(self):
        return iter(self.frames)

    @property
    def timestep(self) -> np.ndarray:
        """The time label of every snapshot."""
        return np.array([f.timestep for f in self.frames], dtype=np.int64)

    @property
    def has_velocity(self) -> bool:
        return self.frames[0].has_velocity

    @property
    def has_radius(self) -> bool:
        return self.frames[0].radius is not None

    @property
    def has_z(self) -> bool:
        return self.frames[0].z is not None

    def __repr__(self) -> str:
        cols = [f for f in _FIELDS if getattr(self.frames[0], f) is not None]
        n = [len(f) for f in self.frames]
        return (f"Snapshots({len(self)} snapshots, {min(n)}-{max(n)} grains, columns {cols}, "
                f"source={self.source!r})")

    @classmethod
    def from_arrays(cls, x, y, type, radius=None, *, z=None, vx=None, vy=None, vz=None, id=None,
                    timestep=None, source: str = "arrays") -> "Snapshots":
        """Snapshots from NumPy arrays.

        Each column is either one array per snapshot (a 2-D array of shape
        ``(n_snapshots, n_grains)`` or a list of 1-D arrays, which may differ in length
        between snapshots) or, for a single snapshot, a 1-D array. ``type`` and ``radius``
        may also be 1-D (one value per grain, the same in every snapshot), and ``radius``
        a scalar.

        Parameters
        ----------
        x, y : array_like
            Lab-frame positions (the drum's cross-section plane for 2-D runs).
        type : array_like of int
            Species label per grain.
        radius : array_like or float, optional
            Grain radii.
        z, vx, vy, vz, id : array_like, optional
            Third coordinate, velocities, identifiers.
        timestep : array_like of int, optional
            One label per snapshot; default 0, 1, 2, ...

        Returns
        -------
        Snapshots
        """
        xs = _per_snapshot(x, "x", None)
        m = len(xs)
        cols = {"y": y, "type": type, "radius": radius, "z": z, "vx": vx, "vy": vy, "vz": vz, "id": id}
        per = {k: _per_snapshot(v, k, m, shared_ok=k in ("type", "radius", "id"), sizes=[len(a) for a in xs])
               for k, v in cols.items()}
        if timestep is None:
            ts = np.arange(m)
        else:
            ts = np.atleast_1d(np.asarray(timestep))
            if ts.shape != (m,):
                raise ValueError(f"timestep must hold one label per snapshot ({m}), got shape {ts.shape}")
        frames = [Snapshot.checked(ts[k], x=xs[k], **{c: per[c][k] for c in cols}, k=k) for k in range(m)]
        return cls(frames, source=source)


def _per_snapshot(value, name: str, m: Optional[int], shared_ok: bool = False,
                  sizes: Optional[Sequence[int]] = None) -> list:
    """Split a column into one array per snapshot (see Snapshots.from_arrays)."""
    if value is None:
        return [None] * (m or 0)
    if isinstance(value, (list, tuple)) and len(value) and np.ndim(value[0]) == 1:
        parts = [np.asarray(v) for v in value]
    else:
        arr = np.asarray(value)
        if arr.ndim == 0:
            if not shared_ok:
                raise ValueError(f"column {name!r} must be an array, got a scalar")
            return [arr] * m
        if arr.ndim == 1:
            if m is None or m == 1 and (sizes is None or sizes[0] == arr.size):
                parts = [arr]
            elif shared_ok:
                return [arr] * m
            else:
                raise ValueError(f"inconsistent columns: {name!r} is 1-D but x holds {m} snapshots")
        elif arr.ndim == 2:
            parts = list(arr)
        else:
            raise ValueError(f"column {name!r} must be 1-D or 2-D (snapshot, grain), got shape {arr.shape}")
    if m is not None and len(parts) != m:
        raise ValueError(f"inconsistent columns: {name!r} has {len(parts)} snapshots, x has {m}")
    return parts
