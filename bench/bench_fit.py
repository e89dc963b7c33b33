"""Fit timings (medians): drumseg.fit on synthetic 15-bin profiles, and the cost of its batches.

    python3 bench/bench_fit.py [--repeats N]

Cases (issue 11's targets: a 1-parameter fit to a 15-bin profile under 0.1 s, a 3-parameter
size-scene fit under 2 s): data drawn from the model with sigma = 0.01 on x in (0.05, 0.95),
half fill; each fit from its default start (the start grid included) and, separately, from a
given start value. Per case: median wall time, model points solved (nfev), core calls, and
the median time per point solved. Last, one batch of the model points a Jacobian needs,
through solve_batch(x=...) and through a loop of _core.solve, for the per-point overhead.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import numpy as np

from drumseg import _core
from drumseg.fitting import fit
from drumseg.fitting.synthetic import synthetic_profile

CASES = (
    ("surface", {"s": 3.0}, ("s",), {"s": 2.0}),
    ("percolation", {"p": 3.0}, ("p",), {"p": 2.0}),
    ("percolation", {"p": 3.0}, ("p", "Phi"), {"p": 2.0}),
    ("size", {"theta": -0.3, "gamma_c": 0.5}, ("theta", "gamma_c", "a"), {"theta": -0.2, "gamma_c": 0.7}),
)


def _median_time(f, repeats):
    times, out = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args()
    print(f"# drumseg {_core.__version__}, {platform.processor() or platform.machine()}, "
          f"median of {args.repeats} fits, 15 bins, 8 Gauss-Legendre nodes per bin")
    fit(synthetic_profile("surface", {"s": 2.0}, bins=15), "surface")  # imports, first-call costs
    print(f"{'scene':<12s} {'free':<20s} {'start':<8s} {'median s':>9s} {'points':>7s} {'calls':>6s} "
          f"{'ms/point':>9s}  result")
    for scene, truth, free, start in CASES:
        ds = synthetic_profile(scene, truth, bins=15, sigma=0.01, rng=np.random.default_rng(7))
        fixed = {k: v for k, v in truth.items() if k not in free}
        for label, kw in (("default", {}), ("given", start)):
            t, res = _median_time(lambda: fit(ds, scene, free=free, fixed=fixed, **kw), args.repeats)
            pr = res.problem
            vals = ", ".join(f"{k}={res.values[k]:.4g}+-{res.errors[k]:.2g}" for k in res.free)
            print(f"{scene:<12s} {','.join(free):<20s} {label:<8s} {t:9.4f} {res.nfev:7d} {pr.ncalls:6d} "
                  f"{1e3 * t / max(res.nfev, 1):9.3f}  {vals}; chi2/ndf {res.chi2:.3g}/{res.ndf}")
    # one Jacobian's batch of points: solve_batch(x=) against a loop of solve
    from drumseg.fitting.model import layout
    from drumseg.fitting.data import fit_data
    from drumseg.registry import SCENES

    print("\n# one batch of 2 n_free points at the nodes of 15 bins (120 x): solve_batch(x=) vs a solve() loop")
    for scene, truth, free, _ in CASES[::-1][:3]:
        ds = synthetic_profile(scene, truth, bins=15)
        x = layout(fit_data(ds)).x
        sc = SCENES[scene]
        n = 2 * len(free)
        v = {k: np.float64(val) for k, val in sc.check(truth).items()}
        cols = sc.core_columns(v, n)
        mix = sc.mixture(**truth).to_core()
        tb, _ = _median_time(lambda: _core.solve_batch(dict(cols), outputs=["phi_alpha"], x=x, workers=1),
                             args.repeats * 3)
        tl, _ = _median_time(lambda: [_core.solve(mix, 0.5, 0.5, None, x) for _ in range(n)], args.repeats * 3)
        print(f"{scene:<12s} n={n}: solve_batch {1e3 * tb:.3f} ms, solve loop {1e3 * tl:.3f} ms "
              f"(batch / loop = {tb / tl:.2f})")


if __name__ == "__main__":
    main()
