"""Speed of the thick-layer transient: `_core.thick_evolve` over 20 revolutions at the default grid
(48 x 16), the DEM-like point eps 0.36, Lambda 0.458, Pe 11.4, Phi 0.5, fill 0.5034 (issue 19 item 5:
target < 2 s), medians of repeated runs, with the machine's load beside them.

The baseline, when it is on the path: helper R's independent SciPy transient
(python/drumseg/references/thick_transient.py, `thick_transient_reference`, BDF on a first-order
layer with exact delay lines), timed once in the same run; the ratio is the figure to read on a
shared machine. Its layer is first order in space and the core's second order (limited), so their
index(t) differ by the spatial error (printed), not only by the time stepping.

    .venv/bin/python bench/bench_thick_evolve.py [--repeat 5] [--rtol 1e-3] [--revolutions 20]
        [--baseline /work/wt-R/python/drumseg/references/thick_transient.py]

--baseline loads that file as drumseg.references.thick_transient (before R's branch is merged).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from drumseg import _core

POINT = dict(eps=0.36, Lambda=0.458, Pe=11.4, Phi=0.5, fill=0.5034)


def load() -> str:
    return "load average " + ", ".join(f"{v:.2f}" for v in os.getloadavg())


def time_core(revolutions: float, rtol: float, repeat: int):
    times, r = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = _core.thick_evolve(*POINT.values(), revolutions, n_out=101, rtol=rtol)
        times.append(time.perf_counter() - t0)
    return times, r


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--rtol", type=float, default=1e-3)
    ap.add_argument("--revolutions", type=float, default=20.0)
    ap.add_argument("--baseline", default=None, help="the SciPy reference's file, if not on this branch")
    a = ap.parse_args()
    if a.baseline:
        import importlib.util
        import sys

        import drumseg.references  # noqa: F401  (the package its relative imports resolve in)

        name = "drumseg.references.thick_transient"
        spec = importlib.util.spec_from_file_location(name, a.baseline)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    print(f"start: {load()}")
    times, r = time_core(a.revolutions, a.rtol, a.repeat)
    med = statistics.median(times)
    print(f"core thick_evolve, {a.revolutions:g} rev, default grid {r['nx']} x {r['neta']}, rtol {a.rtol:g}: "
          f"median {med:.3f} s over {a.repeat} runs (min {min(times):.3f}, max {max(times):.3f}); "
          f"{r['steps']} steps ({r['rejected']} rejected), {r['evaluations']} residual evaluations, "
          f"{r['factorizations']} LU factorisations; {med / r['evaluations'] * 1e3:.3f} ms per evaluation "
          f"(all work included); inventory error {r['inventory_error']:.1e}; index end {r['index'][-1]:.8f}, "
          f"steady {r['index_steady']:.8f}; target < 2 s: {'met' if med < 2.0 else 'NOT met'}")
    try:
        from drumseg.references.thick_transient import thick_transient_reference
    except ImportError:
        print("baseline: drumseg.references.thick_transient is not on this branch (helper R's); "
              "run this bench after merging it for the SciPy/core ratio")
        print(f"end: {load()}")
        return 0
    t0 = time.perf_counter()
    ref = thick_transient_reference(*POINT.values(), a.revolutions, n_out=101, rtol=a.rtol)
    ts = time.perf_counter() - t0
    d = np.nanmax(np.abs(np.asarray(ref["index"]) - r["index"]))
    print(f"baseline SciPy thick_transient_reference, same point, grid and rtol: {ts:.3f} s (1 run), "
          f"{ref['steps']} steps; ratio SciPy / core {ts / med:.1f}x; max |index difference| {d:.2e} "
          f"(first- against second-order layer)")
    print(f"end: {load()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
