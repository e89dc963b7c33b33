"""Speed against accuracy: work-precision of drumseg's methods against the plain SciPy way.

``drumseg bench [--quick] [--json FILE]`` (or :func:`run`) measures, per scene, method and
requested ``rtol``:

* ``error``: the largest absolute error of the outputs a user asks for -- u_alpha at a set of
  x on both halves of the surface, the segregation ``index`` and, for fill != 1/2, ``u0`` --
  against an **independent reference** that shares no code with the path being measured:

  - surface scene: pred8 (MODEL.md section 5) solved in mpmath at 30 digits, the index by
    ``mpmath.quad`` (in y = logit(u), where pred8 gives t explicitly), u0 by ``mpmath.findroot``
    on the loading condition for fill != 1/2;
  - every other scene: ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-13) on
    du/dt = u - phi(u, x(t)) with this module's own implementation of the closure of MODEL.md
    section 2, the index by ``scipy.integrate.quad`` over the dense output, u0 by ``brentq``.

* ``seconds_per_point``: median over repeats of ``drumseg._core.solve_batch`` on a batch of
  identical points (outputs u0, index, nfev; one worker thread), divided by the batch size --
  no Python overhead per point.
* ``baseline_seconds_per_point``: the plain SciPy way (:func:`scipy_baseline_solve`, what a
  user without drumseg would write: ``solve_ivp`` on pred7 in x, ``quad`` for the index,
  ``brentq`` for the fill shooting) timed in the same run at the same rtol, so ratios are
  measured side by side on the same (shared, noisy) machine.
* ``nfev``: right-hand-side evaluations per point (for the closed form: Newton iterations plus
  quadrature nodes, as counted by the core).

Records of the baseline itself carry ``method = "scipy-RK45"`` etc.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import os
import statistics
import sys
import time
import warnings
from dataclasses import dataclass
from typing import Dict, Iterable, List, Optional, Sequence

import numpy as np

from . import _core
from .scenes import Mixture

__all__ = [
    "Scene", "SCENES", "STIFF_SCENES", "METHODS", "RTOLS_FULL", "RTOLS_QUICK",
    "Coefficients", "reference", "drumseg_errors", "scipy_baseline_solve",
    "time_drumseg", "time_baseline", "run", "summarize", "auto_choice", "stiffness",
    "plot_work_precision", "format_table", "add_parser", "main", "wall_fixed_point", "auto_table",
    "recommend_from_info", "LAM_SWITCH", "markdown_report",
]

METHODS = ("closed-form", "rk8pd", "rkck", "rkf45", "rk4imp", "msbdf")
RTOLS_FULL = tuple(10.0 ** -k for k in range(4, 13))
RTOLS_QUICK = (1e-4, 1e-6, 1e-8, 1e-10, 1e-12)
BASELINES_FULL = ("RK45", "DOP853", "LSODA")
BASELINES_QUICK = ("RK45", "DOP853", "LSODA")
TARGET_ERROR = 1e-8

# Profile points: both halves. The erosion half of asymmetric scenes loses its closure root
# near x = -(sqrt(2) - 1) (MODEL.md section 2, validity band), so there only |x| <= 0.35.
X_DEP = (0.05, 0.2, 0.4, 0.6, 0.8, 0.9, 0.97, 0.99, 0.999, 0.99999)
X_ERO_ASYM = (-0.05, -0.1, -0.2, -0.3, -0.35)


# ============================================================================ scenes
@dataclass(frozen=True)
class Coefficients:
    """The e16 coefficients of one mixture, read off a :class:`drumseg.Mixture`."""

    g_aa: float
    g_ab: float
    g_ba: float
    g_bb: float
    c_a: float
    c_b: float
    p: float = 0.0
    a: float = 1.0

    @classmethod
    def of(cls, m: Mixture) -> "Coefficients":
        (g_aa, g_ab), (g_ba, g_bb) = m.gamma_a
        return cls(g_aa, g_ab, g_ba, g_bb, m.gamma_c[0], m.gamma_c[1], m.p, m.a)

    @property
    def equal_amplification(self) -> bool:
        return self.g_aa == self.g_ba and self.g_ab == self.g_bb

    @property
    def surface(self) -> bool:
        return self.equal_amplification and self.p == 0.0


@dataclass(frozen=True)
class Scene:
    name: str
    mixture: Mixture
    Phi: float = 0.3
    fill: float = 0.5
    label: str = ""
    stiff: bool = False             # a stiff extreme (for the auto rule)
    methods: tuple = METHODS        # the drumseg methods worth measuring here
    baselines: Optional[tuple] = None   # override of the baseline variants

    @property
    def coefficients(self) -> Coefficients:
        return Coefficients.of(self.mixture)

    @property
    def closed_form(self) -> bool:
        return self.coefficients.surface

    @property
    def symmetric(self) -> bool:
        return self.coefficients.equal_amplification

    def x_points(self) -> np.ndarray:
        ero = tuple(-x for x in X_DEP) if self.symmetric else X_ERO_ASYM
        return np.array(sorted(ero) + list(X_DEP))

    def columns(self, n: int) -> Dict[str, np.ndarray]:
        c = self.coefficients
        vals = dict(g_aa=c.g_aa, g_ab=c.g_ab, g_ba=c.g_ba, g_bb=c.g_bb, c_a=c.c_a, c_b=c.c_b, p=c.p, a=c.a,
                    Phi=self.Phi, fill=self.fill)
        return {k: np.full(n, float(v)) for k, v in vals.items()}


_ODE = ("rk8pd", "rkck", "rkf45", "rk4imp", "msbdf")
SCENES: Dict[str, Scene] = {s.name: s for s in [
    Scene("surface", Mixture.surface(10), label="surface s=10, Phi=0.3"),
    Scene("percolation", Mixture.percolation(2), label="percolation p=2, Phi=0.3"),
    Scene("size", Mixture.size(0.1), label="size theta=0.1, Phi=0.3"),
    Scene("general", Mixture(gamma_a=((1, 1.3), (0.8, 1.1)), gamma_c=(1.5, 1), p=0.5),
          label="general g=((1,1.3),(0.8,1.1)), c=(1.5,1), p=0.5, Phi=0.3"),
    Scene("surface-fill0.15", Mixture.surface(10), fill=0.15, label="surface s=10, Phi=0.3, fill 0.15"),
    Scene("percolation-fill0.15", Mixture.percolation(2), fill=0.15, label="percolation p=2, Phi=0.3, fill 0.15"),
]}
# Stiff extremes, for the rule of method="auto" (ODE steppers only; explicit ones that cannot
# finish within the core's step limit are recorded as failures).
STIFF_SCENES: Dict[str, Scene] = {s.name: s for s in [
    Scene("surface-s1e3-ode", Mixture.surface(1e3), label="surface s=1e3 via ODE", stiff=True, methods=_ODE),
    Scene("surface-s1e6-ode", Mixture.surface(1e6), label="surface s=1e6 via ODE", stiff=True,
          methods=("rk4imp", "msbdf", "rk8pd")),
    Scene("surface-s100-ode", Mixture.surface(100), label="surface s=100 via ODE", stiff=True, methods=_ODE),
    Scene("percolation-p50", Mixture.percolation(50), label="percolation p=50", stiff=True, methods=_ODE),
    Scene("percolation-p700", Mixture.percolation(700), label="percolation p=700", stiff=True, methods=_ODE),
    # A stable interior fixed point u* of u = phi(u) (c_a e^{p u*} = c_b) with relaxation rate
    # lam = p u*(1-u*): the trajectory sits on it up to the wall, so an explicit stepper pays
    # ~lam T steps. Stress tests of the stiffness switch (capture ratios e^35 ... e^700 are
    # not physical; they isolate the mechanism).
    Scene("interior-lam33", Mixture(gamma_c=(1.0, math.exp(35.0)), p=700), stiff=True, methods=_ODE,
          label="interior fixed point u*=0.05, lam=33 (p=700, c_b=e^35)"),
    Scene("interior-lam60", Mixture(gamma_c=(1.0, math.exp(66.0)), p=700), stiff=True, methods=_ODE,
          label="interior fixed point u*=0.094, lam=60 (p=700, c_b=e^66)"),
    Scene("interior-lam112", Mixture(gamma_c=(1.0, math.exp(140.0)), p=700), stiff=True, methods=_ODE,
          label="interior fixed point u*=0.2, lam=112 (p=700, c_b=e^140)"),
    Scene("interior-lam455", Mixture(gamma_c=(1.0, math.exp(700.0)), p=2000), stiff=True, methods=_ODE,
          label="interior fixed point u*=0.35, lam=455 (p=2000, c_b=e^700)"),
]}
ALL_SCENES: Dict[str, Scene] = {**SCENES, **STIFF_SCENES}


# ============================================================ geometry (own, float64)
@functools.lru_cache(maxsize=None)
def _geometry(fill: float):
    """beta, cot(beta), bed area and circulating area (units L^2) of fill f (MODEL.md 4)."""
    from scipy.optimize import brentq

    if fill == 0.5:
        return math.pi / 2, 0.0, math.pi / 2, math.pi / 2
    beta = brentq(lambda b: b - math.sin(b) * math.cos(b) - math.pi * fill, 0.0, math.pi, xtol=1e-16, rtol=8.9e-16)
    s = math.sin(beta)
    cb = math.cos(beta) / s
    bed = math.pi * fill / (s * s)
    dead = math.pi * cb * cb if fill > 0.5 else 0.0
    return beta, cb, bed, bed - dead


# ================================================== reference closure (own, float64)
def _ref_phi(c: Coefficients, u: float, q: float) -> float:
    """phi_alpha(u, q) from (A) and (B) of MODEL.md section 2; NaN where no root in [0, 1].

    Capture terms are scaled by e^{-max(pu, 0)} so that p ~ 700 stays finite. In the general
    case, (A) times (aQ + q) is E(phi) = D X phi(1-phi) - (Y + a D phi)(gam - P phi) with
    X = aP - q, Y = a S_b + q, D = S_a - S_b: the root continuous from x = 0 is
    (-A1 + sqrt(disc)) / (2 A2), written without cancellation, then polished by Newton on E.
    """
    u = min(1.0, max(0.0, u))
    pu = c.p * u
    if pu > 0:
        sig = math.exp(-pu)
        gam = c.c_a * u
    else:
        sig = 1.0
        gam = c.c_a * math.exp(pu) * u
    bet = c.c_b * (1.0 - u) * sig
    P = gam + bet
    if c.equal_amplification:
        return gam / P
    Sa = c.g_aa * u + c.g_ab * (1.0 - u)
    Sb = c.g_ba * u + c.g_bb * (1.0 - u)
    D = Sa - Sb
    X = c.a * P - q * sig
    Y = c.a * Sb + q
    A2 = D * q * sig
    A1 = D * X + Y * P - c.a * D * gam
    A0 = -Y * gam
    disc = A1 * A1 - 4.0 * A2 * A0
    if disc < 0:
        return math.nan
    sq = math.sqrt(disc)
    if A1 >= 0:
        phi = -2.0 * A0 / (A1 + sq) if A1 + sq > 0 else 0.0
    else:
        phi = (-A1 + sq) / (2.0 * A2)
    for _ in range(2):  # Newton polish on E (quadratic convergence from a near root)
        E = (A2 * phi + A1) * phi + A0
        dE = 2.0 * A2 * phi + A1
        if dE == 0:
            break
        phi -= E / dE
    if not (0.0 <= phi <= 1.0):
        return math.nan
    return phi


def _q_of_t(t: float, side: int) -> float:
    return side * 2.0 * math.sqrt(-math.expm1(-t)) * math.exp(t)


T_END = 40.0  # past this, e^{-t} < 5e-18: nothing adds to the bed integrals


# ======================================================== reference: surface (mpmath)
def _mp_surface(s: float, Phi: float, fill: float, xs: Sequence[float], dps: int = 30):
    """pred8 at high precision: u_alpha at xs, index and u0 (shooting for fill != 1/2)."""
    import mpmath as mp

    with mp.workdps(dps):
        s_ = mp.mpf(s)
        Phi_ = mp.mpf(Phi)

        def softplus(y):
            return mp.log1p(mp.exp(y)) if y < 0 else y + mp.log1p(mp.exp(-y))

        def G(y):  # ln u - s ln(1-u) in y = logit(u)
            return y + (s_ - 1) * softplus(y)

        def y_of_t(y0, t):
            """Solve G(y) = G(y0) - (s-1) t: G increasing, G' in [min(1,s), max(1,s)]."""
            T = G(y0) - (s_ - 1) * t
            y = T if T < 0 else T / s_
            for _ in range(200):
                g = G(y) - T
                dg = 1 + (s_ - 1) / (1 + mp.exp(-y))
                step = g / dg
                y -= step
                if abs(step) <= mp.mpf(10) ** (-dps + 4) * (1 + abs(y)):
                    return y
            raise RuntimeError("mpmath pred8 reference did not converge")

        if fill == 0.5:
            cb = mp.mpf(0)
            W = lambda x: mp.pi / 2  # noqa: E731
            bed = circ = mp.pi / 2
        else:
            f = mp.mpf(fill)
            beta = mp.findroot(lambda b: b - mp.sin(b) * mp.cos(b) - mp.pi * f, mp.mpf(_geometry(fill)[0]))
            cb = mp.cos(beta) / mp.sin(beta)
            W = lambda x: mp.atan2(x, cb)  # noqa: E731
            bed = mp.pi * f / mp.sin(beta) ** 2
            circ = bed - (mp.pi * cb**2 if fill > 0.5 else 0)

        ln_s = mp.log(s_)
        sm1 = s_ - 1

        def bed_integral(y0, h):
            """int_0^inf h(phi) W(x) e^{-t} dt/2 in y: t(y) = (G(y0) - G(y))/(s-1) explicit,
            |dt/dy| = G'(y)/|s-1|; split at y(t_k) so that every piece is smooth and short."""
            if s_ == 1:
                return h(Phi_) * mp.quad(lambda t: W(mp.sqrt(-mp.expm1(-t))) * mp.exp(-t) / 2, [0, mp.inf])
            tk = [0, 0.05, 0.2, 0.5, 1, 2, 4, 8, 16, 32, 64]
            ys = [y0] + [y_of_t(y0, mp.mpf(t)) for t in tk[1:]]
            G0 = G(y0)

            def integrand(y):
                E = mp.exp(y)
                u = E / (1 + E)
                sp = mp.log1p(E) if y < 0 else y + mp.log1p(1 / E)   # softplus(y)
                t = (G0 - y - sm1 * sp) / sm1
                if t < 0:
                    t = mp.mpf(0)
                phi = s_ * E / (1 + s_ * E)          # s u / (1 + (s-1) u)
                dtdy = (1 + sm1 * u) / abs(sm1)
                e_t = mp.exp(-t)
                w = half_W if half_W is not None else W(mp.sqrt(1 - e_t))
                return h(phi) * w * e_t / 2 * dtdy

            total = mp.mpf(0)
            for a, b in zip(ys[:-1], ys[1:]):
                total += mp.quad(integrand, [b, a] if b < a else [a, b])
            return total

        half_W = mp.pi / 2 if fill == 0.5 else None

        def logit(u):
            return mp.log(u) - mp.log1p(-u)

        if fill == 0.5:
            y0 = logit(Phi_)
        else:
            target = Phi_ * circ / 2
            excess = lambda y0: bed_integral(y0, lambda phi: phi) - target  # noqa: E731
            # the loading grows with u0; secant from two starts around logit(Phi), checked below
            y0 = mp.findroot(excess, (logit(Phi_), logit(Phi_) + mp.mpf("0.1")), solver="secant",
                             tol=mp.mpf(10) ** (-dps + 3), maxsteps=30, verify=False)
            if not abs(excess(y0)) < mp.mpf(10) ** (-dps + 8):
                raise RuntimeError("mpmath loading shooting did not converge")
        M2 = bed_integral(y0, lambda phi: (phi - Phi_) ** 2)
        index = mp.sqrt(2 * M2 / bed / (Phi_ * (1 - Phi_)))
        us = []
        for x in xs:
            xm = mp.mpf(float(abs(x)))
            t = -mp.log((1 - xm) * (1 + xm))
            us.append(float(1 / (1 + mp.exp(-y_of_t(y0, t)))))
        return {"u0": float(1 / (1 + mp.exp(-y0))), "index": float(index), "u": np.array(us),
                "kind": f"mpmath pred8, {dps} digits, mpmath.quad"}


