"""Largest errors of drumseg against independent references (mpmath pred8, scipy DOP853,
quadrature of the loading condition, the first-order size solution, the y-quadrature of the
percolation map, the general closure of drumseg.references, mpmath pred4, every stepper against pred8).
Run: python3 bench/measure_errors.py (about 5 s)."""
import numpy as np, mpmath as mp, drumseg
from scipy.integrate import solve_ivp, quad
from drumseg.references.closure import GeneralClosure
from drumseg.references.geometry import fill_geometry
from drumseg.references.percolation import perc_reference
from drumseg.references.pred8 import mp_surface_u, np_pred8_u_t
mp.mp.dps = 40
rng = np.random.default_rng(1)
# 1. surface vs pred8 in mpmath
worst = 0.0
for _ in range(60):
    s = float(10 ** rng.uniform(-1.3, 1.7)); Phi = float(rng.uniform(0.02, 0.98))
    x = np.array([rng.uniform(-1, 1), 1 - 1e-12, -1 + 1e-12, rng.uniform(0, 1)])
    sol = drumseg.solve(drumseg.Mixture.surface(s), Phi, x=x)
    for xi, ui in zip(x, sol.u_alpha):
        worst = max(worst, abs(float(mp_surface_u(s, Phi, xi)[0]) - ui))
print("surface u vs mpmath pred8, max abs error:", worst)
# 2. percolation vs scipy DOP853
worst = 0.0
for p in (0.5, 2.0, 10.0):
    for Phi in (0.2, 0.5, 0.8):
        x = np.array([0.1, 0.5, 0.9, 0.999]); t = -np.log1p(-x * x)
        ph = lambda u: u * np.exp(p * u) / (u * np.exp(p * u) + 1 - u)
        ref = solve_ivp(lambda _, u: [u[0] - ph(u[0])], (0, t[-1]), [Phi], t_eval=t, rtol=1e-13, atol=1e-15, method="DOP853").y[0]
        sol = drumseg.solve(drumseg.Mixture.percolation(p), Phi, x=x)
        worst = max(worst, np.max(np.abs(sol.u_alpha - ref)))
print("percolation u vs scipy DOP853 (rtol 1e-13), max abs error at rtol 1e-8:", worst)
# 3. fill: loading condition via mpmath-independent scipy quad of the closed form at returned u0
worst = 0.0
for f in (0.05, 0.3, 0.7, 0.95):
    sol = drumseg.solve(drumseg.Mixture.surface(3.0), 0.4, drum=drumseg.Drum(f), rtol=1e-10)
    c = fill_geometry(f)[1]  # cot(beta)
    u0 = sol.u0; s = 3.0
    def phi_x(x):
        u = np_pred8_u_t(s, u0, -np.log1p(-x * x)); return s * u / (1 + (s - 1) * u)
    w = lambda x: x * np.arctan2(x, c)
    num = quad(lambda x: phi_x(x) * w(x), 0, 1, epsabs=1e-14, epsrel=1e-13, limit=200)[0]
    den = quad(w, 0, 1, epsabs=1e-14, epsrel=1e-13)[0]
    worst = max(worst, abs(num / den - 0.4))
print("loading condition at f in {0.05,0.3,0.7,0.95} (surface s=3, Phi=0.4, rtol 1e-10), max |mean - Phi|:", worst)
# 4. size: theta^2 convergence
def first_order(theta, Phi, x):
    t = -np.log1p(-x * x)
    def rhs(tt, up):
        xx = np.sqrt(-np.expm1(-tt)); q = 2 * xx / (1 - xx * xx); K0 = (1 - q) / (1 + q)
        return [K0 * Phi * (1 - Phi)]
    return Phi + theta * solve_ivp(rhs, (0, t[-1]), [0.0], t_eval=t, rtol=1e-13, atol=1e-15).y[0]
x = np.linspace(0.05, 0.9, 10); errs = []
for th in (0.02, 0.01, 0.005):
    sol = drumseg.solve(drumseg.Mixture.size(th), 0.3, x=x, rtol=1e-12)
    errs.append(np.max(np.abs(sol.u_alpha - first_order(th, 0.3, x))))
