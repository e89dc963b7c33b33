"""Every example of docs/limits.md, one function per section, printing what the page quotes.

Run against the installed package: ``python3 bench/limits_examples.py [section ...]``
(sections 1-11 and ``status``; default all but the slow 10b). The page's numbers are copied
from this script's output; rerun it after a change of the core and update the page.
"""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np

import drumseg
from drumseg import Drum, Flow, Mixture, _core, solve, sweep


def _r(sol):
    """status, success and message of a Solution in one line."""
    return f"status={sol.status} success={sol.success} msg={sol.message!r}"


def status_table():
    """Every status code the core has, with its message."""
    for k in range(-20, 20):
        if _core.status_message(k) != "unknown status":
            print(k, _core.status_message(k))


def s1_validity_band():
    x = np.linspace(-0.999999, 0.999999, 2_000_001)
    cases = [("identical", Mixture.identical()), ("surface(10)", Mixture.surface(10)),
             ("percolation(5)", Mixture.percolation(5)), ("all 1, a=10", Mixture.identical(a=10)),
             ("size(0.3)", Mixture.size(0.3))]
    for name, m in cases:
        s = solve(m, 0.5, x=x)
        print(f"{name}: band [{x[s.valid].min():.6f}, {x[s.valid].max():.6f}] fraction {s.valid.mean():.3f}", _r(s))
    s = solve(Mixture.identical(), 0.5, x=[0.2, 0.5, 0.9, -0.5, -0.9])
    print("identical u", np.round(s.u_alpha, 6), "F", np.round(s.F, 3), "valid", s.valid)
    for p in (80, 700):
        s = solve(Mixture.percolation(p), 0.5, x=[0.0])
        print(f"percolation({p}) x=0: valid {s.valid}, psi {s.psi}", _r(s))


def s2_erosion_pole():
    xe = -np.linspace(0, 0.999, 20001)
    cases = [("size(0.1)", Mixture.size(0.1)), ("size(0.3)", Mixture.size(0.3)), ("size(0.9)", Mixture.size(0.9)),
             ("gamma_a=((1,2),(0.5,1))", Mixture(gamma_a=((1, 2), (0.5, 1)))),
             ("gamma_a=((2,1),(1,3)), gamma_c=(1,2), a=3", Mixture(gamma_a=((2, 1), (1, 3)), gamma_c=(1, 2), a=3))]
    for name, m in cases:
        s = solve(m, 0.5, x=xe)
        k = int(np.argmax(np.isnan(s.u_alpha)))
        print(f"{name}: last valid x {xe[k-1]:.6f} F {s.F[k-1]:.5f} phi {s.phi_alpha[k-1]:.2g}", _r(s))
    for name, fl in (("constant C", Flow(1.0, 0.6, 0.3)), ("theta_r pair", Flow(1.0, (0.6, 0.7), 0.3))):
        s = solve(Mixture.size(0.3), 0.5, flow=fl, x=xe[::1000])
        print(f"size(0.3) with {name}: v finite {np.isfinite(s.v).sum()}/{s.v.size}", _r(s))


def s3_deposition_half():
    m = Mixture(gamma_a=((3.3045, 109.17), (22.848, 0.1549)), gamma_c=(0.4902, 0.16077), a=0.004554)
    s = solve(m, 0.3, x=[0, 1e-4, 5e-4, 1e-3, 1e-2, 0.5])
    print("general Phi 0.3:", _r(s))
    print("  F", s.F, "valid", s.valid, "u", s.u_alpha, "index", s.index, "loading_residual", s.loading_residual)
    for fill in (0.45, 0.5, 0.51, 0.55):
        t0 = time.perf_counter()
        s = solve(m, 0.5, drum=Drum(fill), x=[0.0])
        print(f"  same mixture Phi 0.5 fill {fill}: status {s.status} index {s.index} ({time.perf_counter()-t0:.2f} s)")
    # the six-decade box, 1000 points at fill 1/2
    rng = np.random.default_rng(0)
    n = 1000
    cols = {k: 10 ** rng.uniform(-3, 3, n) for k in ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "a")}
    cols["p"] = np.zeros(n)
    cols["Phi"] = 1 / (1 + np.exp(-rng.uniform(-20, 20, n)))
    cols["fill"] = np.full(n, 0.5)
    r = _core.solve_batch(cols, ["index", "asymmetry"], rtol=1e-8, workers=2)
    codes, counts = np.unique(r["status"], return_counts=True)
    print("six decades, 1000 points fill 1/2, status counts:", dict(zip(codes.tolist(), counts.tolist())))