# ====================================================== reference: ODE in t (scipy)
def _ref_half(c: Coefficients, u0: float, side: int, t_end: float, method: str, rtol: float):
    from scipy.integrate import solve_ivp

    def rhs(t, y):
        q = 0.0 if c.equal_amplification else _q_of_t(t, side)
        return [y[0] - _ref_phi(c, y[0], q)]

    kw = {}
    if method in ("Radau", "BDF"):
        def jac(t, y, h=1e-7):
            q = 0.0 if c.equal_amplification else _q_of_t(t, side)
            u = y[0]
            lo, hi = max(0.0, u - h), min(1.0, u + h)
            return [[1.0 - (_ref_phi(c, hi, q) - _ref_phi(c, lo, q)) / (hi - lo)]]
        kw["jac"] = jac
    sol = solve_ivp(rhs, (0.0, t_end), [u0], method=method, rtol=rtol, atol=1e-17, dense_output=True, **kw)
    if not sol.success:
        raise RuntimeError(f"reference ODE failed: {sol.message}")
    return sol


def _ref_ode(c: Coefficients, Phi: float, fill: float, xs: Sequence[float], method: str = "DOP853",
             rtol: float = 1e-13):
    from scipy.integrate import quad
    from scipy.optimize import brentq

    _, cb, bed, circ = _geometry(fill)
    breaks = (0.0, 0.25, 1.0, 2.5, 5.0, 10.0, 20.0, T_END)

    def bed_integral(sol, h):
        def f(t):
            u = float(sol.sol(t)[0])
            phi = _ref_phi(c, u, 0.0 if c.equal_amplification else _q_of_t(t, +1))
            return h(phi) * math.atan2(math.sqrt(-math.expm1(-t)), cb) * math.exp(-t) / 2
        total = 0.0
        for a, b in zip(breaks[:-1], breaks[1:]):
            total += quad(f, a, b, epsabs=1e-17, epsrel=1e-13, limit=400)[0]
        return total

    nfev = 0
    if fill == 0.5:
        u0 = Phi
    else:
        target = Phi * circ / 2

        def excess(y0):
            nonlocal nfev
            sol = _ref_half(c, 1 / (1 + math.exp(-y0)), +1, T_END, method, rtol)
            nfev += sol.nfev
            return bed_integral(sol, lambda phi: phi) - target

        y_Phi = math.log(Phi / (1 - Phi))
        lo, hi = y_Phi - 1.0, y_Phi + 1.0
        while excess(lo) > 0:
            lo -= 2.0
        while excess(hi) < 0:
            hi += 2.0
        y0 = brentq(excess, lo, hi, xtol=1e-14, rtol=8.9e-16)
        u0 = 1 / (1 + math.exp(-y0))
    dep = _ref_half(c, u0, +1, T_END, method, rtol)
    nfev += dep.nfev
    index = math.sqrt(max(0.0, 2 * bed_integral(dep, lambda phi: (phi - Phi) ** 2) / bed / (Phi * (1 - Phi))))
    xs = np.asarray(xs, dtype=float)
    ts = -np.log((1 - np.abs(xs)) * (1 + np.abs(xs)))
    u = np.empty(len(xs))
    neg = xs < 0
    u[~neg] = dep.sol(ts[~neg])[0]
    if neg.any():
        if c.equal_amplification:
            u[neg] = dep.sol(ts[neg])[0]
        else:
            ero = _ref_half(c, u0, -1, float(ts[neg].max()) * 1.05, method, rtol)
            u[neg] = ero.sol(ts[neg])[0]
    return {"u0": u0, "index": index, "u": u, "kind": f"scipy {method} in t, rtol {rtol:g}, quad, brentq"}


