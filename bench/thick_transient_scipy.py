"""The thick-layer transient the plain SciPy way: drumseg.references.thick_transient (first-order
finite volumes on a uniform (x, eta) grid, method of lines, the bed's bands as exact delay lines
read from the step history, scipy.integrate.BDF with the analytic sparse Jacobian and SuperLU).

The baseline of the core's transient benchmark (issue 19 item 5: `_core.thick_evolve`, 20
revolutions at the default grid in < 2 s; bench/bench_thick_evolve.py is the core's side). Import
`run` for the ratio in the same run:

    sys.path.insert(0, "bench"); from thick_transient_scipy import run
    r = run(0.36, 0.458, 11.4, 0.5, 0.5034, 20.0, nx=48, neta=16, rtol=1e-3)   # r["seconds"], ...

Run alone (prints the load before and after, the median of --repeats runs, and with --accuracy the
time-stepping error at this rtol against rtol = 1e-7 on the same grid; with --core, when the core
has thick_evolve, it also times the core at --core-rtol on the same grid, interleaved with this
side's runs, and with --accuracy the core's time error against its own rtol 1e-5):

    python bench/thick_transient_scipy.py [--repeats 3] [--revolutions 20] [--nx 48] [--neta 16]
                                          [--rtol 1e-3] [--accuracy] [--core [--core-rtol 1e-3]]

Not the core's discretisation: the same grid size and tolerance, but first order in space on a
uniform grid (the core: MUSCL on a sine-stretched x grid), and BDF's error control (atol = rtol on
every unknown) instead of the core's SDIRK2 with its RMS norm over the layer's cells. A fair ratio
compares equal time-stepping error: --accuracy gives this side's.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from drumseg.references.thick_transient import thick_transient_reference

DEM_POINT = dict(eps=0.36, Lambda=0.458, Pe=11.4, Phi=0.5, fill=0.5034)  # the shared DEM run's fit


def run(eps: float, Lambda: float, Pe: float, Phi: float, fill: float, revolutions: float, nx: int = 48,
        neta: int = 16, rtol: float = 1e-3, n_out: int = 101) -> dict:
    """One transient from uniform Phi, timed (wall clock around the whole call, set-up included).

    Returns seconds, success, message, revolution, index, index_drum, x, phi_alpha, steps,
    evaluations (right-hand sides), jacobians, factorizations, inventory_error, nx, neta, rtol."""
    t0 = time.perf_counter()
    sol = thick_transient_reference(eps, Lambda, Pe, Phi, fill, revolutions, n_out=n_out, nx=nx, neta=neta,
                                    rtol=rtol)
    seconds = time.perf_counter() - t0
    keys = ("success", "message", "revolution", "index", "index_drum", "x", "phi_alpha", "steps", "evaluations",
            "jacobians", "factorizations", "inventory_error", "nx", "neta")
    return dict({k: sol[k] for k in keys}, seconds=seconds, rtol=rtol)


def time_error(point: dict, revolutions: float, nx: int, neta: int, rtol: float, n_out: int = 101,
               tight: float = 1e-7) -> dict:
    """The time-stepping error at rtol: max over outputs of |index - index(tight)| and of the bed
    profile's, same grid."""
    a = run(**point, revolutions=revolutions, nx=nx, neta=neta, rtol=rtol, n_out=n_out)
    b = run(**point, revolutions=revolutions, nx=nx, neta=neta, rtol=tight, n_out=n_out)
    return {"index": float(np.max(np.abs(a["index"] - b["index"]))),
            "phi_alpha": float(np.max(np.abs(a["phi_alpha"] - b["phi_alpha"]))), "tight_seconds": b["seconds"]}