def s4_surface_s_near_1():
    for s_ in (1 - 1e-12, 1.0, 1 + 1e-12, 1 + 1e-6, 1.5, 10):
        r = solve(Mixture.surface(s_), 0.3, x=[0.5, 1 - 1e-15, np.nextafter(1, 0)])
        print(f"s={s_!r}: phi_wall {r.phi_wall} u {r.u_alpha}", _r(r))
    for s_ in (1 - 1e-6, 1 + 1e-3):
        r = solve(Mixture.surface(s_), 0.5)
        print(f"s={s_!r} Phi 1/2: index {r.index!r} first order {abs(s_-1)*0.5:.6g}")
    for s_ in (1e3, 1e6):
        print(f"s={s_:g} Phi 1/2: index {solve(Mixture.surface(s_), 0.5).index:.6g}")
    r = solve(Mixture.surface(1 + 1e-12), 0.5)
    print("surface(1+1e-12) Phi 1/2: index", r.index, _r(r))
    r = solve(Mixture.surface(0.5), 1e-12)
    print("surface(0.5) Phi 1e-12: index", r.index, "loading_residual", r.loading_residual, _r(r))


def s5_percolation():
    x = np.array([1 - 1e-6, 1 - 1e-15, np.nextafter(1, 0)])
    t = -np.log((1 - x) * (1 + x))
    for p in (5, 50, 700):
        r = solve(Mixture.percolation(p), 0.5, x=x)
        print(f"p={p}: u {r.u_alpha} p t u {p*t*r.u_alpha}", _r(r))
    r = solve(Mixture.percolation(1e300), 0.5, x=[0.0, 0.5])
    print("p=1e300: u", r.u_alpha, _r(r))
    r = solve(Mixture.percolation(-100), 0.5)
    print("percolation(-100) Phi 0.5:", "index", r.index, _r(r))
    ps = [-700, -200, -100, -70, -50, -40, -37, -30, -20]
    Phis = [1e-6, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99]
    ds = sweep("percolation", p=ps, Phi=Phis, outputs=("index",), progress=False)
    print("status p x Phi", Phis)
    for p, row, idx in zip(ps, ds.status.values, ds["index"].values):
        print(f"  p={p}: {row.tolist()}  index {np.round(idx, 4).tolist()}")
    print("status comment starts:", ds.status.attrs["comment"][:120], "...")


def s6_stiffness():
    for s_ in (1e3, 1e6):
        for method in ("closed-form", "rk8pd", "rkf45", "rk4imp", "msbdf"):
            t0 = time.perf_counter()
            r = solve(Mixture.surface(s_), 0.5, x=[0, 0.5, 0.9, 1 - 1e-15], method=method)
            dt = time.perf_counter() - t0
            print(f"s={s_:g} {method}: nfev {r.nfev} {dt*1e3:.0f} ms index {r.index!r}", _r(r))


def s7_phi_near_1():
    for d in (1e-6, 1e-9, 1e-12):
        r = solve(Mixture.surface(10), 1 - d, x=[0.0])
        print(f"surface(10) Phi=1-{d:g}: loading_residual {r.loading_residual:.2g}", _r(r))
    for d in (1e-6, 1e-9, 1e-12):
        r = solve(Mixture.percolation(10), 1 - d, x=[0.0])
        print(f"percolation(10) Phi=1-{d:g}: loading_residual {r.loading_residual:.2g} "
              f"fraction of 1-Phi {r.loading_residual/d:.2g}", _r(r))
    r = solve(Mixture.percolation(10), 1e-12, x=[0.0])
    print("percolation(10) Phi=1e-12: loading_residual", r.loading_residual, _r(r))
    for fill in (1e-3, 0.3, 0.99, 0.999):
        a = solve(Mixture.surface(3), 1 - 1e-12, drum=Drum(fill), x=[0.0], method="closed-form")
        b = solve(Mixture.surface(3), 1 - 1e-12, drum=Drum(fill), x=[0.0], method="msbdf")
        print(f"surface(3) Phi 1-1e-12 fill {fill}: 1-u0 closed-form {1-a.u0:.6g} msbdf {1-b.u0:.6g}, "
              f"difference / (1-Phi) {abs(a.u0-b.u0)/1e-12:.2g}", a.status, b.status)
    r = solve(Mixture.size(1e-9), 1 - 4.1e-8, x=[0.0])
    print("size(1e-9) Phi=1-4.1e-8: phi_wall", repr(r.phi_wall), "u0", repr(r.u0), _r(r))
    a = solve(Mixture.size(0.3), 1e-9, drum=Drum(0.3), x=[0.0])
    b = solve(Mixture.size(-0.3), 1 - 1e-9, drum=Drum(0.3), x=[0.0])
    print("size(0.3) Phi 1e-9 vs size(-0.3) Phi 1-1e-9, fill 0.3: u0", repr(a.u0), "1-u0", repr(1 - b.u0),
          "difference / 1e-9", abs(a.u0 - (1 - b.u0)) / 1e-9, a.status, b.status)


