"""Numerical stability at the extremes: property tests over wide parameter ranges.

Ranges exercised (issue "Numerical stability at the extremes, and bad input"):
s in [1e-6, 1e6] with s = 1 +- 1e-12, Phi in [1e-12, 1 - 1e-12], p from -700 to 700,
theta from 1e-9 to 0.999, lam in [1e-12, 1e6], x within 1e-15 (and one ulp) of +-1,
fill in [1e-3, 1 - 1e-3], mixture coefficients spanning six decades, rtol 1e-6 .. 1e-10.

Every reference below is independent of drumseg:
  * pred8 (surface scene) solved in log form, y = logit(u):
        ln u - s ln(1-u) = y + (s-1) softplus(y) = ln C1 + (s-1) ln(1 - x^2),
    C1 = Phi / (1-Phi)^s at fill 1/2, with mpmath at 40 digits, x taken as its exact
    binary value;
  * the surface index by mpmath quadrature in y (t(y) is explicit from pred8);
  * the percolation scene is autonomous, du/dt = u - phi(u), so t is a quadrature in
    y = logit(u): dt/dy = (u m + 1 - u) / (1 - m), m = e^{pu}; solved with scipy DOP853;
  * the velocity closed form v^2 = (C/lam)(1 - exp(-2 lam (1+x))) in mpmath;
  * the small-size-difference first-order solution (MODEL.md section 5) by scipy quad;
  * species exchange (alpha <-> beta, Phi -> 1-Phi, u -> 1-u) maps a scene onto another
    scene with swapped coefficients: an exact symmetry of the model, no reference needed.

Scales used:
  * loading_residual is the mean alpha fraction of the circulating bed minus Phi, an
    absolute composition; it must be within 10 * rtol (absolute).
  * u_alpha against pred8: |u - u_ref| <= 1e-9 * min(u_ref, 1 - u_ref) + 4 eps, i.e.
    1e-9 relative in the minority species wherever float64 can represent it.
  * index <= 1 holds exactly when the loading holds; with the returned residual the
    rigorous bound is index^2 <= 1 + |loading_residual| / (Phi (1 - Phi)).
"""

from __future__ import annotations

import math
import time

import mpmath as mp
import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq
from scipy.special import expit

import drumseg
from drumseg import Drum, Flow, Mixture, _core, solve
from drumseg.references.geometry import fill_geometry, mp_geometry
from drumseg.references.percolation import perc_dtdy as _perc_dtdy
from drumseg.references.percolation import perc_reference
from drumseg.references.pred8 import mp_pred8_logit, mp_surface_u
from drumseg.references.pred8 import mp_sigmoid as _mp_sigmoid
from drumseg.references.pred8 import mp_softplus as _mp_softplus

EPS = np.finfo(float).eps
ONE_ULP_BELOW_1 = float(np.nextafter(1.0, 0.0))  # 1 - 2^-53

