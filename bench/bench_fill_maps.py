"""The fill interpolant (docs/methods.md) on the issue 12 map: percolation at fill 0.15 over
(p = linspace(0, 10, n), Phi = linspace(0.01, 0.99, n)), rtol 1e-8, outputs index, phi_core,
phi_wall. Not a test.

For the flag on and off (solve_batch's fill_tables, which sweep() turns on for this map):
the work per point (right-hand sides, the interpolants' nodes included), CPU us per point and
wall on 2 threads; the flag off on a sub-grid of p (every Phi) unless --full-off, its work per
point being the same whatever the sub-grid. Then the accuracy of served points against the
per-point path at rtol 1e-12 on a sub-grid (max |diff| / (rtol scale), scale 1 for index, min(Phi,
1-Phi) for u0, phi_core, phi_wall), and the share of points served.

    python3 bench/bench_fill_maps.py [--n 1000] [--repeats 3] [--off-p 20] [--full-off]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import time

import numpy as np

import drumseg
from drumseg import _core

RTOL = 1e-8
OUTPUTS = ["index", "phi_core", "phi_wall", "u0", "nfev"]


def columns(p, Phi, fill=0.15):
    P, F = np.meshgrid(p, Phi, indexing="ij")
    one = np.ones(P.size)
    return {"g_aa": one, "g_ab": one, "g_ba": one, "g_bb": one, "c_a": one, "c_b": one, "p": P.ravel(),
            "a": one, "Phi": F.ravel(), "fill": fill * one}


def cpu_seconds():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def timed_batch(cols, fill_tables, workers=2, rtol=RTOL, outputs=OUTPUTS):
    """solve_batch as sweep() calls it (one batch; results do not depend on chunking)."""
    e0 = _core.fill_interpolant_evaluations()
    load = os.getloadavg()[0]
    c0, t0 = cpu_seconds(), time.perf_counter()
    r = _core.solve_batch(cols, outputs, rtol=rtol, workers=workers, fill_tables=fill_tables)
    wall, cpu = time.perf_counter() - t0, cpu_seconds() - c0
    nodes = _core.fill_interpolant_evaluations() - e0
    n = r["status"].size
    work = (float(np.nansum(r["nfev"])) + nodes) / n
    return r, {"wall": wall, "cpu_us": cpu / n * 1e6, "work": work, "node_work": nodes / n, "load": load,
               "served": float(((r["nfev"] == 0) & (r["status"] >= 0)).mean()),
               "failed": int((r["status"] < 0).sum())}


def line(tag, n, s):
    return (f"{tag}: {n} pts, wall {s['wall']:.2f} s, cpu {s['cpu_us']:.1f} us/pt, work {s['work']:.1f} rhs/pt "
            f"(nodes {s['node_work']:.1f}), served {s['served']:.4f}, failed {s['failed']}, load {s['load']:.1f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--off-p", type=int, default=20, help="p values of the flag-off sub-grid")
    ap.add_argument("--full-off", action="store_true", help="the flag off on the whole map too")
    ap.add_argument("--acc-p", type=int, default=10, help="p values of the accuracy sub-grid")
    a = ap.parse_args(argv)
    print(f"drumseg {drumseg.__version__}, {os.cpu_count()} cpus, load {os.getloadavg()[0]:.1f}", flush=True)
    p = np.linspace(0.0, 10.0, a.n)
    Phi = np.linspace(0.01, 0.99, a.n)
    cols = columns(p, Phi)
    N = p.size * Phi.size

    # the sweep() path itself once (the flag as the map sets it), then the batch repeated
    t0 = time.perf_counter()
    ds = drumseg.sweep("percolation", p=p, Phi=Phi, fill=0.15, outputs=("index", "phi_core", "phi_wall"), rtol=RTOL,
                       workers=2, progress=False)
    print(f"drumseg.sweep (fill_tables on by the map's rule): {N} pts, wall {time.perf_counter() - t0:.2f} s, "
          f"failed {int((ds.status.values < 0).sum())}", flush=True)
    on = []
    for _ in range(a.repeats):
        r_on, s = timed_batch(cols, True)
        on.append(s)
        print(line("fill_tables on ", N, s), flush=True)
    med = {k: statistics.median(x[k] for x in on) for k in ("wall", "cpu_us", "work")}
    print(f"fill_tables on, median of {a.repeats}: wall {med['wall']:.2f} s, cpu {med['cpu_us']:.1f} us/pt, "
          f"work {med['work']:.1f} rhs/pt", flush=True)

    if a.full_off:
        off_cols, n_off = cols, N
    else:
        p_off = p[np.linspace(0, p.size - 1, a.off_p).round().astype(int)]
        off_cols, n_off = columns(p_off, Phi), p_off.size * Phi.size
    r_off, s_off = timed_batch(off_cols, False)
    print(line("fill_tables off", n_off, s_off), flush=True)
    print(f"ratio off/on: work {s_off['work'] / med['work']:.1f}x, cpu per point {s_off['cpu_us'] / med['cpu_us']:.1f}x; "
          f"flag off extrapolated to the full map: {s_off['wall'] / n_off * N:.1f} s wall", flush=True)

    # accuracy of served points against the per-point path at rtol 1e-12, on a sub-grid
    p_acc = p[np.linspace(0, p.size - 1, a.acc_p).round().astype(int)]
    acc_cols = columns(p_acc, Phi)
    r, _ = timed_batch(acc_cols, True)
    t0 = time.perf_counter()
    ref, _ = timed_batch(acc_cols, False, rtol=1e-12)
    served = (r["nfev"] == 0) & (r["status"] >= 0)
    ok = served & (ref["status"] >= 0)
    m = np.minimum(acc_cols["Phi"], 1 - acc_cols["Phi"])
    msg = []
    for k in ("index", "u0", "phi_core", "phi_wall"):
        scale = 1.0 if k == "index" else m[ok]
        d = np.abs(r[k] - ref[k])[ok] / (RTOL * scale)
        msg.append(f"{k} {d.max():.3g}")
    print(f"accuracy vs per-point rtol 1e-12 on {p_acc.size} x {Phi.size} pts ({ok.sum()} served and compared, "
          f"reference {time.perf_counter() - t0:.1f} s): max |diff| / (rtol scale): " + ", ".join(msg), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
