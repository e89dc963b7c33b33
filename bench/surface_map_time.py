"""Where the surface scene's map time goes (issue 12 lead "variance table for p = 0"): a measurement only.

    python3 bench/surface_map_time.py [n]     # n x n map over (s, Phi), default 1000

Same grid as bench/bench_map.py (s geomspace(1, 100), Phi linspace(0.01, 0.99), half fill, rtol 1e-8),
one thread, CPU seconds per point (user + system of this process), median of 2:
- outputs (index, phi_core, phi_wall) as bench_map times them; each output alone; u0 alone (no integral);
- nfev per point (quadrature nodes + Newton iterations, as the core counts them);
- the percolation map on the same grid shape (p linspace(0, 10)): the variance-table path, for comparison.
"""
import resource
import statistics
import sys
import time

import numpy as np

import drumseg
from drumseg import sweep



def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def timed(scene, grid, outputs, workers=1, repeats=2):
    times, walls = [], []
    for _ in range(repeats):
        c0, w0 = cpu(), time.perf_counter()
        ds = sweep(scene, outputs=outputs, rtol=1e-8, workers=workers, progress=False, **grid)
        times.append(cpu() - c0)
        walls.append(time.perf_counter() - w0)
    n = ds.status.size
    return statistics.median(times) / n * 1e6, statistics.median(walls), ds


n = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
Phi = np.linspace(0.01, 0.99, n)
surf = {"s": np.geomspace(1.0, 100.0, n), "Phi": Phi}
perc = {"p": np.linspace(0.0, 10.0, n), "Phi": Phi}
sweep("surface", outputs=("index",), progress=False, s=[2.0], Phi=[0.3])  # warm-up
print(f"drumseg {drumseg.__version__}, core {drumseg._core.__file__}; {n} x {n} points, rtol 1e-8, 1 thread; "
      "cpu us per point (median of 2), wall s of the whole map")
for outputs in [("index", "phi_core", "phi_wall"), ("index",), ("phi_core",), ("phi_wall",), ("u0",)]:
    us, wall, _ = timed("surface", surf, outputs)
    print(f"surface  {','.join(outputs):26s} {us:7.3f} us/pt  {wall:6.2f} s")
_, _, ds = timed("surface", surf, ("index", "nfev"), repeats=1)
nf = ds.nfev.values.ravel().astype(float)
print(f"surface  nfev per point (index): mean {nf.mean():.1f}, median {np.median(nf):.0f}, max {nf.max():.0f}")
for outputs in [("index", "phi_core", "phi_wall"), ("index",)]:
    us, wall, _ = timed("percolation", perc, outputs)
    print(f"percolation (variance table) {','.join(outputs):26s} {us:7.3f} us/pt  {wall:6.2f} s")
_, _, ds = timed("percolation", perc, ("index", "nfev"), repeats=1)
nf = ds.nfev.values.ravel().astype(float)
print(f"percolation nfev per point (the point's own, the table's shared work not counted): mean {nf.mean():.1f}")

# A p = 0 table, measured through the existing one: the variance table serves equal-amplification
# mixtures with 0 < p <= 700 (cpp/src/variance_table.cpp), so the surface mixtures with p = 1e-12
# (c_a = s, c_b = 1: phi changes by ~1e-12 relative) take the table path on the same grid.
gen = {"g_aa": 1.0, "g_ab": 1.0, "g_ba": 1.0, "g_bb": 1.0, "c_a": surf["s"], "c_b": 1.0, "p": 1e-12, "Phi": Phi}
for outputs in [("index", "phi_core", "phi_wall"), ("index",)]:
    us, wall, dt = timed("general", gen, outputs)
    print(f"surface via the table (p = 1e-12) {','.join(outputs):22s} {us:7.3f} us/pt  {wall:6.2f} s")
_, _, dc = timed("surface", surf, ("index", "nfev"), repeats=1)
_, _, dt = timed("general", gen, ("index", "nfev"), repeats=1)
a, b = dc.index.values, dt.index.values.reshape(dc.index.shape)
ok = np.isfinite(a) & np.isfinite(b)
rel = np.abs(a - b)[ok] / np.maximum(np.abs(a[ok]), 1e-300)
served = (dt.nfev.values.reshape(a.shape) < 200) & ok
print(f"table vs closed form: max |index difference| {np.abs(a - b)[ok].max():.2e}, max relative "
      f"{rel[a[ok] > 1e-6].max():.2e} (index > 1e-6); {int(served.sum())} of {a.size} points with nfev < 200 "
      f"(served by the table); nfev mean {dt.nfev.values.mean():.1f}")