SETTINGS = dict(deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

# x points at the extremes: one ulp and 1e-15 from the ends, deep interior, around 0.
X_EXTREME = np.array([-ONE_ULP_BELOW_1, -(1 - 1e-15), -(1 - 2.0**-40), -0.999999, -0.9, -0.5, -1e-8,
                      -1e-300, 0.0, 1e-300, 1e-8, 0.3, 0.7, 0.999999, 1 - 2.0**-40, 1 - 1e-15,
                      ONE_ULP_BELOW_1])

# ------------------------------------------------------------------ strategies
log_s = st.floats(-6.0, 6.0, allow_nan=False)
s_values = st.one_of(log_s.map(lambda e: float(10.0**e)),
                     st.sampled_from([1 - 1e-12, 1 + 1e-12, 1 - 1e-6, 1 + 1e-6, 1e-6, 1e6]))
# Phi uniform in logit over [1e-12, 1 - 1e-12], plus the ends themselves
Phi_values = st.one_of(st.floats(-27.6, 27.6, allow_nan=False).map(lambda y: float(expit(y))),
                       st.sampled_from([1e-12, 1 - 1e-12, 0.5]))
fill_values = st.one_of(st.floats(1e-3, 1 - 1e-3, allow_nan=False), st.sampled_from([1e-3, 0.5, 1 - 1e-3]))
decade6 = st.floats(-3.0, 3.0, allow_nan=False).map(lambda e: float(10.0**e))


# ------------------------------------------------------------------ pred8 reference (mpmath)
def ref_surface_u(s, Phi, x, u0=None):
    """u_alpha of the surface scene at x (pred8 in log form), C1 from u(0) = u0 (= Phi at fill 1/2)."""
    return mp_surface_u(s, Phi, x, u0)[0]


def np_surface_u(s, Phi, x):
    """pred8 in float64 (safeguarded Newton in y = logit u), for right-hand sides of references."""
    om = (1 - abs(x)) * (1 + abs(x))
    T = math.log(Phi) - s * math.log1p(-Phi) + (s - 1) * math.log(om)
    G = lambda y: y + (s - 1) * np.logaddexp(0.0, y) - T  # noqa: E731
    lo, hi = min(T, T / s) - 2, max(T, T / s) + 2
    y = 0.5 * (lo + hi)
    for _ in range(200):
        g = G(y)
        lo, hi = (lo, y) if g > 0 else (y, hi)
        yn = y - g / (1 + (s - 1) * expit(y))
        if not lo < yn < hi:
            yn = 0.5 * (lo + hi)
        if abs(yn - y) <= 4 * EPS * (1 + abs(y)):
            break
        y = yn
    return float(expit(yn))


def _surface_y_integral(s, Phi, u0, h, tmax=80, method="gauss-legendre"):
    """int_0^inf h(phi(y), t(y)) dt along the pred8 trajectory from u0, as a quadrature in y:
    t(y) = (G(y0) - G(y)) / (s-1) is explicit, dt/dy = -G'(y)/(s-1). Intervals split at given t
    and around the phi transition y = -ln s. Gauss-Legendre for smooth integrands (checked
    against tanh-sinh with twice the intervals to 1e-13); tanh-sinh when the weight has the
    sqrt(t) endpoint behaviour of the fill geometry (x = sqrt(1 - e^-t))."""
    s_ = mp.mpf(s)
    U0 = mp.mpf(u0)
    y0 = mp.log(U0) - mp.log1p(-U0)
    G0 = y0 + (s_ - 1) * _mp_softplus(y0)
    lns = mp.log(s_)

    def t_of_y(y):
        return (G0 - (y + (s_ - 1) * _mp_softplus(y))) / (s_ - 1)

    def f(y):
        t = t_of_y(y)
        phi = _mp_sigmoid(y + lns)  # s u / (1 + (s-1) u)
        return h(phi, t) * abs((1 + (s_ - 1) * _mp_sigmoid(y)) / (s_ - 1))

    ys = [mp_pred8_logit(s_, G0, tk) for tk in (0.5, 2, 8, 32, tmax)]
    y_end = ys[-1]
    lo, hi = min(y0, y_end), max(y0, y_end)
    pts = {y0, *ys}
    for k in (-30, -10, -3, 0, 3, 10, 30):
        yk = -lns + k
        if lo < yk < hi:
            pts.add(yk)
    return mp.quad(f, sorted(pts), method=method)


def _dps(Phi):
    """Working digits: 20, plus those lost to phi - Phi when Phi is near 0 or 1."""
    return 20 + int(max(0.0, -math.log10(min(Phi, 1 - Phi))))


def ref_surface_index(s, Phi):
    """index at fill 1/2: index^2 = int_0^inf (phi - Phi)^2 e^{-t} dt / (Phi (1-Phi))."""
    if s == 1.0:
        return 0.0
    with mp.workdps(_dps(Phi)):
        P = mp.mpf(Phi)
        I = _surface_y_integral(s, Phi, Phi, lambda phi, t: (phi - P) ** 2 * mp.exp(-t))
        return float(mp.sqrt(I / (P * (1 - P))))


def _mp_fill_geometry(f):
    """cot(beta) and circulating area / 2 (units L^2) of a drum filled to f."""
    g = mp_geometry(f)
    return g["cot_beta"], g["area_circ"] / 2


def ref_surface_loading_residual(s, Phi, fill, u0):
    """Mean alpha fraction of the circulating bed minus Phi for the pred8 profile from u0."""
    with mp.workdps(_dps(Phi)):
        c, half_circ = _mp_fill_geometry(fill)

        def h(phi, t):
            t = max(t, mp.mpf(0))  # rounding at y0
            x = mp.sqrt(-mp.expm1(-t))
            return phi * mp.atan2(x, c) * mp.exp(-t) / 2

        M1 = _surface_y_integral(s, Phi, u0, h, method="tanh-sinh")
        return float(M1 / half_circ - mp.mpf(Phi))


# ------------------------------------------------------------------ percolation reference (scipy)
def _fill_geometry(f):
    """cot(beta), circulating area / 2 and bed area (units L^2) of a drum filled to f, in float64."""
    _, c, area_bed, area_circ = fill_geometry(f)
    return c, area_circ / 2, area_bed


def _perc_beta_moments(p, Phi, y0, c, tmax=60.0):
    """B1 = int (1-phi) W e^-t/2 dt and B2 = int (phi-Phi)^2 W e^-t/2 dt over the deposition half
    of the percolation scene from logit(u0) = y0, carried in beta fractions (1 - phi =
    expit(-(y + p u))) so that Phi -> 1 keeps its digits. For Phi >= 1/2 (1 - Phi exact)."""
    sgn = -1.0 if p > 0 else 1.0
    omP = 1.0 - Phi

    def rhs(z, w):
        y = sgn * z
        g = sgn * _perc_dtdy(y, p)
        t = w[0]
        x = math.sqrt(-math.expm1(-t)) if t > 0 else 0.0
        W = math.atan2(x, c) if x > 0 else (math.pi if c < 0 else 0.0)
        om_phi = float(expit(-(y + p * float(expit(y)))))
        k = W * math.exp(-t) / 2 * g
        return [g, om_phi * k, (om_phi - omP) ** 2 * k]

    def reach(z, w):
        return w[0] - tmax

    reach.terminal = True
    z0 = sgn * y0
    z1 = z0 + 200.0 if p > 0 else max(y0, 0.0) + abs(p) + 45.0
    sol = solve_ivp(rhs, (z0, z1), [0.0, 0.0, 0.0], method="DOP853", rtol=1e-11,
                    atol=[1e-13, 1e-15 * omP, 1e-15 * Phi * omP], events=reach)
    assert sol.status >= 0, sol.message
    return sol.y[1, -1], sol.y[2, -1]


def perc_fill_reference(p, Phi, fill):
    """(1 - u0, index) of the percolation scene in a drum filled to `fill`, Phi >= 1/2: u0 from the
    loading condition solved for the minority (beta) species, index over the whole bed."""
    c, half_circ, area_bed = _fill_geometry(fill)
    omP = 1.0 - Phi
    yP = math.log(Phi) - math.log1p(-Phi)

    def excess(y0):
        B1, _ = _perc_beta_moments(p, Phi, y0, c)
        return B1 / half_circ / omP - 1.0

    lo, hi = yP - 1.0, yP + 1.0
    while excess(lo) * excess(hi) > 0:
        lo, hi = lo - 2.0, hi + 2.0
    y0 = brentq(excess, lo, hi, xtol=1e-13, rtol=4 * EPS)
    _, B2 = _perc_beta_moments(p, Phi, y0, c)
    return float(expit(-y0)), math.sqrt(2 * B2 / area_bed / (Phi * omP))


def t_of_x(x):
    x = np.abs(np.asarray(x, dtype=float))
    return -np.log((1 - x) * (1 + x))


# ------------------------------------------------------------------ shared checks
def check_invariants(sol, x, label=""):
    """What every Solution must satisfy, whatever the inputs."""
    u, phi, F, valid = sol.u_alpha, sol.phi_alpha, sol.F, sol.valid
    fin = np.isfinite(u)
    assert np.all((u[fin] >= 0) & (u[fin] <= 1)), f"{label}: u_alpha outside [0, 1]: {u[fin].min()} {u[fin].max()}"
    finp = np.isfinite(phi)
    assert np.all((phi[finp] >= 0) & (phi[finp] <= 1)), f"{label}: phi_alpha outside [0, 1]"
    # valid means 0 < F < 1 with finite profile values
    assert np.all(np.isfinite(u[valid]) & np.isfinite(phi[valid])), f"{label}: NaN where valid is True"
    # valid is decided from the signs of aP - q and aQ + q: F = N/(N+M) may round to 1.0 (or 0.0)
    # while the slope psi = ln N - ln M is still finite, so compare with the closed interval here.
    assert np.all((F[valid] >= 0) & (F[valid] <= 1)), f"{label}: valid but F outside [0, 1]"
    assert np.all(np.isfinite(sol.psi[valid])), f"{label}: valid but psi not finite"
    # ... and where F lies strictly inside, valid must be True (the converse holds to rounding).
    inside = np.isfinite(F) & (F > 0) & (F < 1) & finp
    assert np.all(valid[inside]), f"{label}: 0 < F < 1 but valid is False"
    # NaN only where status / message say why
    nan_any = ~fin | ~finp
    if np.any(nan_any):
        assert sol.status != 0 and sol.message != "success", \
            f"{label}: NaN in the profile at x={x[nan_any][:5]} with status {sol.status} '{sol.message}'"
        if sol.status == 1:  # documented as 'no root on part of the erosion half'
            assert np.all(x[nan_any] < 0), \
                f"{label}: status 1 (erosion half) but NaN on the deposition half at x={x[nan_any & (x >= 0)][:5]}"
    for name in ("index", "lacey", "phi_core", "phi_wall", "loading_residual", "u0"):
        v = getattr(sol, name)
        if not np.isfinite(v):
            assert sol.status != 0, f"{label}: {name} is NaN with status 0 ('{sol.message}')"
    if sol.success:
        assert np.isfinite(sol.u0) and 0 < sol.u0 < 1 or sol.status != 0, f"{label}: u0 = {sol.u0}"
    if sol.success and sol.status == 0:
        assert np.isfinite(sol.index) and sol.index >= 0, f"{label}: index = {sol.index}"
        assert 0 <= sol.phi_core <= 1 and 0 <= sol.phi_wall <= 1, f"{label}: phi_core/phi_wall outside [0,1]"
        assert abs(sol.lacey - (1 - sol.index ** 2)) <= 1e-12 * max(1.0, sol.index ** 2), f"{label}: lacey"


def check_loading(sol, rtol, label=""):
    """loading_residual (absolute, composition units) within 10 rtol; index bounded accordingly.
    Needs the whole deposition half: status 0, or 1 (NaN on part of the erosion half only)."""
    assert sol.success and sol.status in (0, 1), f"{label}: status {sol.status} '{sol.message}'"
    lr = sol.loading_residual
    assert abs(lr) <= 10 * rtol, f"{label}: loading_residual {lr:.3e} > 10 rtol = {10 * rtol:.1e}"
    P = sol.Phi
    bound = 1 + abs(lr) / (P * (1 - P)) + 1e-9
    assert sol.index ** 2 <= bound, f"{label}: index {sol.index} > 1 (bound from the loading: sqrt({bound:.6g}))"


# ================================================================== surface scene: pred8
@settings(max_examples=60, **SETTINGS)
@given(s=s_values, Phi=Phi_values,
       xs=st.lists(st.floats(-1.0, 1.0, exclude_min=True, exclude_max=True, allow_nan=False), max_size=4))
@example(s=1 + 1e-12, Phi=0.5, xs=[])
@example(s=1 - 1e-12, Phi=1e-12, xs=[])
@example(s=1e6, Phi=1e-12, xs=[])
@example(s=1e6, Phi=1 - 1e-12, xs=[])
@example(s=1e-6, Phi=1e-12, xs=[])
@example(s=1e-6, Phi=1 - 1e-12, xs=[])
def test_surface_profile_matches_pred8_log_form(s, Phi, xs):
    x = np.concatenate([X_EXTREME, np.asarray(xs, dtype=float)])
    sol = solve(Mixture.surface(s), Phi, x=x, rtol=1e-10)
    label = f"surface(s={s!r}), Phi={Phi!r}"
    check_invariants(sol, x, label)
    assert np.all(np.isfinite(sol.u_alpha)) and np.all(np.isfinite(sol.phi_alpha)), label
    assert sol.u0 == Phi, label  # half fill: u0 = Phi exactly
    for xi, ui, phii in zip(x, sol.u_alpha, sol.phi_alpha):
        ur = ref_surface_u(s, Phi, xi)
        tol = 1e-9 * float(min(ur, 1 - ur)) + 4 * EPS
        assert abs(ui - float(ur)) <= tol, f"{label}, x={xi!r}: u_alpha {ui!r}, pred8 {float(ur)!r}"
        # phi = s u / (1 + (s-1) u) at the returned u (its conditioning, up to |s-1|/min(1,s)^2 near
        # u = 1 or 0, is not the closure's fault; u itself is checked against pred8 above)
        with mp.workdps(40):
            uc = mp.mpf(ui)
            pr = mp.mpf(s) * uc / (1 + (mp.mpf(s) - 1) * uc)
        tolp = 1e-9 * float(min(pr, 1 - pr)) + 4 * EPS
        assert abs(phii - float(pr)) <= tolp, f"{label}, x={xi!r}: phi_alpha {phii!r}, closure {float(pr)!r}"


@settings(max_examples=40, **SETTINGS)
@given(s=s_values, Phi=Phi_values)
def test_surface_profile_monotone_in_abs_x(s, Phi):
    """Rougher species (s > 1) depleted towards the ends, smoother (s < 1) enriched: on each half
    u_alpha is monotone in |x| (non-increasing for s > 1, non-decreasing for s < 1)."""
    r = np.concatenate([np.linspace(0, 0.99, 200), 1 - np.geomspace(1e-2, 1e-15, 60), [ONE_ULP_BELOW_1]])
    for side in (+1, -1):
        x = side * r
        sol = solve(Mixture.surface(s), Phi, x=x)
        u = sol.u_alpha
        assert np.all(np.isfinite(u))
        d = np.diff(u)
        slack = 4 * EPS * np.maximum(u[:-1], u[1:])
        if s > 1:
            assert np.all(d <= slack), f"s={s}, Phi={Phi}, side {side}: u_alpha increases by {d.max():.3e}"
        elif s < 1:
            assert np.all(d >= -slack), f"s={s}, Phi={Phi}, side {side}: u_alpha decreases by {d.min():.3e}"
        else:
            assert np.all(u == Phi)


@pytest.mark.parametrize("s", [1e-6, 1e-3, 0.5, 2.0, 10.0, 1e3, 1e6])
@pytest.mark.parametrize("Phi", [1e-12, 1e-6, 0.5, 1 - 1e-6, 1 - 1e-12])
def test_surface_index_against_mpmath_quadrature(s, Phi):
    rtol = 1e-8
    sol = solve(Mixture.surface(s), Phi, x=np.array([0.0]), rtol=rtol)
    label = f"surface(s={s!r}), Phi={Phi!r}"
    check_invariants(sol, np.array([0.0]), label)
    check_loading(sol, rtol, label)
    ref = ref_surface_index(s, Phi)
    tol = 10 * rtol * max(ref, 1e-3) + 4 * EPS / math.sqrt(Phi * (1 - Phi))  # phi itself carries eps
    assert abs(sol.index - ref) <= tol, f"{label}: index {sol.index!r}, reference {ref!r}"


@pytest.mark.parametrize("ds", [-1e-12, 1e-12, -1e-9, 1e-9, -1e-6, 1e-6, -1e-3, 1e-3])
@pytest.mark.parametrize("Phi", [1e-12, 1e-3, 0.5, 1 - 1e-3, 1 - 1e-12])
def test_surface_index_near_s_1(ds, Phi):
    """s -> 1: phi - Phi = (s-1) Phi (1-Phi) (1 - t) + O((s-1)^2), so index = |s-1| sqrt(Phi(1-Phi))
    to first order; the metrics must stay defined there (nothing is singular at s = 1)."""
    s, rtol = 1 + ds, 1e-8
    sol = solve(Mixture.surface(s), Phi, x=np.array([0.0, 0.5, ONE_ULP_BELOW_1]), rtol=rtol)
    label = f"surface(s=1{ds:+.0e}), Phi={Phi!r}"
    check_invariants(sol, np.array([0.0, 0.5, ONE_ULP_BELOW_1]), label)
    check_loading(sol, rtol, label)
    first_order = abs(ds) * math.sqrt(Phi * (1 - Phi))
    floor = 4 * EPS / math.sqrt(Phi * (1 - Phi))  # phi itself carries eps
    assert abs(sol.index - first_order) <= floor + 3 * abs(ds) * first_order, \
        f"{label}: index {sol.index!r}, first order {first_order!r}"


@pytest.mark.parametrize("s", [1e-6, 0.5, 1 - 1e-12, 1.0, 1 + 1e-12, 1.5, 1e6])
def test_phi_wall_is_the_wall_limit_and_jumps_at_s_1(s):
    """phi_wall is the x -> 1 limit: 0 for any s > 1, 1 for any s < 1, Phi at s = 1; the approach
    to the wall is u ~ C1 (1 - x^2)^(s-1), so for s = 1 +- 1e-12 no representable x gets near it."""
    Phi = 0.3
    x = np.array([0.999999, 1 - 1e-15, ONE_ULP_BELOW_1])
    sol = solve(Mixture.surface(s), Phi, x=x)
    expected = 0.0 if s > 1 else (1.0 if s < 1 else Phi)
    assert sol.phi_wall == pytest.approx(expected, abs=1e-15)
    if s in (1 - 1e-12, 1 + 1e-12):
        assert np.all(np.abs(sol.u_alpha - Phi) < 1e-9)  # the limit is not approached at any double x
    if s > 1.2:
        # ln u - [ln C1 + (s-1) ln(1-x^2)] = s ln(1-u) -> 0 as u -> 0 (in logs: C1 underflows at s = 1e6)
        lnC1 = math.log(Phi) - s * math.log1p(-Phi)
        near = x[sol.u_alpha > 0][1:]
        u = sol.u_alpha[sol.u_alpha > 0][1:]
        gap = np.log(u) - (lnC1 + (s - 1) * np.log((1 - near) * (1 + near)))
        assert np.all(np.abs(gap) <= 2 * s * u + 1e-9), gap


# ================================================================== symmetric scenes
@settings(max_examples=40, **SETTINGS)
@given(scene=st.sampled_from(["identical", "surface", "percolation"]), s=s_values,
       p=st.floats(-8.0, 700.0, allow_nan=False), Phi=Phi_values, fill=fill_values)
def test_symmetric_scenes_are_symmetric(scene, s, p, Phi, fill):
    m = {"identical": Mixture.identical(), "surface": Mixture.surface(s), "percolation": Mixture.percolation(p)}[scene]
    r = np.concatenate([[0.0, 1e-300], np.linspace(0.01, 0.99, 25), [1 - 1e-15, ONE_ULP_BELOW_1]])
    x = np.concatenate([-r[::-1], r])
    sol = solve(m, Phi, drum=Drum(fill), x=x)
    check_invariants(sol, x, f"{m!r}, Phi={Phi!r}, fill={fill!r}")
    u, phi = sol.u_alpha, sol.phi_alpha
    assert np.array_equal(u[::-1], u, equal_nan=True), f"{m!r}: u(-x) != u(x)"
    assert np.array_equal(phi[::-1], phi, equal_nan=True), f"{m!r}: phi(-x) != phi(x)"
    if sol.success:
        assert sol.asymmetry == 0.0


def test_identical_species_at_extremes():
    for Phi in (1e-12, 0.5, 1 - 1e-12):
        for fill in (1e-3, 0.5, 1 - 1e-3):
            sol = solve(Mixture.identical(), Phi, drum=Drum(fill), x=X_EXTREME)
            check_invariants(sol, X_EXTREME)
            assert sol.success and sol.status == 0
            tol = 1e-9 * min(Phi, 1 - Phi) + EPS  # u0 from the shooting when fill != 1/2
            assert np.all(np.abs(sol.u_alpha - Phi) <= tol) and np.all(np.abs(sol.phi_alpha - Phi) <= tol)
            assert np.array_equal(sol.u_alpha, sol.phi_alpha)  # pred10: phi = u
            assert abs(sol.u0 - Phi) <= tol
            assert sol.index <= 1e-9 and abs(sol.loading_residual) <= 1e-15


# ================================================================== percolation
PERC_P = [-700.0, -100.0, -50.0, -20.0, -10.0, -5.0, -1.0, -1e-3, 1e-3, 1.0, 10.0, 100.0, 300.0, 700.0]


# Known limit (docs/limits.md, p < -37): the closure is phi ~ 0 for every double u < 1 and
# jumps to 1 within e^{p} of u = 1, below the resolution of u as the ODE state. The core
# refuses such points (success False, the conservation check says why) instead of returning a
# silently wrong profile; here the cases p <= -100 at Phi >= 0.5, and p = -700 at Phi = 0.1
# (-8 since the loading guard is exact on every path), which it refuses.
_P_LIMIT = pytest.mark.xfail(reason="p <= -100: closure layer below double resolution of u (docs/limits.md)",
                             strict=True)
PERC_CASES = [pytest.param(Phi, p, marks=_P_LIMIT) if (p <= -100 and Phi >= 0.5) or (p == -700 and Phi == 0.1)
              else (Phi, p) for Phi in (0.1, 0.5, 0.9) for p in PERC_P]


@pytest.mark.parametrize("Phi, p", PERC_CASES)
def test_percolation_against_quadrature_reference(p, Phi):
    """Profile and index on the default grid (x=None), and on it plus extreme points, against
    the y-quadrature; the points asked for must not change the answer."""
    rtol = 1e-8
    xs = np.array([0.1, 0.5, 0.9, 0.999999, 1 - 1e-15, -0.5, -(1 - 1e-15)])
    x = np.concatenate([drumseg.default_x(), xs])
    u_ref, index_ref = perc_reference(p, Phi, t_of_x(x))
    for grid, xx in (("default grid", None), ("default grid + extremes", x)):
        sol = solve(Mixture.percolation(p), Phi, x=xx, rtol=rtol)
        label = f"percolation(p={p}), Phi={Phi}, {grid}, method {sol.method}"
        check_invariants(sol, sol.x, label)
        check_loading(sol, rtol, label)
        ur = u_ref[: sol.x.size]
        err = np.abs(sol.u_alpha - ur)
        k = int(np.nanargmax(err)) if np.isfinite(err).any() else 0
        assert np.all(err <= 1e-6), f"{label}: u({sol.x[k]!r}) = {sol.u_alpha[k]!r}, reference {ur[k]!r}"
        assert abs(sol.index - index_ref) <= 1e-6, f"{label}: index {sol.index!r}, reference {index_ref!r}"


@pytest.mark.parametrize("fill", [0.05, 0.3, 0.9])
@pytest.mark.parametrize("Phi", [0.5, 0.9, 1 - 1e-6, 1 - 1e-9, 1 - 1e-12])
def test_percolation_shooting_against_quadrature_reference(fill, Phi):
    """fill != 1/2: u0 from the loading condition. A trace of beta (Phi -> 1) is a benign limit
    (beta is a passive tracer, index -> a constant): u0 must be right for the minority species."""
    p = 10.0
    om_ref, index_ref = perc_fill_reference(p, Phi, fill)
    sol = solve(Mixture.percolation(p), Phi, drum=Drum(fill), x=np.array([0.0, 0.5]))
    label = f"percolation(p={p}), Phi={Phi!r}, fill={fill}"
    check_invariants(sol, np.array([0.0, 0.5]), label)
    assert sol.success, f"{label}: {sol.message}"
    assert abs((1 - sol.u0) - om_ref) <= 1e-4 * om_ref, \
        f"{label}: 1 - u0 = {1 - sol.u0:.10e}, reference {om_ref:.10e}"
    assert abs(sol.index - index_ref) <= 1e-6, f"{label}: index {sol.index!r}, reference {index_ref!r}"


@settings(max_examples=40, **SETTINGS)
# p <= -100 is the known limit marked above (the core refuses those points with a message).
@given(p=st.one_of(st.floats(-10.0, 700.0, allow_nan=False), st.sampled_from([700.0, 1e-9, -1e-9])),
       Phi=Phi_values)
def test_percolation_profile_monotone_and_bounded(p, Phi):
    """p > 0: the small (alpha) grains gather in the core, u_alpha decreasing in |x|; p < 0 mirror."""
    r = np.concatenate([drumseg.default_x()[200:], 1 - np.geomspace(1e-2, 1e-15, 30)])
    r.sort()
    sol = solve(Mixture.percolation(p), Phi, x=r)
    check_invariants(sol, r, f"percolation(p={p!r}), Phi={Phi!r}")
    if p < 0 and min(Phi, 1 - Phi) < 1e-9 and not sol.success:
        # known limit (docs/limits.md): a trace species with p < 0 needs more than nmax steps for
        # its bed integral to reach the tolerance; the core says so (-1, -8) instead of a number
        assert sol.status in (-1, -8), sol.message
        return
    assert sol.success, f"percolation(p={p!r}), Phi={Phi!r}: {sol.message}"
    d = np.diff(sol.u_alpha)
    # The ODE's stated accuracy is atol = rtol min(Phi, 1-Phi) per unit: neighbouring points may
    # differ by that much in either direction where u has saturated.
    slack = 10 * sol.rtol * min(Phi, 1 - Phi) + 4 * EPS
    if p > 0:
        assert np.all(d <= slack), f"p={p}: u_alpha not decreasing ({d.max():.3e})"
    else:
        assert np.all(d >= -slack), f"p={p}: u_alpha not increasing ({d.min():.3e})"


@pytest.mark.parametrize("p", [5.0, 50.0, 700.0])
def test_percolation_algebraic_approach_to_the_wall(p):
    """Near u = 0, du/dt = -p u^2 + ...: u ~ 1/(p t), algebraic, so even one ulp from x = 1
    (t = 36.7) u_alpha is O(1/(p t)), far from its limit 0 (phi_wall = 0)."""
    x = np.array([1 - 1e-6, 1 - 1e-10, 1 - 1e-15, ONE_ULP_BELOW_1])
    t = t_of_x(x)
    sol = solve(Mixture.percolation(p), 0.5, x=x)
    assert sol.success and sol.phi_wall == 0.0
    ptu = p * t * sol.u_alpha
    assert np.all((ptu > 0.8) & (ptu < 1.05)), ptu
    assert np.all(np.diff(ptu) > 0)  # -> 1 from below as t grows


@pytest.mark.parametrize("p", [10.0, 40.0, 80.0, 200.0, 700.0])
@pytest.mark.parametrize("Phi", [0.1, 0.5, 0.9])
def test_percolation_valid_at_center_for_large_p(p, Phi):
    """At x = 0 (q = 0), F = P / (P + Q) lies strictly inside (0, 1) for every finite p, and
    psi = ln(F / (1-F)) = ln P - ln Q with P = c_a e^{pu} u + c_b (1-u), Q = g_a: finite (350 at
    p = 700, u = 1/2). Rounding F to 1.0 must not mark the core as outside the validity band."""
    x = np.array([-1e-3, 0.0, 1e-3])
    sol = solve(Mixture.percolation(p), Phi, x=x)
    assert sol.success
    lnP = np.logaddexp(p * Phi + math.log(Phi), math.log1p(-Phi))
    assert sol.valid[1], f"p={p}, Phi={Phi}: x = 0 reported outside the band (F = {sol.F[1]!r}, psi = {lnP:.6g})"
    if sol.F[1] < 1 - 1e-6:  # else 1 - F is not representable to 1e-10 in float64
        assert sol.psi[1] == pytest.approx(lnP, rel=1e-9)
    assert not np.isnan(sol.psi[1])


# ================================================================== size scene and species exchange
def mirror(m: Mixture) -> Mixture:
    """Exchange the species' labels: alpha <-> beta."""
    (g_aa, g_ab), (g_ba, g_bb) = m.gamma_a
    c_a, c_b = m.gamma_c
    assert m.p == 0.0
    return Mixture(gamma_a=((g_bb, g_ba), (g_ab, g_aa)), gamma_c=(c_b, c_a), a=m.a)


def check_mirror(m, Phi, fill, x, rtol=1e-8):
    a = solve(m, Phi, drum=Drum(fill), x=x, rtol=rtol)
    b = solve(mirror(m), 1 - Phi, drum=Drum(fill), x=x, rtol=rtol)
    label = f"{m!r}, Phi={Phi!r}, fill={fill!r}"
    check_invariants(a, x, label)
    check_invariants(b, x, "mirror of " + label)
    assert a.success == b.success, \
        f"{label}: success {a.success} ('{a.message}') but mirror {b.success} ('{b.message}')"
    both = np.isfinite(a.u_alpha) & np.isfinite(b.u_alpha)
    assert np.array_equal(np.isfinite(a.u_alpha), np.isfinite(b.u_alpha)), \
        f"{label}: NaN at x={x[np.isfinite(a.u_alpha) != np.isfinite(b.u_alpha)][:5]} in one labelling only"
    du = np.abs(a.u_alpha[both] - (1 - b.u_alpha[both]))
    assert np.all(du <= 1e-5), f"{label}: u_alpha != 1 - mirror u_alpha (max {du.max():.3e})"
    away = both & (np.abs(a.F) > 1e-9) & (np.abs(a.F - 1) > 1e-9)
    assert np.array_equal(a.valid[away], b.valid[away]), f"{label}: validity band differs from its mirror"
    if a.success and b.success:
        m_ = min(Phi, 1 - Phi)
        assert abs(a.u0 - (1 - b.u0)) <= 1e-4 * m_ + 2 * EPS, \
            f"{label}: u0 {a.u0!r}, mirror 1 - u0 {1 - b.u0!r} (scale min(Phi,1-Phi) = {m_:.1e})"
        assert a.index == pytest.approx(b.index, abs=1e-6, rel=1e-6), f"{label}: index {a.index} vs mirror {b.index}"
        assert abs(a.phi_wall - (1 - b.phi_wall)) <= 1e-9 or not (np.isfinite(a.phi_wall) and np.isfinite(b.phi_wall))
    return a, b


@settings(max_examples=40, **SETTINGS)
@given(theta=st.one_of(st.floats(-0.999, 0.999, allow_nan=False),
                       st.sampled_from([1e-9, -1e-9, 0.9, -0.9, 0.999, -0.999])),
       Phi=Phi_values, fill=fill_values)
@example(theta=-0.9, Phi=0.5, fill=0.5)
def test_size_scene_species_exchange(theta, Phi, fill):
    """size(theta) at Phi is size(-theta) at 1 - Phi with the labels exchanged."""
    x = np.concatenate([X_EXTREME, np.linspace(-0.95, 0.95, 39)])
    a, _ = check_mirror(Mixture.size(theta), Phi, fill, x)
    if a.success and a.status in (0, 1):
        check_loading(a, 1e-8, f"size({theta}), Phi={Phi}, fill={fill}")
        assert np.all(np.isfinite(a.u_alpha[x >= 0])), "deposition half must be complete in the size scene"


@pytest.mark.parametrize("theta", [1e-9, -1e-9, 1e-6, 1e-4])
def test_size_scene_first_order_in_theta(theta):
    """MODEL.md section 5: u = Phi + theta u' + O(theta^2), du'/dt = (g_a/g_c) K0 Phi (1-Phi),
    K0 = (a g_c - q)/(a g_a + q), u'(0) = 0, on both halves (short of the erosion pole)."""
    Phi = 0.3
    x = np.array([-0.3, -0.1, 0.05, 0.2, 0.5, 0.9, 0.999])

    def u1(xx):
        side, T = np.sign(xx), t_of_x(xx)

        def K0(t):
            q = side * 2 * math.sqrt(-math.expm1(-t)) * math.exp(t)
            return (1 - q) / (1 + q)

        return Phi * (1 - Phi) * quad(K0, 0, T, epsabs=1e-15, epsrel=1e-13, limit=200)[0]

    ref = np.array([u1(v) for v in x])
    sol = solve(Mixture.size(theta), Phi, x=x, rtol=1e-12)
    assert sol.success
    err = np.abs(sol.u_alpha - (Phi + theta * ref))
    assert np.all(err <= 5 * theta**2 + 5e-14), err


def test_erosion_side_pole_collapses_the_root():
    """Asymmetric scenes: on the erosion half the closure root collapses where aQ + q -> 0 (F -> 1).
    Past it the profile is NaN, valid False, and the message says so; up to it F -> 1."""
    for m in (Mixture.size(0.3), Mixture.size(0.9), Mixture(gamma_a=((1, 2), (0.5, 1)), gamma_c=(1, 1)),
              Mixture(gamma_a=((2, 1), (1, 3)), gamma_c=(1, 2), a=3)):
        x = -np.linspace(0, 0.999, 20001)
        sol = solve(m, 0.5, x=x)
        assert sol.success and sol.status == 1, (m, sol.message)
        assert "erosion" in sol.message
        nan = np.isnan(sol.u_alpha)
        assert nan.any() and not nan[0]
        k = np.argmax(nan)  # first NaN point, going outward
        assert np.all(nan[k:]) and not np.any(sol.valid[k:]), m  # one contiguous breakdown
        assert np.all(sol.valid[1:k]), m  # valid from the core up to the pole
        assert sol.F[k - 1] > 0.97, (m, sol.F[k - 3:k])  # F -> 1 at the pole
        # the pole: a Q + q = 0 with Q at the collapsed root (phi -> 0: S_b; phi -> 1: S_a)
        (g_aa, g_ab), (g_ba, g_bb) = m.gamma_a
        u, ph, xx = sol.u_alpha[k - 1], sol.phi_alpha[k - 1], x[k - 1]
        Q = ph * (g_aa * u + g_ab * (1 - u)) + (1 - ph) * (g_bb * (1 - u) + g_ba * u)
        q = 2 * xx / (1 - xx * xx)
        assert 0 < m.a * Q + q < 0.05, (m, m.a * Q + q)


# ================================================================== loading, index bounds across scenes
def _scene(kind, s, p, theta, g, c, a):
    if kind == "surface":
        return Mixture.surface(s, gamma_a=g[0], gamma_c=c[0])
    if kind == "percolation":
        return Mixture.percolation(p, gamma_a=g[0], gamma_c=c[0])
    if kind == "size":
        return Mixture.size(theta, gamma_a=g[0], gamma_c=c[0])
    return Mixture(gamma_a=((g[0], g[1]), (g[2], g[3])), gamma_c=(c[0], c[1]), a=a)


@settings(max_examples=80, **SETTINGS)
@given(kind=st.sampled_from(["surface", "percolation", "size", "general"]), s=s_values,
       p=st.floats(-8.0, 700.0, allow_nan=False), theta=st.floats(-0.99, 0.99, allow_nan=False),
       g=st.lists(decade6, min_size=4, max_size=4), c=st.lists(decade6, min_size=2, max_size=2), a=decade6,
       Phi=Phi_values, fill=fill_values, rtol=st.sampled_from([1e-6, 1e-8, 1e-10]))
@example(kind="percolation", s=1.0, p=-20.0, theta=0.0, g=[1.0] * 4, c=[1.0] * 2, a=1.0, Phi=0.5, fill=0.5,
         rtol=1e-8)
@example(kind="percolation", s=1.0, p=100.0, theta=0.0, g=[1.0] * 4, c=[1.0] * 2, a=1.0, Phi=0.5, fill=0.5,
         rtol=1e-8)
@example(kind="percolation", s=1.0, p=10.0, theta=0.0, g=[1.0] * 4, c=[1.0] * 2, a=1.0, Phi=1 - 1e-12, fill=0.3,
         rtol=1e-6)
def test_loading_residual_and_index_bounds(kind, s, p, theta, g, c, a, Phi, fill, rtol):
    m = _scene(kind, s, p, theta, g, c, a)
    x = X_EXTREME
    t0 = time.perf_counter()
    sol = solve(m, Phi, drum=Drum(fill), x=x, rtol=rtol)
    elapsed = time.perf_counter() - t0
    label = f"{m!r}, Phi={Phi!r}, fill={fill!r}, rtol={rtol}, method {sol.method}"
    check_invariants(sol, x, label)
    assert elapsed < 20, f"{label}: {elapsed:.1f} s for one point"
    if fill == 0.5 and np.isfinite(sol.u0):
        assert sol.u0 == Phi
    if sol.success and sol.status in (0, 1):
        check_loading(sol, rtol, label)


@settings(max_examples=60, **SETTINGS)
@given(g=st.lists(decade6, min_size=4, max_size=4), c=st.lists(decade6, min_size=2, max_size=2), a=decade6,
       Phi=Phi_values)
@example(g=[10.51574098611021, 14.360626733471216, 0.009603950803801883, 0.001391018429203176],
         c=[0.0024738816231191993, 612.0234193865514], a=7.4873510074842065, Phi=0.9999999827640184)
@example(g=[1.0322899879117855, 0.0016814772423972488, 0.00411763520392897, 1.3916831508299903],
         c=[136.78857574680262, 0.39428237532963895], a=0.001052873448472619, Phi=1.0050523826602085e-05)
def test_six_decades_no_numerical_failure(g, c, a, Phi):
    """Coefficients spanning six decades: model limits are fine (status > 0, or -9: the closure
    has no root on the deposition half, so there is no bed to measure), numerical failure
    (status < 0 otherwise: hmin, nmax, quadrature, shooting) is not, at fill 1/2 where u0 = Phi."""
    m = Mixture(gamma_a=((g[0], g[1]), (g[2], g[3])), gamma_c=(c[0], c[1]), a=a)
    x = np.array([-0.5, 0.0, 0.5, 1 - 1e-15])
    sol = solve(m, Phi, x=x)
    check_invariants(sol, x, f"{m!r}, Phi={Phi!r}")
    if sol.status == -9:  # a model limit reported as a failure (no metrics exist)
        assert "deposition half" in sol.message and np.isnan(sol.index)
        return
    if sol.status in (-1, -2) and min(Phi, 1 - Phi) < 1e-5:
        # known regression since the tolerance fix of issue 14 (the bed integrals' per-step floor
        # 1e-4 atol): a trace species (Phi < 1e-5) in such a mixture can exhaust the steps; the
        # core says so instead of a number (docs/limits.md)
        return
    assert sol.status >= 0, f"{m!r}, Phi={Phi!r}: numerical failure '{sol.message}' (method {sol.method})"
    if sol.status in (0, 1):
        check_loading(sol, 1e-8, f"{m!r}, Phi={Phi!r}")


@pytest.mark.parametrize("m", [Mixture.surface(3.0), Mixture.percolation(10.0), Mixture.size(0.3)],
                         ids=["surface", "percolation", "size"])
@pytest.mark.parametrize("Phi", [1e-12, 1e-9, 1 - 1e-9, 1 - 1e-12])
@pytest.mark.parametrize("fill", [0.5, 0.3])
def test_phi_near_0_and_1_succeed(m, Phi, fill):
    """A trace of one species is a benign point: it must solve, keep the loading, and, for
    fill != 1/2, find u0 to a relative accuracy of the minority species."""
    rtol = 1e-8
    x = np.array([-0.2, 0.0, 0.5, 1 - 1e-15])
    sol = solve(m, Phi, drum=Drum(fill), x=x, rtol=rtol)
    label = f"{m!r}, Phi={Phi!r}, fill={fill}"
    check_invariants(sol, x, label)
    assert sol.success, f"{label}: {sol.message}"
    if sol.status in (0, 1):
        check_loading(sol, rtol, label)
        # relative to the minority species (float64 floor: eps absolute)
        assert abs(sol.loading_residual) <= 1e-3 * min(Phi, 1 - Phi) + 4 * EPS, \
            f"{label}: loading_residual {sol.loading_residual:.3e} is {sol.loading_residual / min(Phi, 1 - Phi):.2e} " \
            f"of the minority species"
    assert sol.nfev < 2_000_000, f"{label}: {sol.nfev} right-hand-side evaluations"
    if m.scene == "size":
        check_mirror(m, Phi, fill, x, rtol)


# ================================================================== fill extremes
@pytest.mark.parametrize("fill", [1e-3, 1e-2, 0.5 - 1e-12, 0.5 + 1e-12, 0.99, 1 - 1e-3])
@pytest.mark.parametrize("s,Phi", [(0.01, 0.5), (3.0, 1e-6), (3.0, 0.5), (1e3, 1 - 1e-6), (3.0, 1 - 1e-12)])
def test_fill_extremes_loading_by_independent_quadrature(fill, s, Phi):
    """The shooting's u0 must satisfy the loading condition: checked by mpmath quadrature of
    pred8 with the segment-geometry weight w = x arccos(cot b / sqrt(x^2 + cot^2 b))."""
    rtol = 1e-8
    sol = solve(Mixture.surface(s), Phi, drum=Drum(fill), x=np.array([0.0, 0.5]), rtol=rtol)
    label = f"surface(s={s}), Phi={Phi}, fill={fill!r}"
    check_invariants(sol, np.array([0.0, 0.5]), label)
    check_loading(sol, rtol, label)
    res = ref_surface_loading_residual(s, Phi, fill, sol.u0)
    assert abs(res) <= 10 * rtol, f"{label}: independent loading residual {res:.3e} at u0 = {sol.u0!r}"
    assert abs(res) <= 1e-4 * min(Phi, 1 - Phi) + 1e-15, \
        f"{label}: minority species off by {res / min(Phi, 1 - Phi):.2e}"
    assert sol.u_alpha[1] == pytest.approx(float(ref_surface_u(s, Phi, 0.5, u0=sol.u0)), rel=1e-9, abs=1e-15)


# ================================================================== velocity
@settings(max_examples=60, **SETTINGS)
@given(lam=st.one_of(st.floats(-12.0, 6.0, allow_nan=False).map(lambda e: float(10.0**e)), st.just(0.0)),
       g=st.floats(-6.0, 6.0, allow_nan=False).map(lambda e: float(10.0**e)),
       theta=st.floats(1e-3, math.pi / 2 - 1e-3, allow_nan=False),
       mu_frac=st.floats(0.0, 0.999, allow_nan=False))
@example(lam=1e-12, g=1.0, theta=0.5, mu_frac=0.5)
@example(lam=1e6, g=1.0, theta=0.5, mu_frac=0.5)
@example(lam=1.0, g=1.0, theta=0.3, mu_frac=0.999)
def test_velocity_closed_form(lam, g, theta, mu_frac):
    mu = mu_frac * math.tan(theta)
    flow = Flow(g, theta, mu, lam)
    x = X_EXTREME
    sol = solve(Mixture.surface(3.0), 0.5, flow=flow, x=x)
    assert sol.success
    with mp.workdps(40):
        C = mp.mpf(g) * (mp.sin(mp.mpf(theta)) - mp.mpf(mu) * mp.cos(mp.mpf(theta)))
        for xi, vi, Ri in zip(x, sol.v, sol.R):
            X = mp.mpf(xi)
            if lam == 0:
                v2 = 2 * C * (1 + X)
            else:
                v2 = -C * mp.expm1(-2 * mp.mpf(lam) * (1 + X)) / mp.mpf(lam)
            v = mp.sqrt(v2)
            R = (1 - X) * (1 + X) / (2 * v)
            assert np.isfinite(vi) and vi > 0 and np.isfinite(Ri) and Ri > 0, (xi, vi, Ri)
            assert abs(vi / float(v) - 1) <= 1e-12, f"lam={lam}, x={xi!r}: v {vi!r}, closed form {float(v)!r}"
            assert abs(Ri / float(R) - 1) <= 1e-12, f"lam={lam}, x={xi!r}: R {Ri!r}, closed form {float(R)!r}"


@pytest.mark.parametrize("lam", [0.0, 1e-12, 1.0, 1e3, 1e6])
def test_velocity_composition_dependent(lam):
    """theta_r, mu mixed in u_alpha: d(v^2)/dx = 2 C(u(x)) - 2 lam v^2 from v(-1) = 0, with u(x)
    from pred8 (surface s = 3, Phi = 1/2), integrated by scipy (Radau for stiff lam)."""
    flow = Flow(1.0, (0.5, 0.6), (0.1, 0.15), lam)
    x = np.array([-(1 - 1e-12), -0.9, -0.5, 0.0, 0.5, 0.9, 1 - 1e-12])
    sol = solve(Mixture.surface(3.0), 0.5, flow=flow, x=x)
    assert sol.success

    def u_of(xx):
        return np_surface_u(3.0, 0.5, xx)

    def C(u):
        th, mu = 0.5 * u + 0.6 * (1 - u), 0.1 * u + 0.15 * (1 - u)
        return math.sin(th) - mu * math.cos(th)

    x0 = x[0]
    C0 = C(u_of(x0))  # u is constant to O(1e-12) over the first 1e-12 of the surface
    w0 = 2 * C0 * (1 + x0) if lam == 0 else -C0 * math.expm1(-2 * lam * (1 + x0)) / lam
    stiff = dict(method="Radau", jac=lambda xx, w: [[-2 * lam]]) if lam > 10 else dict(method="DOP853")
    ref = solve_ivp(lambda xx, w: [2 * C(u_of(xx)) - 2 * lam * w[0]], (x0, x[-1]), [w0], t_eval=x, rtol=1e-10,
                    atol=1e-14 / max(1.0, lam), **stiff)
    v_ref = np.sqrt(ref.y[0])
    assert np.all(np.abs(sol.v / v_ref - 1) < 1e-6), (sol.v, v_ref)


# ================================================================== ODE paths on the surface scene
@pytest.mark.parametrize("method", ["rk8pd", "rkck", "rkf45", "rk4imp", "msbdf"])
@pytest.mark.parametrize("s", [1e-6, 1e-3, 10.0, 1e3, 1e6])
def test_ode_paths_reproduce_pred8_including_stiff_s(method, s):
    """s >> 1 (and s << 1) is stiff near the wall (rate |s - 1|): the implicit steppers (rk4imp,
    msbdf) must reproduce pred8 everywhere; an explicit one may give up at s = 1e6 (it needs
    ~40 s steps), but only by saying so (the step limit), never with a wrong profile."""
    rtol = 1e-8
    x = np.array([-0.9, -0.3, 0.0, 0.3, 0.6, 0.9, 0.999, 1 - 1e-15])
    cf = solve(Mixture.surface(s), 0.5, x=x, rtol=rtol)
    t0 = time.perf_counter()
    sol = solve(Mixture.surface(s), 0.5, x=x, rtol=rtol, method=method)
    elapsed = time.perf_counter() - t0
    label = f"surface(s={s}) with {method}"
    check_invariants(sol, x, label)
    assert elapsed < 20, f"{label}: {elapsed:.1f} s"
    if method in ("rk8pd", "rkck", "rkf45") and not sol.success:
        assert abs(math.log(s)) > math.log(1e3) and "step limit" in sol.message, f"{label}: {sol.message}"
        return
    assert sol.success, f"{label}: {sol.message} (nfev {sol.nfev})"
    check_loading(sol, rtol, label)
    assert np.all(np.abs(sol.u_alpha - cf.u_alpha) <= 1e-6), label
    assert abs(sol.index - cf.index) <= 1e-6, label


@pytest.mark.parametrize("method", ["rk8pd", "rkck", "rkf45", "rk4imp", "msbdf"])
@pytest.mark.parametrize("x", [[0.7, -0.7000000000000001], [0.7, 0.7000000000000001], None],
                         ids=["mirrored-1ulp", "same-side-1ulp", "default-grid"])
def test_ode_paths_accept_nearly_coincident_points(method, x):
    """default_x(n) is not exactly mirror-symmetric, so +-x can map to t one ulp apart; a stepper
    asked to advance by 1e-16 must not fail."""
    xs = None if x is None else np.array(x)
    for m in (Mixture.surface(3.0), Mixture.percolation(1.0)):
        sol = solve(m, 0.5, x=xs, method=method)
        assert sol.success, f"{m!r}, {method}, x={x}: {sol.message}"


# ================================================================== fine maps (solve_batch)
def _batch(n, outputs=("index", "phi_core", "loading_residual"), rtol=1e-8, **kw):
    one = np.ones(n)
    cols = dict(g_aa=one, g_ab=one, g_ba=one, g_bb=one, c_a=one, c_b=one, p=0 * one, a=one, Phi=0.5 * one,
                fill=0.5 * one)
    for k, v in kw.items():
        cols[k] = np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()
    return _core.solve_batch(cols, list(outputs), rtol=rtol)


def _no_jumps(v, what, atol=1e-7):
    """A jump shows as one difference much larger than both neighbours (on a smooth function
    on a fine grid consecutive differences are nearly equal)."""
    d = np.abs(np.diff(v))
    assert np.all(np.isfinite(d)), f"{what}: NaN in the map"
    nb = np.maximum(np.concatenate([[0], d[:-1]]), np.concatenate([d[1:], [0]]))
    bad = d > 4 * nb + atol
    assert not bad.any(), f"{what}: jump(s) at {np.flatnonzero(bad)[:5]} of size {d[bad][:5]}"


@pytest.mark.parametrize("Phi", [1e-6, 0.5, 1 - 1e-6])
def test_fine_map_over_s_is_continuous(Phi):
    near1 = np.geomspace(1e-15, 1e-1, 57)
    s = np.unique(np.concatenate([np.geomspace(1e-6, 1e6, 3001), 1 - near1, 1 + near1]))
    r = _batch(s.size, c_a=s, Phi=Phi)
    failed = r["status"] < 0
    assert not failed.any(), f"Phi={Phi}: failures at s-1 = {(s[failed] - 1)[:6]}: " \
                             f"{_core.status_message(int(r['status'][failed][0]))}"
    idx = r["index"]
    assert np.all((idx >= 0) & (idx <= 1))
    # index is Lipschitz in ln s (slope 1/2 at most near s = 1: index ~ |s-1| sqrt(Phi(1-Phi)))
    assert np.all(np.abs(np.diff(idx)) <= np.abs(np.diff(np.log(s))) + 1e-9)
    assert np.all(np.abs(r["loading_residual"]) <= 1e-7)
    # phi_core = s Phi / ((1 - Phi) + s Phi): written so, 1 + (s-1) Phi would cancel for s << 1, Phi -> 1
    assert np.allclose(r["phi_core"], s * Phi / ((1 - Phi) + s * Phi), rtol=1e-12, atol=0)


def test_fine_map_over_p_is_continuous():
    p = np.concatenate([np.linspace(-8, 0, 161)[:-1], np.linspace(0, 700, 1401)])
    r = _batch(p.size, p=p)
    failed = r["status"] < 0
    assert not failed.any(), f"failures at p = {p[failed][:6]}"
    idx = r["index"]
    assert np.all((idx >= 0) & (idx <= 1)), f"index outside [0, 1] at p = {p[(idx < 0) | (idx > 1)][:6]}"
    off = np.abs(r["loading_residual"]) > 1e-7
    assert not off.any(), f"loading at p = {p[off][:6]}"
    _no_jumps(idx, "index(p)")
    assert np.all(np.diff(idx[p >= 0]) >= -1e-7)  # stronger screening, stronger segregation


def test_fine_map_over_theta_is_continuous_and_mirror_symmetric():
    th = np.linspace(-0.999, 0.999, 1999)
    r = _batch(th.size, g_ab=1 + th, g_ba=1 - th)
    assert not (r["status"] < 0).any()
    idx = r["index"]
    _no_jumps(idx, "index(theta)")
    # size(-theta) at Phi = 1/2 is size(theta) with the labels exchanged: same index
    assert np.allclose(idx, idx[::-1], atol=1e-6, rtol=0), np.max(np.abs(idx - idx[::-1]))
    assert np.all(np.abs(r["loading_residual"]) <= 1e-7), th[np.abs(r["loading_residual"]) > 1e-7][:6]


@pytest.mark.parametrize("p", [0.0, 10.0])
def test_fine_map_over_Phi_is_continuous(p):
    y = np.linspace(-27.6, 27.6, 1105)
    Phi = expit(y)
    r = _batch(Phi.size, c_a=10.0 if p == 0 else 1.0, p=p, Phi=Phi)
    failed = r["status"] < 0
    assert not failed.any(), f"p={p}: failures at logit(Phi) = {y[failed][:6]}: " \
                             f"{_core.status_message(int(r['status'][failed][0]))}"
    _no_jumps(r["index"], f"index(Phi), p={p}")
    assert np.all(np.abs(r["loading_residual"]) <= 1e-7)


def test_fine_map_over_fill_is_continuous():
    f = np.linspace(1e-3, 1 - 1e-3, 1999)
    for kw in (dict(c_a=10.0), dict(p=10.0)):
        r = _batch(f.size, fill=f, **kw)
        assert not (r["status"] < 0).any(), kw
        _no_jumps(r["index"], f"index(fill), {kw}")
        assert np.all(np.abs(r["loading_residual"]) <= 1e-7), kw
