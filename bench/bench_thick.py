"""Speed of the thick-layer steady solver (bench/README_thick.md).

1. The core's residual against bench/thick_scipy.py's (the same discretisation in numpy) at a
   random field: they must agree to rounding, so that the timings compare the same computation.
2. Median time per steady solve at the default grid: the core (_core.thick_solve) and the plain
   SciPy way (thick_scipy.ThickScipy: numpy residual, sparse finite-difference Jacobian, spsolve),
   same grid, same tolerance, same case, same run; and their ratio.
3. A 100 x 100 (Lambda, Pe) map through _core.thick_batch (Lambda in [0.1, 10], Pe in [1, 100],
   both logarithmic; eps = 0.36, Phi = 0.5, fill = 0.496), walked along neighbours (the Pe axis
   reversed on every other Lambda row, so that thick_batch's chains warm-start each point from the
   last): wall time, the statuses, Newton steps and LU factorisations per point.

    python bench/bench_thick.py [--repeats 21] [--scipy-repeats 3] [--map 100] [--threads 2]
"""

import argparse
import os
import sys
import time

import numpy as np

from drumseg import _core

sys.path.insert(0, os.path.dirname(__file__))
from thick_scipy import ThickScipy  # noqa: E402

CASE = (0.36, 1.0, 6.5, 0.5, 0.496)  # the DEM drum's eps and fill, Lambda Pe ~ 6.5


def median_time(f, repeats):
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--scipy-repeats", type=int, default=3)
    ap.add_argument("--map", type=int, default=100)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()

    r = _core.thick_solve(*CASE)
    nx, neta = r["nx"], r["neta"]
    m = ThickScipy(*CASE, nx, neta)
    c = np.random.default_rng(0).uniform(0.05, 0.95, nx * neta)
    core_R = _core._thick_residual(*CASE, c, nx, neta)["R"]
    print(f"residuals, core vs numpy, at a random field: max |difference| {np.max(np.abs(core_R - m.residual(c))):.1e}"
          f" (max |R| {np.max(np.abs(core_R)):.1e})")

    t_core = median_time(lambda: _core.thick_solve(*CASE), a.repeats)
    holder = {}
    t_scipy = median_time(lambda: holder.update(out=ThickScipy(*CASE, nx, neta).solve()), a.scipy_repeats)
    _, dep, it = holder["out"]
    print(f"case eps, Lambda, Pe, Phi, fill = {CASE}, grid {nx}x{neta}, tol 1e-10")
    print(f"| path | median time per steady solve | Newton steps | index |")
    print(f"|---|---|---|---|")
    print(f"| core (_core.thick_solve) | {t_core * 1e3:.1f} ms ({a.repeats} runs) | {r['newton_iterations']} "
          f"({r['factorizations']} factorisations) | "
          f"{r['index']:.8f} |")
    print(f"| SciPy (bench/thick_scipy.py) | {t_scipy * 1e3:.0f} ms ({a.scipy_repeats} runs) | {it} | "
          f"{m.index(dep):.8f} |")
    print(f"ratio SciPy / core: {t_scipy / t_core:.0f}x")

    n = a.map
    L, P = np.meshgrid(np.logspace(-1, 1, n), np.logspace(0, 2, n), indexing="ij")
    P[1::2] = P[1::2, ::-1]  # serpentine: consecutive points are neighbours
    cols = [np.full(n * n, CASE[0]), L.ravel(), P.ravel(), np.full(n * n, CASE[3]), np.full(n * n, CASE[4])]
    t = time.perf_counter()
    out = _core.thick_batch(*cols, outputs=["index", "newton_iterations", "factorizations"], threads=a.threads)
    wall = time.perf_counter() - t
    st = out["status"]
    ok = st >= 0
    print(f"{n}x{n} (Lambda, Pe) map, threads={a.threads}: {wall:.1f} s, {np.sum(ok)} successes, "
          f"{np.sum(~ok)} failures (statuses {sorted(set(st[~ok].tolist()))}); per point: mean "
          f"{np.mean(out['newton_iterations'][ok]):.2f} Newton steps, {np.mean(out['factorizations'][ok]):.2f} "
          f"factorisations; {2 * wall / (n * n) * 1e3:.1f} ms a point per thread")


if __name__ == "__main__":
    main()