def s8_fill():
    for fill in (1e-3, 0.5, 0.9, 0.99, 1 - 1e-3):
        g = Drum(fill).geometry()
        r = solve(Mixture.surface(10), 0.5, drum=Drum(fill), x=[0.0])
        print(f"fill {fill}: beta {g['beta']:.5f} cot {g['cot_beta']:.4f} area_bed {g['area_bed']:.5g} "
              f"dead/bed {g['area_dead']/g['area_bed']:.3f} u0 {r.u0:.5f} index {r.index:.4f}", _r(r))


def s9_tolerance():
    for name, m in (("surface(10)", Mixture.surface(10)), ("percolation(5)", Mixture.percolation(5))):
        for rtol in (1e-13, 1e-15):
            for fill in (0.3, 0.5):
                r = solve(m, 0.3, drum=Drum(fill), x=[0.0], rtol=rtol)
                print(f"{name} rtol {rtol:g} fill {fill}:", _r(r))
    for bad in (0.0, 1.0):
        try:
            solve(Mixture.surface(10), 0.3, rtol=bad)
        except ValueError as e:
            print(f"rtol={bad}: ValueError {e}")
    try:
        solve(Mixture.surface(10), 0.3, x=[1.0])
    except ValueError as e:
        print("x=1: ValueError", e)


def s10_running_time():
    t0 = time.perf_counter()
    r = solve(Mixture.percolation(-700), 1e-300, drum=Drum(0.9), x=[0.0], method="rk4imp", rtol=1e-12)
    print(f"percolation(-700) Phi 1e-300 fill 0.9 rk4imp rtol 1e-12: {time.perf_counter()-t0:.1f} s nfev {r.nfev}", _r(r))
    t0 = time.perf_counter()
    r = solve(Mixture.percolation(-700), 1e-300, drum=Drum(0.9), x=[0.0], rtol=1e-12)
    print(f"  same with auto ({r.method}): {time.perf_counter()-t0:.1f} s nfev {r.nfev}", _r(r))


def s10b_running_time_slow():
    t0 = time.perf_counter()
    r = solve(Mixture.percolation(-700), 1e-300, drum=Drum(1 - 2 ** -53), x=[0.0], method="rk4imp", rtol=1e-12)
    print(f"same at fill 1-2^-53: {time.perf_counter()-t0:.1f} s nfev {r.nfev}", _r(r))


def s11_bad_input():
    for label, call in (("surface(nan)", lambda: Mixture.surface(float("nan"))),
                        ("Flow(1, 0.3, 0.5)", lambda: Flow(1, 0.3, 0.5)),
                        ("method", lambda: solve(Mixture.identical(), 0.5, method="euler")),
                        ("Phi=1.5", lambda: solve(Mixture.identical(), 1.5)),
                        ("x='a'", lambda: solve(Mixture.identical(), 0.5, x=["a"])),
                        ("sweep repeated axis", lambda: sweep("surface", s=[1, 2, 2], Phi=0.5, progress=False)),
                        ("sweep unsorted axis", lambda: sweep("surface", s=[1, 3, 2], Phi=0.5, progress=False)),
                        ("sweep 1e12 points", lambda: sweep("surface", s=np.linspace(1, 2, 10**6),
                                                            Phi=np.linspace(0.1, 0.9, 10**6), progress=False))):
        try:
            call()
            print(label, ": no error")
        except ValueError as e:
            print(label, ": ValueError", e)
    cols = {k: np.ones(2) for k in ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "a")}
    cols.update(p=np.zeros(2), Phi=np.array([0.5, 1.5]), fill=np.full(2, 0.5))
    r = _core.solve_batch(cols, ["index"])
    print("solve_batch with one bad point: status", r["status"], "index", r["index"])
    code = "import drumseg._core as c, numpy as np; c.solve_batch({'Phi': np.array([np.nan])}, ['index'])"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    print("child with missing columns: rc", p.returncode, "last line:", p.stderr.strip().splitlines()[-1:])


SECTIONS = {"status": status_table, "1": s1_validity_band, "2": s2_erosion_pole, "3": s3_deposition_half,
            "4": s4_surface_s_near_1, "5": s5_percolation, "6": s6_stiffness, "7": s7_phi_near_1, "8": s8_fill,
            "9": s9_tolerance, "10": s10_running_time, "10b": s10b_running_time_slow, "11": s11_bad_input}


def main(argv):
    names = argv or [k for k in SECTIONS if k != "10b"]
    print("drumseg", drumseg.__version__)
    for k in names:
        print(f"\n## {k}")
        SECTIONS[k]()


if __name__ == "__main__":
    main(sys.argv[1:])