def _load() -> str:
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--revolutions", type=float, default=20.0)
    ap.add_argument("--nx", type=int, default=48)
    ap.add_argument("--neta", type=int, default=16)
    ap.add_argument("--rtol", type=float, default=1e-3)
    ap.add_argument("--accuracy", action="store_true", help="also the time error against rtol = 1e-7")
    ap.add_argument("--core", action="store_true", help="also time _core.thick_evolve, interleaved")
    ap.add_argument("--core-rtol", type=float, default=1e-3)
    args = ap.parse_args()
    core = _core_evolve() if args.core else None
    print(f"before: {_load()} ({os.cpu_count()} cpus)")
    runs, core_runs = [], []
    for _ in range(args.repeats):
        runs.append(run(**DEM_POINT, revolutions=args.revolutions, nx=args.nx, neta=args.neta, rtol=args.rtol))
        if core is not None:
            core_runs.append(_timed_core(core, args.revolutions, args.nx, args.neta, args.core_rtol))
    print(f"after:  {_load()}")
    r = runs[-1]
    secs = [x["seconds"] for x in runs]
    print(f"SciPy reference transient, DEM point {DEM_POINT}, {args.revolutions:g} revolutions, "
          f"{args.nx} x {args.neta}, rtol {args.rtol:g}: success {r['success']} ({r['message']})")
    print(f"  wall: median {statistics.median(secs):.3f} s of {args.repeats} ({', '.join(f'{s:.3f}' for s in secs)})")
    print(f"  steps {r['steps']}, right-hand sides {r['evaluations']}, Jacobians {r['jacobians']}, "
          f"LU factorisations {r['factorizations']}; {1e3 * statistics.median(secs) / r['steps']:.2f} ms a step")
    print(f"  index at 1, 2, 5, {args.revolutions:g} rev: "
          + ", ".join(f"{np.interp(t, r['revolution'], r['index']):.5f}" for t in (1, 2, 5, args.revolutions)))
    print(f"  inventory error (max over steps) {r['inventory_error']:.2e}")
    if args.accuracy:
        e = time_error(DEM_POINT, args.revolutions, args.nx, args.neta, args.rtol)
        print(f"  time error at rtol {args.rtol:g} against 1e-7 (same grid): index {e['index']:.2e}, "
              f"bed profile {e['phi_alpha']:.2e} (the rtol 1e-7 run: {e['tight_seconds']:.2f} s)")
        print(f"  {_load()}")
    if core is not None:
        _report_core(core, core_runs, statistics.median(secs), args)


def _core_evolve():
    from drumseg import _core

    if not hasattr(_core, "thick_evolve"):
        raise SystemExit("--core: drumseg._core has no thick_evolve in this build")
    return _core.thick_evolve


def _timed_core(core, revolutions: float, nx: int, neta: int, rtol: float) -> dict:
    t0 = time.perf_counter()
    sol = core(**DEM_POINT, revolutions=revolutions, n_out=101, rtol=rtol, nx=nx, neta=neta)
    return dict(sol, seconds=time.perf_counter() - t0)


def _report_core(core, core_runs: list, scipy_median: float, args) -> None:
    c = core_runs[-1]
    secs = [x["seconds"] for x in core_runs]
    print(f"core thick_evolve, same point and grid, rtol {args.core_rtol:g}: status {c['status']} ({c['message']})")
    print(f"  wall: median {statistics.median(secs):.3f} s of {len(secs)} ({', '.join(f'{s:.3f}' for s in secs)}); "
          f"steps {c['steps']}, rejected {c.get('rejected')}, factorisations {c.get('factorizations')}")
    print(f"  SciPy / core wall time: {scipy_median / statistics.median(secs):.2f} (the SciPy side at rtol {args.rtol:g})")
    if args.accuracy:
        tight = _timed_core(core, args.revolutions, args.nx, args.neta, 1e-5)
        e_i = float(np.max(np.abs(np.asarray(c["index"]) - np.asarray(tight["index"]))))
        e_p = float(np.max(np.abs(np.asarray(c["phi_alpha"]) - np.asarray(tight["phi_alpha"]))))
        print(f"  core time error at rtol {args.core_rtol:g} against 1e-5 (same grid): index {e_i:.2e}, "
              f"bed profile {e_p:.2e} (the rtol 1e-5 run: {tight['seconds']:.2f} s)")
        print(f"  {_load()}")


if __name__ == "__main__":
    main()