print("size: error vs first order at theta = 0.02, 0.01, 0.005:", errs, "ratios", errs[0] / errs[1], errs[1] / errs[2])
# 5. the map path for percolation (the variance table of sweep()) vs the SciPy y-quadrature
P = [0.05, 0.3, 2.0, 10.0, 50.0, 300.0, 700.0]
F = [0.002, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.98, 0.999]
ds = drumseg.sweep("percolation", p=P, Phi=F, outputs=("index", "nfev"), rtol=1e-8, progress=False)
worst, served = 0.0, 0
for i, p in enumerate(P):
    for j, Phi in enumerate(F):
        ref = perc_reference(p, Phi, [])[1]
        worst = max(worst, abs(float(ds.index.values[i, j]) - ref) / ref)
        served += int(ds.nfev.values[i, j] < 200)
print(f"percolation map (variance table, rtol 1e-8) vs y-quadrature: max relative index error {worst:.2e}, "
      f"{served} of {len(P) * len(F)} points served by the table")
# 6. general closure: residuals of (B) final3 and (A) final4 at the returned profile
#    (drumseg.references' GeneralClosure: a bracketed brentq root of E, no root selection), scaled by their terms
worst = 0.0
for kw in (dict(gamma_a=((1.2, 0.7), (0.9, 1.5)), gamma_c=(1.3, 0.8), p=0.5, a=1.7),
           dict(gamma_a=((0.8, 1.3), (1.1, 0.6)), gamma_c=(0.9, 1.4), p=-1.0, a=0.8),
           dict(gamma_a=((1.0, 1.1), (0.9, 1.0)), gamma_c=(1.0, 1.0), p=0.0, a=1.0)):
    ref = GeneralClosure(kw["gamma_a"], kw["gamma_c"], kw["p"], kw["a"])
    for Phi in (0.35, 0.8):
        xs = drumseg.default_x(81)
        sol = drumseg.solve(drumseg.Mixture(**kw), Phi, x=xs, rtol=1e-11)
        q = 2 * xs / ((1 - xs) * (1 + xs))
        for u, phi, F, qq in zip(sol.u_alpha, sol.phi_alpha, sol.F, q):
            if np.isfinite(phi):
                worst = max(worst, *map(abs, ref.residuals(u, phi, F, qq)))
print("general closure: max scaled residual of final3/final4 at the returned profile:", worst)
# 7. velocity: pred4 (erratum 1) against mpmath, lam from 1e-12 to 1e3
worst = 0.0
for lam in (0.0, 1e-12, 1e-3, 1.0, 1e3):
    g, th, mu = 2.0, 0.6, 0.2
    xs = np.array([-1 + 1e-12, -0.5, 0.0, 0.7, 1 - 1e-12])
    sol = drumseg.solve(drumseg.Mixture.surface(3.0), 0.5, flow=drumseg.Flow(g, th, mu, lam), x=xs)
    C = g * (mp.sin(th) - mu * mp.cos(th))
    for x, v in zip(xs, sol.v):
        a = 2 * (1 + mp.mpf(x))
        ref = mp.sqrt(C * a) if lam == 0 else mp.sqrt(C / lam * -mp.expm1(-lam * a))
        worst = max(worst, abs(float(ref) - v) / float(ref))
print("velocity pred4 vs mpmath (lam 0 ... 1e3), max relative error:", worst)
# 8. every ODE stepper against pred8 (mpmath, as in 1.) at its own tolerance: worst error / rtol
s, Phi = 10.0, 0.3
xs = np.array([0.05, 0.3, 0.6, 0.9, 0.99, 0.9999, -0.6])
ref = np.array([float(mp_surface_u(s, Phi, xi)[0]) for xi in xs])
for method in ("rk8pd", "rkck", "rkf45", "rk4imp", "msbdf"):
    worst = max(np.max(np.abs(drumseg.solve(drumseg.Mixture.surface(s), Phi, x=xs, rtol=rt, method=method).u_alpha
                              - ref)) / rt for rt in (1e-6, 1e-8, 1e-10))
    print(f"stepper {method}: max |u - pred8| / rtol over rtol 1e-6, 1e-8, 1e-10 (s = 10, Phi = 0.3): {worst:.3g}")