_REF_CACHE: Dict[str, dict] = {}
REF_VERSION = 1  # bump when a reference computation changes: invalidates the disk cache


def _cache_path() -> str:
    return os.environ.get("DRUMSEG_BENCH_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "drumseg",
        "bench_references.json")


def _load_disk_cache() -> Dict[str, dict]:
    try:
        with open(_cache_path()) as fh:
            data = json.load(fh)
        return data if isinstance(data, dict) else {}
    except (OSError, ValueError):
        return {}


def _store_disk_cache(key: str, value: dict) -> None:
    path = _cache_path()
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        data = _load_disk_cache()
        data[key] = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in value.items()}
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "w") as fh:
            json.dump(data, fh)
        os.replace(tmp, path)
    except OSError:
        pass  # a read-only home only costs recomputation


def reference(scene: Scene, xs: Optional[Sequence[float]] = None, method: str = "DOP853", *,
              use_cache: bool = True, dps: int = 30) -> dict:
    """The independent reference of a scene: {"u0", "index", "u" (at xs), "kind", "seconds"}.

    The surface scene (any s and fill) uses mpmath's pred8 at ``dps`` digits; the others scipy
    in t (``method`` "DOP853" or "Radau" -- the second serves as a check of the first).
    Kept in memory, and on disk (``$DRUMSEG_BENCH_CACHE`` or ~/.cache/drumseg/) when
    ``use_cache``: references do not depend on the drumseg core, only on the scene.
    """
    xs = scene.x_points() if xs is None else np.asarray(xs, dtype=float)
    c = scene.coefficients
    kind = f"mp{dps}" if c.surface else method
    key = json.dumps([REF_VERSION, [c.g_aa, c.g_ab, c.g_ba, c.g_bb, c.c_a, c.c_b, c.p, c.a], scene.Phi,
                      scene.fill, [float(x).hex() for x in xs], kind])
    if key in _REF_CACHE:
        return _REF_CACHE[key]
    if use_cache:
        hit = _load_disk_cache().get(key)
        if hit is not None:
            hit["u"] = np.array(hit["u"], dtype=float)
            hit["cached"] = True
            _REF_CACHE[key] = hit
            return hit
    t0 = time.perf_counter()
    if c.surface:
        r = _mp_surface(c.c_a / c.c_b, scene.Phi, scene.fill, xs, dps=dps)
    else:
        r = _ref_ode(c, scene.Phi, scene.fill, xs, method=method)
    r["seconds"] = time.perf_counter() - t0
    r["cached"] = False
    _REF_CACHE[key] = r
    if use_cache:
        _store_disk_cache(key, r)
    return r


# ============================================== the plain SciPy baseline (pred7 in x)
def _baseline_closure(c: Coefficients):
    """phi(u, q) as a user would code it from the paper (own implementation, scalar math)."""
    g_aa, g_ab, g_ba, g_bb, c_a, c_b, p, a = c.g_aa, c.g_ab, c.g_ba, c.g_bb, c.c_a, c.c_b, c.p, c.a
    if c.equal_amplification:
        def phi(u, q):
            # phi = c_a m u / (c_a m u + c_b (1-u)), m = e^{pu}, divided by m
            return c_a * u / (c_a * u + c_b * (1.0 - u) * math.exp(-p * u))
        return phi

    def phi(u, q):
        m = math.exp(p * u)
        gam, bet = c_a * m * u, c_b * (1.0 - u)
        P = gam + bet
        Sa = g_aa * u + g_ab * (1.0 - u)
        Sb = g_ba * u + g_bb * (1.0 - u)
        D = Sa - Sb
        # (aP - q) phi (1-phi) D - (a Q + q)(gam (1-phi) - bet phi) = 0, Q = Sb + D phi
        A2 = D * q
        A1 = D * (a * P - q) + (a * Sb + q) * P - a * D * gam
        A0 = -(a * Sb + q) * gam
        r = math.sqrt(A1 * A1 - 4.0 * A2 * A0)
        return -2.0 * A0 / (A1 + r) if A1 >= 0 else (-A1 + r) / (2.0 * A2)
    return phi


