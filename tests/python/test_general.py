"""General closure (e16, e17, final3, final4; MODEL.md section 2) for unequal amplification.

Checks, at the profile drumseg returns:
  (B)  a [F Q - (1-F) P] + q = 0,           (final3 with pred2, q = 2x/(1-x^2) = x/(vR))
  (A)  Gamma_a phi_b - Gamma_b phi_a = 0,   (final4 / final3)
       Gamma_i/(vR) = a [F phi_i S_i - (1-F) c_i m_i u_i],
and compares the profile with an independent scipy integration of pred7 (du/dt = u - phi in
t = -ln(1-x^2)) whose closure is a bracketed brentq root of E(phi) (drumseg.references.closure.GeneralClosure),
with no root-selection logic: for q > -a min(S_a, S_b) and 0 < u < 1, E(0) < 0 < E(1) and E
is (at most) quadratic, so the root in (0, 1) is unique. In particular on the whole
deposition half (q > 0) the closure always has exactly one root in [0, 1].
"""

import math

import numpy as np
import pytest

import drumseg
from drumseg import _core
from drumseg.references.closure import GeneralClosure
from drumseg.references.coordinates import np_t_of_x

MIXTURES = {
    "A": dict(gamma_a=((1.2, 0.7), (0.9, 1.5)), gamma_c=(1.3, 0.8), p=0.5, a=1.7),
    "B": dict(gamma_a=((0.8, 1.3), (1.1, 0.6)), gamma_c=(0.9, 1.4), p=-1.0, a=0.8),
    "C": dict(gamma_a=((1.0, 1.5), (0.5, 1.0)), gamma_c=(2.0, 1.0), p=2.0, a=1.0),
    "D": dict(gamma_a=((1.0, 1.1), (0.9, 1.0)), gamma_c=(1.0, 1.0), p=0.0, a=1.0),
}
PHIS = [0.35, 0.8]
XS = drumseg.default_x(81)
_cache = {}


def _solve(name, Phi):
    key = (name, Phi)
    if key not in _cache:
        kw = MIXTURES[name]
        sol = drumseg.solve(drumseg.Mixture(**kw), Phi, x=XS, rtol=1e-11)
        ref = GeneralClosure(kw["gamma_a"], kw["gamma_c"], kw["p"], kw["a"])
        u_ref = np.empty_like(XS)
        for side in (+1, -1):
            m = XS >= 0 if side > 0 else XS < 0
            u_ref[m] = ref.profile(Phi, side, np_t_of_x(XS[m]))
        _cache[key] = (sol, ref, u_ref)
    return _cache[key]


PARAMS = [(n, P) for n in MIXTURES for P in PHIS]
IDS = [f"{n}-Phi={P}" for n, P in PARAMS]


@pytest.mark.parametrize("name,Phi", PARAMS, ids=IDS)
def test_residuals_of_final3_final4_vanish(name, Phi):
    """(A) and (B) at (sol.u_alpha, sol.phi_alpha, sol.F), scaled by the size of their terms,
    are below 1e-10 wherever the profile is finite (observed <= 1e-14)."""
    sol, ref, _ = _solve(name, Phi)
    q = 2 * XS / ((1 - XS) * (1 + XS))
    finite = np.isfinite(sol.phi_alpha)
    assert finite.sum() > 20
    for u, phi, F, qq in zip(sol.u_alpha[finite], sol.phi_alpha[finite], sol.F[finite], q[finite]):
        rB, rA = ref.residuals(u, phi, F, qq)
        assert abs(rB) < 1e-10 and abs(rA) < 1e-10, (u, phi, F, qq, rB, rA)
        assert F == pytest.approx(ref.F(phi, u, qq), rel=1e-12, abs=1e-14)
        assert phi == pytest.approx(ref.phi(u, qq), rel=1e-10, abs=1e-13)
    # validity band (MODEL.md 2): valid exactly where 0 < F < 1
    np.testing.assert_array_equal(sol.valid[finite], (sol.F[finite] > 0) & (sol.F[finite] < 1))
    assert not np.any(sol.valid[~finite])


