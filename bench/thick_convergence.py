"""Grid convergence of the thick-layer steady solver (docs/methods.md, "The thick layer").

Two tables:
1. the observed order on a smooth case, from grids refined by 2 in both directions
   (successive differences of the bed profile at fixed labels: order = log2(d_k / d_{k+1}));
2. per case of the typical range, the error of each candidate grid in phi on the bed (max over
   fixed bed labels) against a much finer grid; the default grid is the cheapest one within 1e-3
   on every case.

    python bench/thick_convergence.py            # both tables (minutes)
    python bench/thick_convergence.py --order    # only the first
"""

import argparse
import time

import numpy as np

from drumseg import _core

DEM = (0.36, 0.458, 11.4, 0.5, 0.5034)  # the shared DEM drum's fit (docs/fit.md): Lambda Pe = 5.2
CASES = [  # eps, Lambda, Pe, Phi, fill: the DEM point, Lambda Pe ~ 6.5 and 30, a nearly full drum
    DEM,
    (0.36, 1.0, 6.5, 0.5, 0.496),
    (0.36, 3.0, 10.0, 0.5, 0.496),
    (0.5, 1.0, 10.0, 0.5, 0.9),
]
CANDIDATES = [(48, 16), (64, 16), (64, 24), (96, 24), (96, 32), (128, 32), (128, 48)]
FINE = (256, 96)
SMOOTH = (0.36, 0.3, 3.0, 0.5, 0.496)
ORDER_GRIDS = [(24, 8), (48, 16), (96, 32), (192, 64)]


def labels(case, n=40, top=1.0):
    x_min = _core.thick_solve(*case[:1], 0.0, 1.0, case[3], case[4], nx=8, neta=4)["x_min"]
    return np.linspace(x_min + 0.02 * (1 - x_min), top, n)


def profile(case, nx, neta, x):
    t = time.perf_counter()
    r = _core.thick_solve(*case, x=x, nx=nx, neta=neta)
    if not r["success"]:
        raise RuntimeError(f"{case} on {nx}x{neta}: {r['message']}")
    return r["phi_alpha"], time.perf_counter() - t


def order_table():
    x = labels(SMOOTH, top=0.95)
    runs = [_core.thick_solve(*SMOOTH, x=x, nx=nx, neta=ne) for nx, ne in ORDER_GRIDS]
    prof = [r["phi_alpha"] for r in runs]
    wall = [r["phi_wall"] for r in runs]
    diffs = [np.max(np.abs(prof[k + 1] - prof[k])) for k in range(len(prof) - 1)]
    dwall = [abs(wall[k + 1] - wall[k]) for k in range(len(wall) - 1)]
    print(f"observed order, case eps, Lambda, Pe, Phi, fill = {SMOOTH}: phi at {len(x)} bed labels in "
          f"[{x[0]:.3f}, 0.95] (max), and phi_wall (label 1)")
    print("| grids | max difference, labels <= 0.95 | order | phi_wall difference | order |")
    print("|---|---|---|---|---|")
    for k, d in enumerate(diffs):
        order = "" if k == 0 else f"{np.log2(diffs[k - 1] / d):.2f}"
        worder = "" if k == 0 else f"{np.log2(dwall[k - 1] / dwall[k]):.2f}"
        a, b = ORDER_GRIDS[k], ORDER_GRIDS[k + 1]
        print(f"| {a[0]}x{a[1]} -> {b[0]}x{b[1]} | {d:.2e} | {order} | {dwall[k]:.2e} | {worder} |")


def default_table():
    print(f"\nerror in phi on the bed (max over 40 labels up to 0.95; phi_wall apart, first order) against "
          f"{FINE[0]}x{FINE[1]}")
    print("| case (eps, Lambda, Pe, Phi, fill) | " + " | ".join(f"{a}x{b}" for a, b in CANDIDATES) + " |")
    print("|---|" + "---|" * len(CANDIDATES))
    worst = np.zeros(len(CANDIDATES))
    for case in CASES:
        x = labels(case, top=0.95)
        ref, _ = profile(case, *FINE, x)
        errs = [np.max(np.abs(profile(case, nx, ne, x)[0] - ref)) for nx, ne in CANDIDATES]
        worst = np.maximum(worst, errs)
        if case == DEM:
            dem_errs = errs
        print(f"| {case} | " + " | ".join(f"{e:.1e}" for e in errs) + " |", flush=True)
    print("| worst | " + " | ".join(f"{e:.1e}" for e in worst) + " |")
    x = labels(DEM, top=0.95)
    times = [np.median([profile(DEM, nx, ne, x)[1] for _ in range(5)]) * 1e3 for nx, ne in CANDIDATES]
    print("| ms per solve at the DEM point (median of 5) | " + " | ".join(f"{t:.0f}" for t in times) + " |")
    for name, errs in (("every case", worst), ("the DEM point", dem_errs)):
        ok = [g for g, e in zip(CANDIDATES, errs) if e <= 1e-3]
        if ok:
            cheapest = min(ok, key=lambda g: g[0] * g[1])
            print(f"cheapest within 1e-3 on {name}: {cheapest[0]}x{cheapest[1]}")
        else:
            print(f"no candidate within 1e-3 on {name}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--order", action="store_true", help="only the observed-order table")
    args = ap.parse_args()
    order_table()
    if not args.order:
        default_table()