def scipy_baseline_solve(coefficients: Coefficients, Phi: float, fill: float = 0.5, rtol: float = 1e-8,
                         method: str = "RK45", x: Optional[Sequence[float]] = None,
                         x_end: float = 1.0 - 1e-9, want_index: bool = True) -> dict:
    """The plain SciPy way: what a user without drumseg would write.

    pred7 in x, ``du/dx = (u - phi) 2x/(1 - x^2)``, by ``solve_ivp(method, rtol,
    atol = rtol min(Phi, 1-Phi), dense_output=True)`` from x = 0 out to ``x = x_end``
    (and to -x_end on the erosion half when profile points x < 0 of an asymmetric mixture
    are asked for); the index by ``scipy.integrate.quad`` of the dense output,
    ``index^2 = int_0^1 (phi - Phi)^2 2 W(x) x dx / (A_bed Phi (1-Phi))``; for fill != 1/2
    u0 by ``brentq`` on the loading condition ``int phi x W dx = Phi int x W dx`` (quad again).

    Returns {"u0", "index", "u" (at x, or None), "nfev" (ODE right-hand sides)}.
    """
    from scipy.integrate import quad, solve_ivp
    from scipy.optimize import brentq

    c = coefficients
    phi = _baseline_closure(c)
    atol = rtol * min(Phi, 1.0 - Phi)
    qeps = dict(epsabs=1e-3 * atol, epsrel=rtol, limit=200)
    if fill == 0.5:
        cb, bed, circ = 0.0, math.pi / 2, math.pi / 2
    else:
        beta = brentq(lambda b: b - math.sin(b) * math.cos(b) - math.pi * fill, 0.0, math.pi, xtol=1e-15)
        cb = math.cos(beta) / math.sin(beta)
        bed = (beta - math.sin(beta) * math.cos(beta)) / math.sin(beta) ** 2
        circ = bed - (math.pi * cb * cb if fill > 0.5 else 0.0)
    nfev = 0

    def rhs(xx, y):
        q = 2.0 * xx / ((1.0 - abs(xx)) * (1.0 + abs(xx)))
        u = min(1.0, max(0.0, y[0]))
        return [(y[0] - phi(u, q)) * q]

    def half(u0, end):
        nonlocal nfev
        sol = solve_ivp(rhs, (0.0, end), [u0], method=method, rtol=rtol, atol=atol, dense_output=True)
        nfev += sol.nfev
        if not sol.success:
            raise RuntimeError(sol.message)
        return sol

    def phi_bed(sol, xx):
        u = min(1.0, max(0.0, float(sol.sol(xx)[0])))
        return phi(u, 2.0 * xx / ((1.0 - xx) * (1.0 + xx)))

    if fill == 0.5:
        u0 = Phi  # MODEL.md section 4: exact at half fill
    else:
        target = Phi * circ / 2  # = Phi int_0^1 x W(x) dx

        def loading(u0):
            sol = half(u0, x_end)
            m1 = quad(lambda xx: phi_bed(sol, xx) * xx * math.atan2(xx, cb), 0.0, x_end, **qeps)[0]
            return m1 + phi_bed(sol, x_end) * math.atan2(1.0, cb) * (1.0 - x_end * x_end) / 2 - target

        u0 = brentq(loading, 1e-6, 1.0 - 1e-6, xtol=1e-2 * atol, rtol=4 * np.finfo(float).eps)
    out = {"u0": u0, "index": math.nan, "u": None}
    dep = half(u0, x_end)
    if want_index:
        m2 = quad(lambda xx: (phi_bed(dep, xx) - Phi) ** 2 * 2 * xx * math.atan2(xx, cb), 0.0, x_end, **qeps)[0]
        # the sliver x_end < x < 1, with phi frozen at its value at x_end
        m2 += (phi_bed(dep, x_end) - Phi) ** 2 * math.atan2(1.0, cb) * (1.0 - x_end * x_end)
        out["index"] = math.sqrt(max(0.0, m2 / bed / (Phi * (1 - Phi))))
    if x is not None:
        x = np.asarray(x, dtype=float)
        u = np.empty(len(x))
        neg = x < 0
        u[~neg] = dep.sol(x[~neg])[0]
        if neg.any():
            if c.equal_amplification:
                u[neg] = dep.sol(-x[neg])[0]
            else:  # the erosion half, only as far as asked (the closure breaks near -0.414)
                ero = half(u0, float(x[neg].min()) * 1.02)
                u[neg] = ero.sol(x[neg])[0]
        out["u"] = u
    out["nfev"] = nfev
    return out


# ============================================================== errors and timings
def _max_error(values: dict, ref: dict, fill: float) -> float:
    """Largest absolute error over the profile, the index and (fill != 1/2) u0; inf when a
    requested value is missing (NaN) where the reference has one."""
    u = np.asarray(values["u"], dtype=float)
    parts = [np.abs(u - ref["u"]), [abs(values["index"] - ref["index"])]]
    if fill != 0.5:
        parts.append([abs(values["u0"] - ref["u0"])])
    err = np.concatenate([np.asarray(p, dtype=float) for p in parts])
    if np.isnan(err).any():
        return math.inf
    return float(err.max())


def drumseg_errors(scene: Scene, method: str, rtol: float, ref: Optional[dict] = None,
                   batch: Optional[dict] = None) -> dict:
    """Error of drumseg: the profile at the scene's x on both halves from ``drumseg.solve``,
    the index and u0 from ``solve`` and (when ``batch`` values of the timed solve_batch run
    are given) from the batch too -- the largest of them all."""
    from .solution import solve

    ref = reference(scene) if ref is None else ref
    try:
        sol = solve(scene.mixture, scene.Phi, _drum(scene.fill), x=scene.x_points(), rtol=rtol, method=method)
    except Exception as exc:  # noqa: BLE001 - report, do not abort the benchmark
        return {"error": math.inf, "success": False, "message": f"{type(exc).__name__}: {exc}"}
    vals = {"u": sol.u_alpha, "index": sol.index, "u0": sol.u0}
    err = _max_error(vals, ref, scene.fill) if sol.success else math.inf
    e_index, e_u0 = abs(sol.index - ref["index"]), abs(sol.u0 - ref["u0"])
    ok = bool(sol.success)
    message = sol.message
    if batch is not None:
        bi, bu = batch.get("index_batch"), batch.get("u0_batch")
        if batch["status"] < 0 or bi is None or not math.isfinite(bi):
            ok = False
            err = math.inf
            message = f"solve_batch: {_core.status_message(batch['status'])}"
        else:
            e_index = max(e_index, abs(bi - ref["index"]))
            if scene.fill != 0.5:
                e_u0 = max(e_u0, abs(bu - ref["u0"]))
            err = max(err, e_index, e_u0 if scene.fill != 0.5 else 0.0)
    with np.errstate(invalid="ignore"):
        d = np.abs(sol.u_alpha - ref["u"])
    return {"error": err, "success": ok, "message": message, "nfev_solve": int(sol.nfev),
            "error_index": e_index, "error_u0": e_u0,
            "error_profile": float(d.max()) if np.isfinite(d).all() else math.inf}


@functools.lru_cache(maxsize=None)
def _drum(fill):
    from .scenes import Drum
    return Drum(fill)


def time_drumseg(scene: Scene, method: str, rtol: float, target: float = 0.15, repeats: int = 3,
                 outputs: Sequence[str] = ("u0", "index", "nfev"), max_points: int = 20000) -> dict:
    """Seconds per point of ``_core.solve_batch`` (one worker thread, identical points; median
    of ``repeats`` batches sized to take about ``target`` seconds each) and nfev per point.
    A configuration whose 2-point probe already takes > 4 target (or fails) is not repeated."""
    outputs = list(outputs)
    n = 2
    t0 = time.perf_counter()
    r = _core.solve_batch(scene.columns(n), outputs, rtol=rtol, method=method, workers=1)
    probe = time.perf_counter() - t0
    status = int(r["status"][0])
    times = [probe / n]
    if probe < 4 * target and status >= 0:
        n = int(min(max_points, max(2, target / max(probe / 2, 1e-7))))
        cols = scene.columns(n)
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            r = _core.solve_batch(cols, outputs, rtol=rtol, method=method, workers=1)
            times.append((time.perf_counter() - t0) / n)
        status = int(r["status"].min())
    return {"seconds_per_point": statistics.median(times), "points": n, "repeats": len(times),
            "nfev": float(np.median(r["nfev"])), "status": status,
            "index_batch": float(r["index"][0]), "u0_batch": float(r["u0"][0])}


#: The map path of :func:`drumseg.sweep` for percolation-like scenes in a half-filled drum: one
#: ODE per mixture shared by the points of a map (the variance table, docs/methods.md). Timed on
#: a map column of MAP_PHI_POINTS values of Phi at the scene's mixture (its own Phi among them),
#: per point and one thread; its error is that of the index at the scene's Phi (the table serves
#: the profile-free outputs of a map: index, lacey, phi_core, phi_wall, u0).
MAP_METHOD = "map-table"
MAP_PHI_POINTS = 1000


def map_table_applies(scene: Scene) -> bool:
    c = scene.coefficients
    return scene.fill == 0.5 and c.equal_amplification and 0.0 < c.p <= 700.0


def time_map_table(scene: Scene, rtol: float, ref: dict, repeats: int = 3) -> dict:
    """Seconds per point of a map column through the variance table, and the index error."""
    Phi = np.unique(np.append(np.linspace(0.01, 0.99, MAP_PHI_POINTS - 1), scene.Phi))
    k = int(np.searchsorted(Phi, scene.Phi))
    cols = scene.columns(Phi.size)
    cols["Phi"] = Phi
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = _core.solve_batch(cols, ["index", "nfev"], rtol=rtol, method="auto", workers=1, variance_tables=True)
        times.append((time.perf_counter() - t0) / Phi.size)
    status, index = int(r["status"][k]), float(r["index"][k])
    ok = status >= 0 and math.isfinite(index)
    return {"seconds_per_point": statistics.median(times), "points": int(Phi.size), "repeats": repeats,
            # the points' own evaluations (the table's shared ones are in the time, not here)
            "nfev": float(np.median(r["nfev"])), "success": ok,
            "message": "success" if ok else _core.status_message(status),
            "error": abs(index - ref["index"]) if ok else math.inf, "error_index": abs(index - ref["index"])}