@pytest.mark.parametrize("name,Phi", PARAMS, ids=IDS)
def test_deposition_half_always_has_a_root(name, Phi):
    """On the deposition half q > 0, so E(0) = -(a S_b + q) c_a m_a u < 0 < E(1) = (a S_a + q)
    c_b (1-u) for 0 < u < 1, and at u in {0, 1} the root is phi = u: the closure never breaks
    there, the profile must be finite up to the wall, and the bed metrics (integrals over the
    deposition half) must be meaningful: index in [0, 1] and, at half fill, a loading residual
    at the level of the requested tolerance (MODEL.md section 4: u0 = Phi satisfies it exactly)."""
    sol, _, u_ref = _solve(name, Phi)
    dep = XS > 0
    assert np.all(np.isfinite(u_ref[dep]))  # the reference never loses the root there
    bad = dep & ~np.isfinite(sol.phi_alpha)
    assert not bad.any(), f"NaN on the deposition half from x = {XS[bad].min():.6g}: {sol.message}"
    assert 0 < sol.index <= 1
    assert abs(sol.loading_residual) < 1e-6, sol.loading_residual


@pytest.mark.parametrize("name,Phi", PARAMS, ids=IDS)
def test_profile_matches_independent_integration(name, Phi):
    """pred7 with the general closure on both halves vs scipy + brentq: |du| <= 1e-9 where both
    are finite (rtol 1e-11; observed <= 1e-11), and the core is finite exactly where the
    reference closure keeps its root (the erosion-half break point agrees)."""
    sol, _, u_ref = _solve(name, Phi)
    both = np.isfinite(sol.u_alpha) & np.isfinite(u_ref)
    np.testing.assert_allclose(sol.u_alpha[both], u_ref[both], atol=1e-9, rtol=0)
    np.testing.assert_array_equal(np.isfinite(sol.phi_alpha), np.isfinite(u_ref))


def test_E_is_quadratic_not_cubic():
    """MODEL.md calls (A)x(aQ+q) a cubic in phi; Q is linear in phi and P does not involve phi,
    so E(phi) = (aP - q) phi (1-phi) (S_a - S_b) - (aQ + q)(c_a m_a u (1-phi) - c_b (1-u) phi)
    is quadratic: its third finite difference vanishes to rounding (and its second does not).
    The core's root of that quadratic is a root of E."""
    rng = np.random.default_rng(99)
    n_curved = 0
    for _ in range(200):
        g = rng.uniform(0.2, 3.0, 4)
        c = rng.uniform(0.2, 3.0, 2)
        p, a = rng.uniform(-3, 3), rng.uniform(0.3, 3)
        u, q = rng.uniform(0.01, 0.99), rng.uniform(-0.5, 20.0)
        ref = GeneralClosure(((g[0], g[1]), (g[2], g[3])), tuple(c), p, a)
        h = 0.25
        E = [ref.E(k * h, u, q) for k in range(4)]
        scale = max(abs(e) for e in E)
        d3 = E[3] - 3 * E[2] + 3 * E[1] - E[0]
        assert abs(d3) <= 1e-13 * scale
        d2 = E[2] - 2 * E[1] + E[0]
        n_curved += abs(d2) > 1e-6 * scale
        mix = _core.Mixture(g[0], g[1], g[2], g[3], c[0], c[1], p=p, a=a)
        cp = _core.closure_at(mix, u, q)
        phi_ref = ref.phi(u, q)
        if math.isfinite(phi_ref):
            assert cp["exists"]
            assert cp["phi"] == pytest.approx(phi_ref, rel=1e-10, abs=1e-13)
            dE = abs(ref.E(cp["phi"], u, q))
            assert dE <= 1e-12 * scale
    assert n_curved > 150  # genuinely quadratic, not linear


def test_du_dt_consistent_along_profile():
    """pred7 in t along the returned profile: central differences of u(t) match u - phi
    (x on a fine grid of the deposition half, mixture A)."""
    kw = MIXTURES["A"]
    t = np.linspace(0.2, 6.0, 59)
    h = 1e-4
    tt = np.concatenate([t - h, t, t + h])
    x = np.sqrt(-np.expm1(-tt))
    sol = drumseg.solve(drumseg.Mixture(**kw), 0.35, x=x, rtol=1e-12)
    n = len(t)
    um, u0, up = sol.u_alpha[:n], sol.u_alpha[n:2 * n], sol.u_alpha[2 * n:]
    dudt = (up - um) / (2 * h)
    np.testing.assert_allclose(dudt, u0 - sol.phi_alpha[n:2 * n], atol=1e-6, rtol=0)
