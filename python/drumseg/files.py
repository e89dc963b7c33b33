"""Maps and profiles on disk: written whole or not at all.

:func:`save` writes an :class:`xarray.Dataset` (a map from :func:`drumseg.sweep`, a profile
from :func:`drumseg.measure`) to Zarr or NetCDF under a temporary name beside the target and
renames it into place only when the write is complete. A kill or Ctrl-C during the write
leaves the previous file at the path intact (and at worst a ``.<name>.partial-<pid>`` file
beside it, never a store that opens with whole variables of NaN). :func:`check_destination`
lets a long computation refuse an unwritable path before it starts.
"""

from __future__ import annotations

import os
import shutil
import uuid
from typing import Tuple, Union

import numpy as np

__all__ = ["save", "check_destination", "FORMATS"]

#: File extensions and their formats.
FORMATS = {".zarr": "Zarr (format 2, consolidated metadata)", ".nc": "NetCDF-4 (zlib)"}


def _extension(path: str) -> str:
    ext = os.path.splitext(path.rstrip("/\\"))[1].lower()
    if ext not in FORMATS:
        raise ValueError(f"path must end in .zarr (Zarr) or .nc (NetCDF), got {path!r}")
    return ext


def _needs(ext: str) -> Tuple[str, str]:
    """(module, pip name) of the writer for a format."""
    return ("zarr", "zarr") if ext == ".zarr" else ("netCDF4", "netcdf4")


def check_destination(path: Union[str, os.PathLike]) -> str:
    """The path as a str if a file can be written there, else a ValueError saying why.

    Checks the extension, that the folder exists and is writable, that the path is not a
    folder of another kind, and that the format's library is installed: all before any work.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"path must be a file name ending in .zarr or .nc, got {path!r}")
    p = os.fspath(path)
    ext = _extension(p)
    folder = os.path.dirname(os.path.abspath(p.rstrip("/\\")))
    if not os.path.isdir(folder):
        raise ValueError(f"cannot write {p!r}: the folder {folder!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"cannot write {p!r}: the folder {folder!r} is not writable")
    if ext == ".nc" and os.path.isdir(p):
        raise ValueError(f"cannot write {p!r}: a folder of that name exists")
    module, pip_name = _needs(ext)
    try:
        __import__(module)
    except ImportError:
        raise ValueError(f"writing {ext} files needs {pip_name}: pip install 'drumseg[io]'") from None
    return p


def _chunks(shape: Tuple[int, ...], target: int = 1 << 20) -> Tuple[int, ...]:
    """A chunk shape of at most ~target elements: halve the leading dims first."""
    c = list(shape)
    k = 0
    while c and int(np.prod(c)) > target:
        while k < len(c) - 1 and c[k] == 1:
            k += 1
        c[k] = max(1, (c[k] + 1) // 2)
    return tuple(max(1, v) for v in c)


def _encoding(ds, ext: str) -> dict:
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
    return encoding


def _remove(path: str) -> None:
    if os.path.isdir(path) and not os.path.islink(path):
        shutil.rmtree(path, ignore_errors=True)
    elif os.path.lexists(path):
        os.remove(path)


def _move_into_place(tmp: str, path: str) -> None:
    """Rename tmp to path. A file replaces a file atomically (os.replace); a Zarr store is a
    folder, which rename(2) cannot put over another: the old one is renamed aside first and
    removed once the new one is in place."""
    if not os.path.isdir(tmp) or not os.path.lexists(path):
        os.replace(tmp, path)
        return
    aside = f"{tmp}.old"
    os.replace(path, aside)
    try:
        os.replace(tmp, path)
    except BaseException:
        os.replace(aside, path)  # put the previous map back
        raise
    _remove(aside)


def save(ds, path: Union[str, os.PathLike]) -> str:
    """Write a Dataset to Zarr (``*.zarr``) or NetCDF-4 (``*.nc``), whole or not at all.

    Zarr is written in format 2 with consolidated metadata (readable by every zarr and
    xarray version: ``xarray.open_zarr(path)``); NetCDF-4 with lossless zlib compression
    (``xarray.open_dataset(path)``). Both round-trip values (NaN included), dtypes,
    coordinates and attributes. The data go to a temporary name in the same folder and are
    renamed to ``path`` when complete; an existing file at ``path`` is replaced only then.
    Returns the path.
    """
    import xarray as xr

    if not isinstance(ds, xr.Dataset):
        raise ValueError(f"ds must be an xarray.Dataset (the result of sweep or measure), got {type(ds).__name__}")
    p = check_destination(path)
    ext = _extension(p)
    target = p.rstrip("/\\")
    folder, name = os.path.split(os.path.abspath(target))
    tmp = os.path.join(folder, f".{name}.partial-{os.getpid()}-{uuid.uuid4().hex[:8]}{ext}")
    try:
        if ext == ".zarr":
            ds.to_zarr(tmp, mode="w-", zarr_format=2, consolidated=True, encoding=_encoding(ds, ext))
        else:
            ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=_encoding(ds, ext))
        _move_into_place(tmp, target)
    except BaseException:
        _remove(tmp)
        raise
    return p