def time_baseline(scene: Scene, rtol: float, method: str = "RK45", budget: float = 0.5, repeats: int = 3) -> dict:
    """Seconds per point of :func:`scipy_baseline_solve` for the timed outputs (u0, index):
    median of up to ``repeats`` runs, fewer when they exceed ``budget`` seconds together."""
    c = scene.coefficients
    times = []
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                out = scipy_baseline_solve(c, scene.Phi, scene.fill, rtol=rtol, method=method)
        except Exception as exc:  # noqa: BLE001
            return {"seconds_per_point": time.perf_counter() - t0, "repeats": 1, "nfev": None,
                    "failed": f"{type(exc).__name__}: {exc}"}
        times.append(time.perf_counter() - t0)
        if sum(times) > budget:
            break
    return {"seconds_per_point": statistics.median(times), "repeats": len(times), "nfev": out["nfev"]}


_WARM = []


def _warm_up() -> None:
    """First calls pay for lazy imports and caches: do them before any timing."""
    if not _WARM:
        sc = SCENES["general"]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for m in ("RK45", "DOP853", "LSODA"):
                scipy_baseline_solve(sc.coefficients, sc.Phi, 0.5, rtol=1e-4, method=m)
        _core.solve_batch(sc.columns(4), ["u0", "index", "nfev"], rtol=1e-4, method="rk8pd", workers=1)
        _WARM.append(True)


def baseline_errors(scene: Scene, rtol: float, method: str = "RK45", ref: Optional[dict] = None) -> dict:
    ref = reference(scene) if ref is None else ref
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = scipy_baseline_solve(scene.coefficients, scene.Phi, scene.fill, rtol=rtol, method=method,
                                       x=scene.x_points())
    except Exception as exc:  # noqa: BLE001
        return {"error": math.inf, "success": False, "message": f"{type(exc).__name__}: {exc}"}
    return {"error": _max_error(out, ref, scene.fill), "success": True, "message": "",
            "index": out["index"], "u0": out["u0"]}


# ====================================================================== stiffness
def stiffness(c: Coefficients) -> float:
    """kappa = max |1 - dphi/du| over compositions at x = 0 and at q = 1e6, on the grid the
    core's choose_method samples (u = k/32 and u = 10^(-k/6), 1 - 10^(-k/6), k = 1..48),
    here by central differences of this module's closure."""
    us = [k / 32 for k in range(33)]
    for k in range(1, 49):
        d = 10.0 ** (-k / 6)
        us += [d, 1.0 - d]
    worst = 0.0
    for u in us:
        h = 1e-6 * max(min(u, 1.0 - u), 1e-300) if 0 < u < 1 else 1e-9
        for q in (0.0, 1e6):
            lo, hi = max(0.0, u - h), min(1.0, u + h)
            d = (_ref_phi(c, hi, q) - _ref_phi(c, lo, q)) / (hi - lo)
            if math.isfinite(d):
                worst = max(worst, abs(1.0 - d))
    return worst


def wall_fixed_point(c: Coefficients, u0: float) -> tuple:
    """(u_inf, lam): the fixed point of du/dt = u - phi(u, q = inf) that u(t) reaches from u0
    on the deposition half, and the relaxation rate lam = |1 - dphi/du| there (0 or 1 when
    no interior fixed point lies in the direction of the drift)."""
    Q = 1e12  # the wall: q -> inf (the general closure's limit)

    def g(u):
        return u - _ref_phi(c, u, Q)

    g0 = g(u0)
    end = 0.0 if g0 < 0 else 1.0
    n = 4096
    prev_u, prev_g = u0, g0
    for k in range(1, n + 1):
        u = u0 + (end - u0) * k / n
        gu = g(u)
        if k < n and math.isfinite(gu) and (gu == 0 or (gu > 0) != (prev_g > 0)):
            from scipy.optimize import brentq
            us = brentq(g, min(prev_u, u), max(prev_u, u), xtol=1e-15)
            h = 1e-7 * max(min(us, 1 - us), 1e-12)
            lam = abs(1.0 - (_ref_phi(c, us + h, Q) - _ref_phi(c, us - h, Q)) / (2 * h))
            return us, lam
        prev_u, prev_g = u, gu
    h = 1e-9
    uu = min(max(end, h), 1 - h)
    return end, abs(1.0 - (_ref_phi(c, min(uu + h, 1.0), Q) - _ref_phi(c, max(uu - h, 0.0), Q)) / (2 * h))


# ============================================================================ run
def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _baselines_for(scene: Scene, rtol: float, quick: bool, requested: Optional[Sequence[str]]) -> List[str]:
    if requested is not None:
        return list(requested)
    if scene.baselines:
        return list(scene.baselines)
    if scene.stiff:
        return ["LSODA"]  # explicit solve_ivp on a stiff case is what nobody should wait for
    out = list(BASELINES_QUICK if quick else BASELINES_FULL)
    if quick and scene.fill != 0.5 and rtol < 1e-10:
        out = [m for m in out if m == "LSODA"]  # shooting with RK45/DOP853 at 1e-12: seconds a point
    return out


def _methods_for(scene: Scene, quick: bool, requested: Optional[Sequence[str]]) -> List[str]:
    ms = [m for m in (requested or scene.methods) if m != "closed-form" or scene.closed_form]
    if quick and requested is None and scene.stiff:
        ms = [m for m in ms if m != "rk4imp"]  # up to 1e7 right-hand sides: seconds a point
    return ms


