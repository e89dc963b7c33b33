"""A plain ``pip install .`` gives working commands, or one line naming the extra to install.

Each verb runs in a child interpreter in which the optional dependency cannot be imported (as
after ``pip install .`` without extras); it must end with exit code 2 and one line on stderr
naming the extra, never a traceback, and before any work.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

BLOCK = textwrap.dedent("""
    import sys
    blocked = set(sys.argv[1].split(","))

    class Block:
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in blocked:
                raise ImportError(f"No module named {name!r} (blocked by the test)")
            return None

    sys.meta_path.insert(0, Block())
    from drumseg.cli import main
    sys.exit(main(sys.argv[2:]))
""")


def run_without(modules, argv, cwd):
    return subprocess.run([sys.executable, "-c", BLOCK, ",".join(modules), *argv], capture_output=True, text=True,
                          timeout=120, cwd=cwd)


CASES = [
    (["netCDF4"], ["figures", "--out", "figs"], "io"),
    (["netCDF4"], ["map", "surface", "--s", "1:2:3", "--out", "m.nc"], "io"),
    (["zarr"], ["map", "surface", "--s", "1:2:3", "--out", "m.zarr"], "io"),
    (["panel"], ["explore", "--no-browser"], "app"),
    (["netCDF4"], ["measure", "none.dump", "--drum-radius", "40", "--rotation", "ccw", "--out", "p.nc"], "io"),
    (["bokeh"], ["explore", "--no-browser"], "app"),
]


@pytest.mark.parametrize("modules,argv,extra", CASES, ids=[" ".join(a[:2]) + " -" + m[0] for m, a, _ in CASES])
def test_missing_extra_is_one_line(modules, argv, extra, tmp_path):
    r = run_without(modules, argv, tmp_path)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert f"pip install 'drumseg[{extra}]'" in lines[0]
    assert not any(tmp_path.iterdir())  # refused before any work


@pytest.mark.parametrize("argv", [["solve", "surface", "--s", "3", "--points", "2"], ["--help"]])
def test_base_commands_need_no_extra(argv, tmp_path):
    r = run_without(["netCDF4", "zarr", "dask", "distributed", "panel", "bokeh", "selenium"], argv, tmp_path)
    assert r.returncode == 0, r.stderr


def test_fit_without_netcdf_names_the_extra(tmp_path):
    (tmp_path / "p.nc").write_bytes(b"not read")
    r = run_without(["netCDF4"], ["fit", "p.nc", "--scene", "percolation"], tmp_path)
    assert r.returncode == 2 and "pip install 'drumseg[io]'" in r.stderr and "Traceback" not in r.stderr, r.stderr
