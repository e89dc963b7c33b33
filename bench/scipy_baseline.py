"""The plain SciPy baseline of the work-precision benchmark (thin wrapper).

What a user without drumseg would write: solve_ivp on pred7 in x, quad for the index,
brentq for the fill shooting. The code lives in the installed package
(drumseg.benchmark.scipy_baseline_solve) so that `drumseg bench` runs anywhere; this script
solves one point with it and with drumseg, side by side.

    python bench/scipy_baseline.py [--scene surface] [--rtol 1e-8] [--method RK45]
"""

from __future__ import annotations

import argparse
import time

from drumseg.benchmark import ALL_CASES, reference, scipy_baseline_solve, time_drumseg


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="surface", choices=list(ALL_CASES))
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--method", default="RK45", help="solve_ivp method (RK45, DOP853, LSODA, Radau, ...)")
    a = ap.parse_args()
    sc = ALL_CASES[a.scene]
    ref = reference(sc)
    scipy_baseline_solve(sc.coefficients, sc.Phi, sc.fill, rtol=1e-4, method=a.method)  # warm-up (imports)
    t0 = time.perf_counter()
    out = scipy_baseline_solve(sc.coefficients, sc.Phi, sc.fill, rtol=a.rtol, method=a.method, x=sc.x_points())
    dt = time.perf_counter() - t0
    td = time_drumseg(sc, "auto", a.rtol)
    print(f"{sc.label}, rtol {a.rtol:g}")
    print(f"  scipy {a.method:7s}: u0 = {out['u0']:.12g}  index = {out['index']:.12g}  "
          f"({dt * 1e3:.1f} ms, {out['nfev']} ODE right-hand sides, profile included)")
    print(f"  drumseg auto  : u0 = {td['u0_batch']:.12g}  index = {td['index_batch']:.12g}  "
          f"({td['seconds_per_point'] * 1e6:.1f} us per point in solve_batch)")
    print(f"  reference     : u0 = {ref['u0']:.12g}  index = {ref['index']:.12g}  ({ref['kind']})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