def run(quick: bool = True, json_path: Optional[str] = None, *, _scenes: Optional[Iterable[str]] = None,
        _rtols: Optional[Sequence[float]] = None, _methods: Optional[Sequence[str]] = None,
        _baselines: Optional[Sequence[str]] = None, _target: Optional[float] = None,
        _repeats: Optional[int] = None, _use_cache: bool = True, _log=None) -> List[dict]:
    """Measure every (scene, method, rtol); return the records (and write them as JSON).

    Each record: {scene, method, rtol, error, seconds_per_point, baseline_seconds_per_point,
    nfev} plus details (success, message, points, repeats, stiff, kappa, error_index,
    error_u0, error_profile). ``error`` is None when the method failed or returned NaN where
    the reference has a value. ``baseline_seconds_per_point`` is the plain SciPy way with
    solve_ivp's default RK45 (LSODA for the stiff extremes) at the same rtol in the same run;
    the baselines' own records have method "scipy-RK45", "scipy-DOP853", "scipy-LSODA".

    quick: rtol 1e-4, 1e-6, ..., 1e-12, three repeats of short batches, the stiff extremes
    at 1e-6 and 1e-8 only, mpmath references from the disk cache when present -- one to two
    minutes on two cores. Full: every decade 1e-4 ... 1e-12, longer batches, five repeats,
    the stiff extremes down to 1e-10, and a Radau cross-check of every scipy reference.

    The leading-underscore keywords shrink or steer a run (tests, experiments).
    """
    log = _log if _log is not None else (lambda msg: print(msg, file=sys.stderr, flush=True))
    rtols = list(_rtols if _rtols is not None else (RTOLS_QUICK if quick else RTOLS_FULL))
    names = list(_scenes) if _scenes is not None else list(SCENES) + list(STIFF_SCENES)
    target = _target if _target is not None else (0.05 if quick else 0.2)
    repeats = _repeats if _repeats is not None else (3 if quick else 5)
    records: List[dict] = []
    refs_meta = {}
    t_start = time.perf_counter()
    _warm_up()
    for name in names:
        scene = ALL_SCENES[name]
        ref = reference(scene, use_cache=_use_cache if quick else False, dps=20 if quick else 30)
        refs_meta[name] = {"kind": ref["kind"], "seconds": ref["seconds"], "cached": ref.get("cached", False),
                           "u0": ref["u0"], "index": ref["index"]}
        if not quick and not scene.closed_form:
            check = reference(scene, method="Radau", use_cache=False)
            refs_meta[name]["radau_check"] = float(max(np.max(np.abs(check["u"] - ref["u"])),
                                                       abs(check["index"] - ref["index"]),
                                                       abs(check["u0"] - ref["u0"])))
        log(f"[bench] {name}: reference ({ref['kind']}{', cached' if ref.get('cached') else ''}) "
            f"in {ref['seconds']:.1f} s")
        methods = _methods_for(scene, quick, _methods)
        scene_rtols = rtols
        if scene.stiff and _rtols is None:
            scene_rtols = [r for r in rtols if r in (1e-6, 1e-8, 1e-10)] if quick else \
                [r for r in rtols if r >= 1e-10]
        kappa = stiffness(scene.coefficients)
        u_inf, lam = wall_fixed_point(scene.coefficients, ref["u0"])
        scene_info = {"stiff": scene.stiff, "kappa": kappa, "u_inf": u_inf, "lam_wall": lam}
        for rtol in scene_rtols:
            scene_info["auto_method"] = _auto_method(scene, rtol)
            base: Dict[str, dict] = {}
            for bm in _baselines_for(scene, rtol, quick, _baselines):
                tb = time_baseline(scene, rtol, bm, budget=0.3 if quick else 1.0, repeats=repeats)
                eb = baseline_errors(scene, rtol, bm, ref) if "failed" not in tb else \
                    {"error": math.inf, "success": False, "message": tb["failed"]}
                base[bm] = tb
                records.append({"scene": name, "method": f"scipy-{bm}", "rtol": rtol, "error": _clean(eb["error"]),
                                "seconds_per_point": tb["seconds_per_point"],
                                "baseline_seconds_per_point": tb["seconds_per_point"], "nfev": tb["nfev"],
                                "success": eb["success"], "message": eb["message"], "repeats": tb["repeats"],
                                "points": 1, **scene_info})
            b_main = base.get("RK45") or base.get("LSODA") or next(iter(base.values()), None)
            for m in methods:
                td = time_drumseg(scene, m, rtol, target=target, repeats=repeats)
                e = drumseg_errors(scene, m, rtol, ref, batch=td)
                records.append({"scene": name, "method": m, "rtol": rtol, "error": _clean(e["error"]),
                                "seconds_per_point": td["seconds_per_point"],
                                "baseline_seconds_per_point": b_main["seconds_per_point"] if b_main else None,
                                "nfev": td["nfev"], "success": e["success"], "message": e["message"],
                                "repeats": td["repeats"], "points": td["points"], **scene_info,
                                "error_index": _clean(e.get("error_index", math.nan)),
                                "error_u0": _clean(e.get("error_u0", math.nan)),
                                "error_profile": _clean(e.get("error_profile", math.nan))})
            if map_table_applies(scene) and (_methods is None or MAP_METHOD in _methods):
                tm = time_map_table(scene, rtol, ref, repeats=repeats)
                records.append({"scene": name, "method": MAP_METHOD, "rtol": rtol, "error": _clean(tm["error"]),
                                "seconds_per_point": tm["seconds_per_point"],
                                "baseline_seconds_per_point": b_main["seconds_per_point"] if b_main else None,
                                "nfev": tm["nfev"], "success": tm["success"], "message": tm["message"],
                                "repeats": tm["repeats"], "points": tm["points"], **scene_info,
                                "error_index": _clean(tm["error_index"]), "error_u0": 0.0, "error_profile": None})
            log(f"[bench] {name} rtol={rtol:.0e} done ({time.perf_counter() - t_start:.0f} s)")
    on_disk = _core_fingerprint()
    if on_disk != _CORE_LOADED:
        log(f"[bench] note: these records measure the core loaded at import (built {_CORE_LOADED.get('mtime')}); "
            f"a newer build is on disk now ({on_disk.get('mtime')})")
    if json_path:
        meta = {"quick": quick, "load_average": os.getloadavg(), "drumseg": _core.__version__,
                "core": _CORE_LOADED, "core_on_disk_at_end": on_disk,
                "cpus": os.cpu_count(), "seconds": time.perf_counter() - t_start,
                "target_error": TARGET_ERROR, "x_points": {n: ALL_SCENES[n].x_points().tolist() for n in names},
                "references": refs_meta, "summary": _summary_json(records)}
        with open(json_path, "w") as fh:
            json.dump({"records": records, "meta": meta}, fh, indent=1)
    return records


def _auto_method(scene: Scene, rtol: float) -> Optional[str]:
    """The path the core's method="auto" takes for this scene (as Solution.method reports it)."""
    from .solution import solve

    if scene.closed_form and "closed-form" not in scene.methods:
        # a surface scene measured through the ODE (a proxy of stiff mixtures the closed form does
        # not cover): the core's rule without its closed-form branch, kappa > 30 -> msbdf
        return "ode-msbdf" if stiffness(scene.coefficients) > 30 else "ode-rk8pd"
    try:
        return solve(scene.mixture, scene.Phi, _drum(scene.fill), x=np.array([0.5]), rtol=rtol).method
    except Exception:  # noqa: BLE001
        return None


def _core_fingerprint() -> dict:
    """The compiled core on disk now: path, size, mtime (the core changes under development;
    records are only comparable for one build)."""
    path = getattr(_core, "__file__", "")
    try:
        st = os.stat(path)
        return {"file": path, "bytes": st.st_size, "mtime": time.strftime("%Y-%m-%dT%H:%M:%S",
                                                                        time.localtime(st.st_mtime))}
    except OSError:
        return {"file": path}


# The build this process loaded (a replaced file on disk does not change the mapped one).
_CORE_LOADED = _core_fingerprint()


def _summary_json(records: List[dict]) -> List[dict]:
    out = []
    for row in summarize(records):
        d, b, b45, dm = row["drumseg"], row["baseline"], row["baseline_rk45"], row["map"]
        out.append({"scene": row["scene"], "tol": row["tol"], "ratio": row["ratio"], "ratio_rk45": row["ratio_rk45"],
                    "ratio_map": row["ratio_map"],
                    "map": dm and {k: dm[k] for k in ("method", "rtol", "error", "seconds_per_point")},
                    "drumseg": d and {k: d[k] for k in ("method", "rtol", "error", "seconds_per_point")},
                    "baseline": b and {k: b[k] for k in ("method", "rtol", "error", "seconds_per_point")},
                    "baseline_rk45": b45 and {k: b45[k] for k in ("method", "rtol", "error", "seconds_per_point")}})
    return out


# ===================================================================== summaries
def _best(records: List[dict], scene: str, pred, tol: float) -> Optional[dict]:
    ok = [r for r in records if r["scene"] == scene and pred(r["method"]) and r["error"] is not None
          and r["error"] <= tol]
    return min(ok, key=lambda r: r["seconds_per_point"]) if ok else None


def summarize(records: List[dict], tol: float = TARGET_ERROR) -> List[dict]:
    """Per scene: the fastest drumseg configuration for one point alone and the fastest SciPy
    configuration reaching error <= tol, and their ratio (also against RK45 alone); and, where
    it applies, the map path (MAP_METHOD) against the same SciPy figure."""
    out = []
    for scene in dict.fromkeys(r["scene"] for r in records):
        d = _best(records, scene, lambda m: not m.startswith("scipy-") and m != MAP_METHOD, tol)
        dm = _best(records, scene, lambda m: m == MAP_METHOD, tol)
        b = _best(records, scene, lambda m: m.startswith("scipy-"), tol)
        b45 = _best(records, scene, lambda m: m == "scipy-RK45", tol)
        row = {"scene": scene, "tol": tol, "drumseg": d, "baseline": b, "baseline_rk45": b45, "map": dm,
               "ratio": b["seconds_per_point"] / d["seconds_per_point"] if d and b else None,
               "ratio_rk45": b45["seconds_per_point"] / d["seconds_per_point"] if d and b45 else None,
               "ratio_map": b["seconds_per_point"] / dm["seconds_per_point"] if dm and b else None}
        out.append(row)
    return out


def _per_point(method: str) -> bool:
    """A method solve() can use for one point (auto's choices), not a SciPy baseline or the map path."""
    return not method.startswith("scipy-") and method != MAP_METHOD


def auto_choice(records: List[dict], scene: str, rtol: float) -> Optional[dict]:
    """The cheapest drumseg method meeting error <= rtol at the requested rtol itself."""
    ok = [r for r in records if r["scene"] == scene and r["rtol"] == rtol and _per_point(r["method"])
          and r["error"] is not None and r["error"] <= rtol]
    return min(ok, key=lambda r: r["seconds_per_point"]) if ok else None


