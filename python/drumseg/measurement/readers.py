"""Readers of particle snapshots: LAMMPS/LIGGGHTS text dumps, CSV, VTU (through meshio).

Each returns a :class:`~drumseg.measurement.snapshots.Snapshots`. Files ending in ``.gz``
(or ``.bz2``, ``.xz``) are read directly. A path may be a glob pattern; a list of paths is
read in the order given, a glob in sorted order (natural order: ``dump.2`` before
``dump.10``).
"""

from __future__ import annotations

import bz2
import glob
import gzip
import itertools
import lzma
import os
import re
from typing import Dict, Iterable, List, Optional, Sequence, Union

import numpy as np

from .snapshots import Snapshot, Snapshots

__all__ = ["read_lammps", "read_csv", "read_vtu", "expand_paths"]

PathLike = Union[str, os.PathLike]

# Column names accepted for each field, in order of preference (LAMMPS/LIGGGHTS names).
LAMMPS_COLUMNS = {
    "id": ("id",),
    "type": ("type",),
    "x": ("x", "xu", "xs", "xsu"),
    "y": ("y", "yu", "ys", "ysu"),
    "z": ("z", "zu", "zs", "zsu"),
    "vx": ("vx",),
    "vy": ("vy",),
    "vz": ("vz",),
    "radius": ("radius", "diameter"),
}
_PROGRESS_BYTES = 5_000_000  # files larger than this in total get a progress bar by default


def _natural_key(path: str):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", path)]


def expand_paths(paths) -> List[str]:
    """A path, a glob pattern or a list of either, as a list of existing files."""
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    out: List[str] = []
    for p in paths:
        p = os.fspath(p)
        if os.path.exists(p):
            out.append(p)
            continue
        hits = sorted(glob.glob(p), key=_natural_key)
        if not hits:
            raise ValueError(f"no file matches {p!r}")
        out.extend(hits)
    if not out:
        raise ValueError("no file given")
    return out


def _open_text(path: str):
    """A text stream of a plain or compressed file."""
    low = path.lower()
    if low.endswith(".gz"):
        return gzip.open(path, "rt")
    if low.endswith(".bz2"):
        return bz2.open(path, "rt")
    if low.endswith(".xz"):
        return lzma.open(path, "rt")
    return open(path, "r")


def _progress(total_bytes: int, progress: Optional[bool], desc: str):
    """A tqdm bar counting snapshots (or a no-op) - on by default for long reads."""
    show = total_bytes > _PROGRESS_BYTES if progress is None else bool(progress)
    from tqdm.auto import tqdm

    return tqdm(desc=desc, unit=" snapshots", disable=not show, leave=False)


def _pick(header: Sequence[str], field: str, table: Dict[str, Sequence[str]]) -> Optional[str]:
    for name in table[field]:
        if name in header:
            return name
    return None


def _lammps_frames(stream, path: str, bar) -> Iterable[Snapshot]:
    """Parse the ITEM blocks of one LAMMPS dump file."""
    lineno = 0
    header_first = None
    while True:
        line = stream.readline()
        lineno += 1
        if not line:
            return
        if not line.strip():
            continue
        if not line.startswith("ITEM: TIMESTEP"):
            raise ValueError(f"{path}:{lineno}: expected 'ITEM: TIMESTEP', got {line.strip()[:60]!r}")
        try:
            timestep = int(stream.readline().split()[0])
            if not stream.readline().startswith("ITEM: NUMBER OF ATOMS"):
                raise ValueError
            n = int(stream.readline().split()[0])
            box_line = stream.readline()
            if not box_line.startswith("ITEM: BOX BOUNDS"):
                raise ValueError
            box = [[float(v) for v in stream.readline().split()[:2]] for _ in range(3)]
            atoms = stream.readline()
            if not atoms.startswith("ITEM: ATOMS"):
                raise ValueError
        except (ValueError, IndexError):
            raise ValueError(f"{path}: snapshot after line {lineno}: malformed LAMMPS header "
                             "(expected TIMESTEP, NUMBER OF ATOMS, BOX BOUNDS, ATOMS items)") from None
        lineno += 8
        header = atoms.split()[2:]
        if header_first is None:
            header_first = header
        elif header != header_first:
            raise ValueError(f"{path}: inconsistent columns: timestep {timestep} has {header}, "
                             f"the first snapshot has {header_first}")
        body = "".join(itertools.islice(stream, n))
        lineno += n
        values = np.array(body.split(), dtype=np.float64)
        if values.size != n * len(header):
            raise ValueError(f"{path}: timestep {timestep}: inconsistent columns: {values.size} values for "
                             f"{n} atoms x {len(header)} columns {header} (truncated file or ragged rows?)")
        table = values.reshape(n, len(header))
        yield _frame_from_table(table, header, timestep, box, f"{path} timestep {timestep}")
        bar.update(1)


