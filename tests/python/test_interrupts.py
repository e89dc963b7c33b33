"""Ctrl-C stops a map within about a second and writes nothing; a file on disk is whole or absent.

Each map runs in a child process (the way a user runs ``drumseg map``), which gets SIGINT
once it is well into the work; the test measures how long it takes to stop. A save killed by
SIGKILL in the middle of writing leaves the previous file intact.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest
import xarray as xr

import drumseg

#: A size-scene map of ~10 s on 2 cores (an ODE per point).
# Phi axis below grid.PHI_TABLE_MIN_PHI: every point through the per-point ODE, so that the map
# still takes well over 3 s (with the Phi interpolant 400,000 size points can finish in ~3 s)
BIG_MAP = ["map", "size", "--theta=-0.5:0.5:4000", "--Phi", "0.01:0.99:100", "--outputs", "index"]


def _default_sigint():
    # A shell without job control starts background jobs with SIGINT ignored, and a Python
    # started so installs no KeyboardInterrupt handler: the child gets the default disposition.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(args, **kw):
    return subprocess.Popen([sys.executable, "-m", "drumseg", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, preexec_fn=_default_sigint, **kw)


class _Stderr:
    """The child's stderr, read by a thread; ``wait_for(text)`` returns when text has appeared."""

    def __init__(self, proc):
        self.proc = proc
        self.data, self.times = b"", []
        self._thread = threading.Thread(target=self._read, args=(proc.stderr,), daemon=True)
        self._thread.start()

    def _read(self, stream):
        while True:
            chunk = stream.read1(4096)
            if not chunk:
                return
            self.data += chunk
            self.times.append((time.perf_counter(), len(self.data)))

    def wait_for(self, text: bytes, timeout: float = 120.0) -> float:
        """The time at which ``text`` first appeared."""
        t_end = time.perf_counter() + timeout
        while time.perf_counter() < t_end:
            k = self.data.find(text)
            if k >= 0:
                return next(t for t, n in list(self.times) if n >= k + len(text))
            time.sleep(0.01)
        raise AssertionError(f"{text!r} not seen in {timeout} s: {self.data[-2000:]!r}")

    def text(self) -> str:
        self._thread.join(timeout=30)
        self.proc.stderr.close()
        self.proc.stdout.close()
        return self.data.decode(errors="replace")


@pytest.mark.parametrize("workers", ["1", "2"])
@pytest.mark.parametrize("chunk", ["65536", "4096"])  # sequential chunks / chunks side by side
def test_ctrl_c_stops_a_map_and_writes_nothing(tmp_path, workers, chunk):
    out = tmp_path / "m.nc"
    proc = _start([*BIG_MAP, "--workers", workers, "--chunk-size", chunk, "--out", str(out)])
    err = _Stderr(proc)
    try:
        err.wait_for(b"pt/s")  # the progress bar (shown after 1 s of work): the map is running
        time.sleep(0.5)
        assert proc.poll() is None
        t_signal = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        t_stopped = err.wait_for(b"interrupted")
        proc.wait(timeout=60)
    finally:  # never leave the child running into the next test
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
    text = err.text()
    assert proc.returncode == 130, text
    assert t_stopped - t_signal < 1.5, (t_stopped - t_signal, text)  # within about a second
    assert "of 400,000 points were done" in text, text
    assert "Traceback" not in text
    assert not any(tmp_path.iterdir())  # nothing half-written


SAVE_LOOP = textwrap.dedent("""
    import sys, numpy as np, xarray as xr, drumseg
    n = int(sys.argv[2])
    ds = xr.Dataset({"index": (("a", "b"), np.full((n, n), 0.25)), "phi_core": (("a", "b"), np.full((n, n), 0.5))},
                    coords={"a": np.arange(n), "b": np.arange(n)})
    print("ready", flush=True)
    while True:
        drumseg.save(ds, sys.argv[1])
""")


@pytest.mark.parametrize("ext", [".nc", ".zarr"])
def test_a_killed_save_leaves_the_previous_file_whole(tmp_path, ext):
    path = tmp_path / f"map{ext}"
    before = xr.Dataset({"index": (("a", "b"), np.full((3, 3), 0.75))}, coords={"a": np.arange(3), "b": np.arange(3)})
    drumseg.save(before, path)
    script = tmp_path / "loop.py"
    script.write_text(SAVE_LOOP)
    rng = np.random.default_rng(7)
    for _ in range(2):
        proc = subprocess.Popen([sys.executable, str(script), str(path), "1500"], stdout=subprocess.PIPE, text=True)
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(rng.uniform(0.2, 1.5))  # somewhere inside a write (each takes ~0.3-1 s)
        proc.kill()
        proc.wait(timeout=30)
        proc.stdout.close()
        opener = xr.open_zarr if ext == ".zarr" else xr.open_dataset
        with opener(path) as back:
            index = back["index"].values
        # the previous map, or a complete new one: never a store with NaN variables
        assert np.all(index == 0.75) or (index.shape == (1500, 1500) and np.all(index == 0.25))
        if index.shape == (1500, 1500):
            with opener(path) as back:
                assert np.all(back["phi_core"].values == 0.5)


def test_save_replaces_an_existing_map_only_when_complete(tmp_path):
    path = tmp_path / "m.zarr"
    a = xr.Dataset({"index": ("s", np.array([0.1, 0.2]))})
    b = xr.Dataset({"index": ("s", np.array([0.3, 0.4, 0.5]))})
    drumseg.save(a, path)
    drumseg.save(b, path)
    with xr.open_zarr(path) as back:
        np.testing.assert_array_equal(back["index"].values, [0.3, 0.4, 0.5])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.zarr"]  # no temporary left


@pytest.mark.parametrize("path,match", [("/nonexistent/a.nc", "does not exist"), ("a.csv", r"\.zarr .* or \.nc")])
def test_destination_checked_before_the_map(path, match, capsys, tmp_path, monkeypatch):
    import re

    from drumseg import cli, sweeps

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sweeps, "sweep", lambda *a, **k: pytest.fail("the map was computed before the check"))
    assert cli.main([*BIG_MAP, "--no-progress", "--out", path]) == 2
    assert re.search(match, capsys.readouterr().err)