def auto_table(records: List[dict]) -> List[dict]:
    """Per (scene, rtol): the cheapest method meeting error <= rtol at that rtol, what the
    core's "auto" picked and what that costs, and the recommended rule's pick."""
    rows = []
    keys = dict.fromkeys((r["scene"], r["rtol"]) for r in records if _per_point(r["method"]))
    for scene, rtol in keys:
        rs = [r for r in records if r["scene"] == scene and r["rtol"] == rtol and _per_point(r["method"])]
        best = auto_choice(records, scene, rtol)
        am = (rs[0].get("auto_method") or "").replace("ode-", "")
        auto = next((r for r in rs if r["method"] == am), None)
        rec = recommend_from_info(rs[0], rtol)
        recr = next((r for r in rs if r["method"] == rec), None)
        rows.append({"scene": scene, "rtol": rtol, "kappa": rs[0].get("kappa"), "u_inf": rs[0].get("u_inf"),
                     "lam_wall": rs[0].get("lam_wall"), "best": best, "auto": auto, "auto_method": am,
                     "recommended": recr, "recommended_method": rec})
    return rows


# The rule the measurements support (bench/README_wp.md): closed form for the surface scene;
# otherwise an explicit pair unless the fixed point the trajectory settles on towards the
# wall relaxes fast (lam = |1 - dphi/du| there above LAM_SWITCH): then msbdf. The transient
# through a stiff layer (large p: the core's kappa) is short and does not decide the cost;
# the time spent on a stiff fixed point up to t = 40 does. Explicit: rkck for rtol >= 1e-6,
# rk8pd below.
LAM_SWITCH = 100.0
RKCK_FROM_RTOL = 1e-6


def recommend_from_info(info: dict, rtol: float) -> str:
    """Recommended method from a record's scene info (u_inf, lam_wall, auto_method)."""
    if (info.get("auto_method") or "") == "closed-form":
        return "closed-form"
    lam = info.get("lam_wall") or 0.0
    if lam > LAM_SWITCH:
        return "msbdf"
    return "rkck" if rtol >= RKCK_FROM_RTOL else "rk8pd"


def _fmt(v, spec):
    return "-" if v is None else format(v, spec)


def format_table(records: List[dict], tol: float = TARGET_ERROR) -> str:
    lines = []
    lines.append(f"{'scene':22s} {'method':13s} {'rtol':>7s} {'error':>9s} {'us/point':>10s} {'nfev':>8s} "
                 f"{'RK45 us':>10s} {'speedup':>8s}")
    for r in records:
        sp = (r["baseline_seconds_per_point"] / r["seconds_per_point"]
              if r["baseline_seconds_per_point"] and not r["method"].startswith("scipy-") else None)
        lines.append(f"{r['scene']:22s} {r['method']:13s} {r['rtol']:7.0e} {_fmt(r['error'], '9.2e')} "
                     f"{r['seconds_per_point'] * 1e6:10.1f} {_fmt(r['nfev'], '8.0f')} "
                     f"{_fmt(r['baseline_seconds_per_point'] and r['baseline_seconds_per_point'] * 1e6, '10.0f')} "
                     f"{_fmt(sp, '8.0f')}")
    lines.append("")
    lines.append(f"At error <= {tol:g}: fastest drumseg vs fastest plain SciPy (both from this run)")
    lines.append(f"{'scene':22s} {'drumseg':24s} {'us':>9s} {'scipy':24s} {'us':>11s} {'ratio':>8s} {'vs RK45':>8s} "
                 f"{'map us':>8s} {'map ratio':>9s}")
    for row in summarize(records, tol):
        d, b, dm = row["drumseg"], row["baseline"], row["map"]
        dn = f"{d['method']}@{d['rtol']:.0e}" if d else "none"
        bn = f"{b['method']}@{b['rtol']:.0e}" if b else "none"
        lines.append(f"{row['scene']:22s} {dn:24s} {_fmt(d and d['seconds_per_point'] * 1e6, '9.1f')} {bn:24s} "
                     f"{_fmt(b and b['seconds_per_point'] * 1e6, '11.0f')} {_fmt(row['ratio'], '8.0f')} "
                     f"{_fmt(row['ratio_rk45'], '8.0f')} {_fmt(dm and dm['seconds_per_point'] * 1e6, '8.2f')} "
                     f"{_fmt(row['ratio_map'], '9.0f')}")
    lines.append(f"(map: {MAP_METHOD}, the variance table of sweep() over a column of {MAP_PHI_POINTS} Phi values "
                 "at the scene's mixture, per point, one thread; index error at the scene's Phi)")
    lines.append("")
    lines.append("method='auto': cheapest method meeting error <= rtol at the requested rtol, against the core's "
                 "current choice and the recommended rule")
    lines.append(f"{'scene':22s} {'rtol':>6s} {'kappa':>8s} {'u_inf':>6s} {'lam':>8s} {'cheapest':>16s} "
                 f"{'core auto':>22s} {'recommended':>22s}")

    def cell(r, name):
        if r is None:
            return f"{name or '-'}:n/a"
        ok = r["error"] is not None and r["error"] <= r["rtol"]
        return f"{name}:{r['seconds_per_point'] * 1e6:.0f}us{'' if ok else '(err>rtol)'}"

    for row in auto_table(records):
        b = row["best"]
        lines.append(f"{row['scene']:22s} {row['rtol']:6.0e} {_fmt(row['kappa'], '8.3g')} "
                     f"{_fmt(row['u_inf'], '6.3g')} {_fmt(row['lam_wall'], '8.3g')} "
                     f"{(cell(b, b['method']) if b else 'none'):>16s} {cell(row['auto'], row['auto_method']):>22s} "
                     f"{cell(row['recommended'], row['recommended_method']):>22s}")
    return "\n".join(lines)


# ======================================================================== markdown
def _us(sec):
    return "-" if sec is None else (f"{sec * 1e6:.1f}" if sec < 1e-3 else f"{sec * 1e6:.0f}")