def _frame_from_table(table: np.ndarray, header: Sequence[str], timestep: int, box, where: str) -> Snapshot:
    """Map named columns (LAMMPS names) to a Snapshot."""
    cols = {}
    for field in LAMMPS_COLUMNS:
        name = _pick(header, field, LAMMPS_COLUMNS)
        if name is None:
            continue
        v = table[:, header.index(name)]
        if name in ("xs", "xsu", "ys", "ysu", "zs", "zsu"):  # scaled coordinates: unscale by the box
            lo, hi = box["xyz".index(field)]
            v = lo + v * (hi - lo)
        if name == "diameter":
            v = 0.5 * v
        cols[field] = v
    missing = [f for f in ("type", "x", "y") if f not in cols]
    if missing:
        raise ValueError(f"{where}: the ATOMS columns {list(header)} lack {missing} "
                         "(need type, x, y; optional id, z, vx, vy, vz, radius or diameter)")
    return Snapshot.checked(timestep, **cols)


def read_lammps(paths, *, progress: Optional[bool] = None) -> Snapshots:
    """Read LAMMPS/LIGGGHTS text dumps (``dump custom``).

    Columns are found by the names of the ``ITEM: ATOMS`` header: ``type``, ``x`` ``y``
    [``z``] (or ``xu``.., or scaled ``xs``.., unscaled by the box bounds), optional
    ``id``, ``vx`` ``vy`` [``vz``], ``radius`` (or ``diameter``). A file may hold many
    timesteps; many files are read in order.

    Parameters
    ----------
    paths : str, path, glob pattern or list of them
        ``.gz``/``.bz2``/``.xz`` files are decompressed on the fly.
    progress : bool, optional
        Show a progress bar (tqdm, on stderr); default: when the files exceed 5 MB.

    Returns
    -------
    Snapshots
    """
    files = expand_paths(paths)
    total = sum(os.path.getsize(f) for f in files)
    frames: List[Snapshot] = []
    with _progress(total, progress, "reading dumps") as bar:
        for f in files:
            with _open_text(f) as stream:
                frames.extend(_lammps_frames(stream, f, bar))
    if not frames:
        raise ValueError(f"no snapshot in {files}")
    return Snapshots(frames, source=", ".join(os.path.basename(f) for f in files))


def read_csv(paths, *, columns: Optional[Dict[str, str]] = None, timestep_column: Optional[str] = "timestep",
             progress: Optional[bool] = None, **read_csv_kwargs) -> Snapshots:
    """Read particle tables from CSV files (pandas.read_csv; ``.gz`` read directly).

    Columns are found by name, as for LAMMPS (``type``, ``x``, ``y``, optional ``z``,
    ``id``, ``vx``, ``vy``, ``vz``, ``radius`` or ``diameter``; case-insensitive);
    ``columns`` maps other names, e.g. ``{"x": "pos_x", "type": "species"}``. A file holds
    one snapshot, or many distinguished by ``timestep_column`` (rows grouped by its value,
    in increasing order).

    Parameters
    ----------
    paths : str, path, glob pattern or list of them
    columns : dict, optional
        field -> column name in the file.
    timestep_column : str or None
        Column that tells snapshots apart (ignored when absent).
    progress : bool, optional
        Progress bar; default when the files exceed 5 MB.
    **read_csv_kwargs
        Passed to ``pandas.read_csv`` (e.g. ``sep=r"\\s+"``).

    Returns
    -------
    Snapshots
    """
    import pandas as pd

    files = expand_paths(paths)
    rename = {v.lower(): k for k, v in (columns or {}).items()}
    frames: List[Snapshot] = []
    total = sum(os.path.getsize(f) for f in files)
    with _progress(total, progress, "reading csv") as bar:
        for i, f in enumerate(files):
            try:
                df = pd.read_csv(f, **read_csv_kwargs)
            except (pd.errors.ParserError, UnicodeDecodeError) as exc:
                raise ValueError(f"{f}: not a readable CSV table: {exc}") from None
            df.columns = [rename.get(str(c).strip().lower(), str(c).strip().lower()) for c in df.columns]
            header = list(df.columns)
            tcol = timestep_column.lower() if timestep_column else None
            groups = df.groupby(tcol, sort=True) if tcol and tcol in header else [(i, df)]
            for ts, part in groups:
                try:
                    table = part[header].to_numpy(dtype=np.float64)
                except ValueError as exc:
                    raise ValueError(f"{f}: a column is not numeric: {exc}") from None
                if tcol and tcol in header:
                    ts = int(ts)
                frames.append(_frame_from_table(table, header, int(ts), None, f))
                bar.update(1)
    return Snapshots(frames, source=", ".join(os.path.basename(f) for f in files))


