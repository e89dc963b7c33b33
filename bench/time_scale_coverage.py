"""Coverage of drumseg.measurement.clock.time_scale's error on synthetic series with a known time scale.

Truth: the measured series I0 + (I_inf - I0)(1 - exp(-t/T)) plus AR(1) noise (as tests/python/
test_measure_clock.py: 301 snapshots 1/20 revolution apart, sd 0.02, rho 0.5); the model's rise
1 - exp(-t/T_model) on its own grid, so the true factor is k = T / T_model. Prints how often
|k - k_true| < k_err (68 % expected), and the pulls' mean and standard deviation.

    python3 bench/time_scale_coverage.py [--reps 200] [--n-boot 200]
"""

import argparse
import os
import time

import numpy as np

from drumseg.measurement.synthetic import ar1_noise as ar1
from drumseg.measurement.clock import time_scale

T, T_MODEL, I0, I_INF = 2.0, 0.3, 0.1, 0.6
REV = np.arange(301) / 20.0




def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=200)
    ap.add_argument("--n-boot", type=int, default=200)
    a = ap.parse_args()
    tm = np.linspace(0, 15, 1501)
    im = -np.expm1(-tm / T_MODEL)
    k_true = T / T_MODEL
    rng = np.random.default_rng(1)
    pulls = []
    t0 = time.perf_counter()
    for rep in range(a.reps):
        y = I0 + (I_INF - I0) * -np.expm1(-REV / T) + ar1(rng, REV.size, 0.02, 0.5)
        r = time_scale(y, tm, im, REV, steady_from=10.0, n_boot=a.n_boot, seed=rep)
        pulls.append((r.k - k_true) / r.k_err)
    pulls = np.array(pulls)
    print(f"k_true {k_true:.4f}, {a.reps} series, n_boot {a.n_boot}: covered {np.mean(np.abs(pulls) < 1):.3f}, "
          f"pulls {pulls.mean():+.2f} +- {pulls.std(ddof=1):.2f}; {time.perf_counter() - t0:.0f} s, "
          f"load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
