"""Where the thick-layer steady solver converges at strong segregation (bench/README_thick.md).

5 grids x 4 (eps, fill) x 5 Lambda Pe from 70 to 4000, Phi = 0.5: the successes per Lambda Pe and
the wall time (failures are statuses < 0 with NaN outputs, never numbers).

    python bench/thick_robustness.py
"""

import collections
import time

from drumseg import _core

GRIDS = [(24, 8), (32, 8), (40, 10), (48, 16), (80, 20)]
GEOMETRIES = [(0.36, 0.496), (0.1, 0.5), (0.36, 0.7), (0.1, 0.3)]  # eps, fill
STRENGTHS = [(70, 20), (150, 30), (300, 60), (1000, 100), (4000, 200)]  # Lambda Pe, Pe


def main():
    ok = collections.Counter()
    t = time.perf_counter()
    for nx, neta in GRIDS:
        for eps, fill in GEOMETRIES:
            for lp, pe in STRENGTHS:
                ok[lp] += bool(_core.thick_solve(eps, lp / pe, pe, 0.5, fill, nx=nx, neta=neta)["success"])
    n = len(GRIDS) * len(GEOMETRIES)
    print(f"successes by Lambda Pe (of {n} = {len(GRIDS)} grids x {len(GEOMETRIES)} (eps, fill)): "
          f"{dict(ok)}, total {sum(ok.values())} of {n * len(STRENGTHS)}, wall {time.perf_counter() - t:.0f} s")


if __name__ == "__main__":
    main()