# VTU point-data names used by Lethe, MercuryDPM, LIGGGHTS' VTK output and ParaView exports.
VTU_FIELDS = {
    "type": ("type", "types", "species", "speciesindex", "species_index", "materialtype"),
    "radius": ("radius", "diameter"),
    "velocity": ("velocity", "v", "vel"),
    "id": ("id", "ids", "particleid"),
}


def read_vtu(paths, *, fields: Optional[Dict[str, str]] = None, progress: Optional[bool] = None) -> Snapshots:
    """Read particle snapshots from VTK files (one file per snapshot) through meshio.

    The points are the grain centres; point data named (case-insensitive) ``type``
    (or ``species``), ``radius`` (or ``diameter``), ``velocity`` (3 components) and
    ``id`` are used; ``fields`` maps other names, e.g. ``{"type": "Species"}``. The
    timestep is the last number in each file name (else the file's index).

    Needs the ``vtk`` extra: ``pip install 'drumseg[vtk]'``.
    """
    from ..cli.common import need

    meshio = need("meshio", "vtk", "read_vtu")
    files = expand_paths(paths)
    frames: List[Snapshot] = []
    user = {k: v.lower() for k, v in (fields or {}).items()}
    total = sum(os.path.getsize(f) for f in files)
    with _progress(total, progress, "reading vtu") as bar:
        for i, f in enumerate(files):
            try:
                mesh = meshio.read(f)
            except Exception as exc:  # meshio raises many kinds on a bad file
                raise ValueError(f"{f}: meshio could not read it: {exc}") from None
            data = {k.lower(): np.asarray(v) for k, v in mesh.point_data.items()}

            def get(field):
                names = (user[field],) if field in user else VTU_FIELDS[field]
                for name in names:
                    if name in data:
                        return name, data[name]
                return None, None

            tname, typ = get("type")
            if typ is None:
                raise ValueError(f"{f}: no species column in the point data {sorted(data)}; "
                                 "name it with fields={'type': NAME}")
            rname, rad = get("radius")
            if rad is not None and rname == "diameter":
                rad = 0.5 * rad
            _, vel = get("velocity")
            _, ids = get("id")
            pts = np.asarray(mesh.points, dtype=np.float64)
            if pts.ndim != 2 or pts.shape[1] < 2:
                raise ValueError(f"{f}: points must be (n, 2) or (n, 3), got shape {pts.shape}")
            z = pts[:, 2] if pts.shape[1] > 2 else None
            v = {}
            if vel is not None:
                vel = np.asarray(vel, dtype=np.float64).reshape(len(pts), -1)
                v = {"vx": vel[:, 0], "vy": vel[:, 1]}
                if z is not None and vel.shape[1] > 2:
                    v["vz"] = vel[:, 2]
            digits = re.findall(r"\d+", os.path.basename(f))
            ts = int(digits[-1]) if digits else i
            frames.append(Snapshot.checked(ts, type=np.ravel(typ), x=pts[:, 0], y=pts[:, 1], z=z,
                                           radius=None if rad is None else np.ravel(rad),
                                           id=None if ids is None else np.ravel(ids), **v, k=i))
            bar.update(1)
    return Snapshots(frames, source=", ".join(os.path.basename(f) for f in files))