def markdown_report(records: List[dict], meta: Optional[dict] = None, tol: float = TARGET_ERROR) -> str:
    """The generated part of bench/README_wp.md: target table, auto-rule table, tolerance
    reliability, and per scene error / time of every method at every rtol."""
    L = []
    meta = meta or {}
    if meta:
        L.append(f"Run: {'quick' if meta.get('quick') else 'full'}, {meta.get('seconds', 0):.0f} s, "
                 f"load average at the end {', '.join(f'{x:.1f}' for x in meta.get('load_average', []))} "
                 f"on {meta.get('cpus')} CPUs, core built {meta.get('core', {}).get('mtime')}.")
        L.append("")
    L.append(f"### Speed at error <= {tol:g} (fastest configuration of each side, same run)")
    L.append("")
    L.append(f"Per point alone (solve_batch of identical points, one thread), and in a map where the scene allows "
             f"it ({MAP_METHOD}: sweep()'s variance table over {MAP_PHI_POINTS} Phi values at the scene's mixture, "
             f"index error at the scene's Phi), against the same SciPy figure.")
    L.append("")
    L.append("| scene | drumseg (method @ rtol) | error | us/point | nfev | fastest SciPy (method @ rtol) | error "
             "| us/point | ratio | ratio vs RK45 | >= 1000x | map-table us/point | map ratio |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for row in summarize(records, tol):
        d, b, b45, dm = row["drumseg"], row["baseline"], row["baseline_rk45"], row["map"]
        ok = "yes" if row["ratio"] and row["ratio"] >= 1000 else ("no" if row["ratio"] else "-")
        L.append(f"| {row['scene']} | {d['method'] + ' @ ' + format(d['rtol'], '.0e') if d else 'none'} | "
                 f"{_fmt(d and d['error'], '.1e')} | {_us(d and d['seconds_per_point'])} | {_fmt(d and d['nfev'], '.0f')} | "
                 f"{b['method'] + ' @ ' + format(b['rtol'], '.0e') if b else 'none'} | {_fmt(b and b['error'], '.1e')} | "
                 f"{_us(b and b['seconds_per_point'])} | {_fmt(row['ratio'], '.0f')} | {_fmt(row['ratio_rk45'], '.0f')} "
                 f"| {ok} | {_fmt(dm and dm['seconds_per_point'] * 1e6, '.2f')} | {_fmt(row['ratio_map'], '.0f')} |")
    L.append("")
    L.append("### method=\"auto\": cheapest method meeting error <= rtol at the requested rtol")
    L.append("")
    L.append("kappa: the core's stiffness estimate (max |1 - dphi/du| on its u grid); u_inf, lam: the fixed point "
             "the trajectory settles on towards the wall and |1 - dphi/du| there. Cells: method, us/point; "
             "(miss) = error > rtol; x = failed.")
    L.append("")
    L.append("| scene | kappa | u_inf | lam | rtol | cheapest | core auto | recommended | core auto / cheapest |")
    L.append("|---|---|---|---|---|---|---|---|---|")

    def cell(r, name):
        if r is None:
            return f"{name or '-'} x"
        if r["error"] is None:
            return f"{name} x"
        return f"{name} {_us(r['seconds_per_point'])}{'' if r['error'] <= r['rtol'] else ' (miss)'}"

    for row in auto_table(records):
        if row["rtol"] not in (1e-4, 1e-6, 1e-8, 1e-10, 1e-12):
            continue
        b, a = row["best"], row["auto"]
        slow = (a["seconds_per_point"] / b["seconds_per_point"]) if (a and b and a["error"] is not None) else None
        L.append(f"| {row['scene']} | {_fmt(row['kappa'], '.3g')} | {_fmt(row['u_inf'], '.3g')} | "
                 f"{_fmt(row['lam_wall'], '.3g')} | {row['rtol']:.0e} | {cell(b, b['method']) if b else 'none'} | "
                 f"{cell(a, row['auto_method'])} | {cell(row['recommended'], row['recommended_method'])} | "
                 f"{_fmt(slow, '.1f')} |")
    L.append("")
    L.append("### Do the methods meet their tolerance? (error / rtol over every scene and rtol)")
    L.append("")
    L.append("| method | runs | failed | worst error/rtol | median error/rtol | misses (error > rtol) |")
    L.append("|---|---|---|---|---|---|")
    methods = list(dict.fromkeys(r["method"] for r in records))
    for m in methods:
        rs = [r for r in records if r["method"] == m]
        fails = [r for r in rs if r["error"] is None]
        ratios = [r["error"] / r["rtol"] for r in rs if r["error"] is not None]
        miss = sorted({r["scene"] for r in rs if r["error"] is not None and r["error"] > r["rtol"]
                       and r["error"] > 1e-12})
        L.append(f"| {m} | {len(rs)} | {len(fails)}{' (' + ', '.join(sorted({r['scene'] for r in fails})) + ')' if fails else ''} "
                 f"| {_fmt(max(ratios) if ratios else None, '.3g')} | {_fmt(statistics.median(ratios) if ratios else None, '.3g')} "
                 f"| {', '.join(miss) if miss else '-'} |")
    L.append("")
    L.append("### Every scene: max error / us per point (nfev) at each rtol")
    for scene in dict.fromkeys(r["scene"] for r in records):
        rs = [r for r in records if r["scene"] == scene]
        rt = sorted({r["rtol"] for r in rs}, reverse=True)
        rt = [x for x in rt if x in (1e-4, 1e-6, 1e-8, 1e-10, 1e-12)] or rt
        label = ALL_SCENES[scene].label if scene in ALL_SCENES else scene
        L.append("")
        L.append(f"**{scene}** ({label})")
        L.append("")
        L.append("| method | " + " | ".join(f"rtol {x:.0e}" for x in rt) + " |")
        L.append("|---|" + "---|" * len(rt))
        for m in dict.fromkeys(r["method"] for r in rs):
            cells = []
            for x in rt:
                r = next((r for r in rs if r["method"] == m and r["rtol"] == x), None)
                if r is None:
                    cells.append("")
                elif r["error"] is None:
                    cells.append(f"failed / {_us(r['seconds_per_point'])}")
                else:
                    cells.append(f"{r['error']:.1e} / {_us(r['seconds_per_point'])} ({_fmt(r['nfev'], '.0f')})")
            L.append(f"| {m} | " + " | ".join(cells) + " |")
    return "\n".join(L)


# =========================================================================== plots
def plot_work_precision(records: List[dict], outdir: str, floors: Optional[Dict[str, float]] = None) -> List[str]:
    """One PNG per scene: log10 error against log10 seconds per point, a line per method.

    ``floors``: per scene, the accuracy of the reference (drawn as a grey band: errors below
    it are not resolved)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(outdir, exist_ok=True)
    paths = []
    styles = {"closed-form": ("k", "o", "-"), "rk8pd": ("tab:blue", "s", "-"), "rkck": ("tab:orange", "^", "-"),
              "rkf45": ("tab:green", "v", "-"), "rk4imp": ("tab:red", "D", "-"), "msbdf": ("tab:purple", "P", "-"),
              "scipy-RK45": ("0.35", "o", "--"), "scipy-DOP853": ("0.55", "s", "--"),
              "scipy-LSODA": ("0.75", "^", "--")}
    for scene in dict.fromkeys(r["scene"] for r in records):
        rs = [r for r in records if r["scene"] == scene]
        fig, ax = plt.subplots(figsize=(9.5, 5.4))
        floor = 1e-16
        for m in dict.fromkeys(r["method"] for r in rs):
            pts = sorted((r for r in rs if r["method"] == m), key=lambda r: -r["rtol"])
            xs = [r["seconds_per_point"] for r in pts if r["error"] is not None]
            ys = [max(r["error"], floor) for r in pts if r["error"] is not None]
            col, mk, ls = styles.get(m, ("c", "x", ":"))
            if not xs:
                ax.plot([], [], " ", label=f"{m}: failed at every rtol")
                continue
            ax.loglog(xs, ys, color=col, marker=mk, ls=ls, label=m, ms=5)
            placed = []
            for r in pts:
                if r["error"] is not None and r["rtol"] in (1e-4, 1e-8, 1e-12):
                    xy = (r["seconds_per_point"], max(r["error"], floor))
                    if any(abs(math.log10(xy[0] / a)) < 0.12 and abs(math.log10(xy[1] / b)) < 0.3 for a, b in placed):
                        continue  # would print on top of the previous label
                    placed.append(xy)
                    ax.annotate(f"{r['rtol']:.0e}", (r["seconds_per_point"], max(r["error"], floor)), fontsize=6,
                                color=col, xytext=(3, 3), textcoords="offset points")
            failed = [r for r in pts if r["error"] is None]
            if failed:
                bad = ", ".join(format(r["rtol"], ".0e") for r in failed)
                ax.plot([], [], " ", label=f"{m}: failed at rtol {bad}")
        ax.axhline(TARGET_ERROR, color="r", lw=0.8, ls=":")
        ax.text(ax.get_xlim()[0], TARGET_ERROR, " error 1e-8", color="r", fontsize=7, va="bottom")
        fl = (floors or {}).get(scene)
        if fl is None:
            fl = 1e-15 if (scene in ALL_SCENES and ALL_SCENES[scene].closed_form) else 1e-13
        ax.axhspan(floor * 0.5, max(fl, floor), color="0.9", zorder=0)
        ax.text(ax.get_xlim()[1], max(fl, floor), f"reference accuracy ~{max(fl, floor):.0e} ", color="0.4",
                fontsize=7, va="bottom", ha="right")
        ax.set_ylim(bottom=floor * 0.5)
        label = ALL_SCENES[scene].label if scene in ALL_SCENES else scene
        row = summarize(rs)[0]
        title = f"work-precision: {label}"
        if row["ratio"]:
            title += f"\nat error<=1e-8: {row['drumseg']['method']} is {row['ratio']:.0f}x faster than " \
                     f"{row['baseline']['method']}"
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("seconds per point (drumseg: solve_batch, one thread; SciPy: one call)")
        ax.set_ylabel("max abs error (profile both halves, index, u0)")
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        fig.tight_layout()
        path = os.path.join(outdir, f"wp_{scene}.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


# ============================================================================= CLI
def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser("bench", help="speed/accuracy table against the plain SciPy way, same run",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer tolerances and repeats (about 1-2 minutes)")
    p.add_argument("--json", metavar="FILE", help="write the records as JSON {'records': [...]}")
    p.add_argument("--plots", metavar="DIR", help="write one work-precision PNG per scene into DIR")
    p.add_argument("--scenes", nargs="+", choices=list(ALL_SCENES), help="only these scenes")
    p.set_defaults(func=main)
    return p


def main(args) -> int:
    records = run(quick=bool(getattr(args, "quick", False)), json_path=getattr(args, "json", None),
                  _scenes=getattr(args, "scenes", None))
    print(format_table(records))
    if getattr(args, "plots", None):
        for path in plot_work_precision(records, args.plots):
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    ap = argparse.ArgumentParser(prog="drumseg")
    sub = ap.add_subparsers(dest="verb", required=True)
    add_parser(sub)
    ns = ap.parse_args()
    sys.exit(ns.func(ns))
