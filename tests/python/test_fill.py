"""Fill level: geometry, the loading condition (load, corrected by MODEL.md erratum 2) and the
shooting for u0 (MODEL.md section 4).

f = (beta - sin beta cos beta)/pi; a streamline leaving the surface at x has weight
w(x) = x arccos(cot beta / sqrt(x^2 + cot^2 beta)) and the loading condition is
    int_0^1 phi_alpha(x) w(x) dx = Phi int_0^1 w(x) dx.
References: beta by mpmath bisection, the integrals by mpmath.quad (surface scene, pred8 with
C1 from the returned u0), and a scipy shooting (brentq on u0 of solve_ivp + loading integral)
for the percolation scene.
"""

import math

import mpmath as mp
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import drumseg
from drumseg.references.geometry import mp_geometry, mp_weight
from drumseg.references.percolation import perc_phi_scalar
from drumseg.references.pred8 import mp_surface_bed_integrals

FILLS = [0.05, 0.3, 0.7, 0.95]


@pytest.mark.parametrize("f", [0.01, 0.05, 0.3, 0.5, 0.5 + 1e-9, 0.7, 0.95, 0.99])
def test_geometry_against_segment_area(f):
    """Drum(f).geometry(): beta from f, bed = R^2 (beta - sin beta cos beta) with R = 1/sin beta,
    dead core pi cot^2 beta for f > 1/2, circulating = bed - dead = 2 int_0^1 w dx.

    cot beta is compared in absolute terms (1e-14): near f = 1/2 it is ~1e-9 and computing it
    from beta in double has an inherent absolute error ~1e-16 (relative ~1e-8 there)."""
    g = drumseg.Drum(f).geometry()
    with mp.workdps(30):
        ref = mp_geometry(f)
        circ = 2 * mp.quad(mp_weight(ref["beta"]), [0, 0.5, 1])
        assert abs(circ - ref["area_circ"]) < mp.mpf(10) ** -25  # the reference is consistent
        assert ref["area_bed"] == pytest.approx(float(mp.pi * f / mp.sin(ref["beta"]) ** 2), rel=1e-25)
    assert g["beta"] == pytest.approx(float(ref["beta"]), rel=1e-14, abs=0)
    assert g["cot_beta"] == pytest.approx(float(ref["cot_beta"]), rel=1e-13, abs=1e-14)
    for k in ("area_bed", "area_circ"):
        assert g[k] == pytest.approx(float(ref[k]), rel=1e-13, abs=0), k
    assert g["area_dead"] == pytest.approx(float(ref["area_dead"]), rel=1e-13, abs=1e-15)
    if f <= 0.5:
        assert g["area_dead"] == 0.0


@pytest.mark.parametrize("s,Phi,f", [(10.0, 0.3, f) for f in FILLS] + [(0.3, 0.6, 0.05), (0.3, 0.6, 0.95)])
def test_surface_loading_condition_holds(s, Phi, f):
    """Surface scene (pred8) at fill f: with C1 from the returned u0, the mpmath loading integral
    satisfies (load) to 1e-10 at rtol = 1e-10, loading_residual is below 1e-10, and index (whole
    bed, dead core at Phi, MODEL.md 7) matches mpmath to 1e-8 relative. Observed: ~1e-16 and
    ~2e-16 (index)."""
    rtol = 1e-10
    sol = drumseg.solve(drumseg.Mixture.surface(s), Phi, drum=drumseg.Drum(f), x=[0.3], rtol=rtol)
    assert sol.success, sol.message
    L, W, V = mp_surface_bed_integrals(s, sol.u0, f, Phi)
    assert abs(float(L / W) - Phi) <= 1e-10
    assert abs(sol.loading_residual) <= 1e-10
    bed = mp_geometry(f)["area_bed"]
    index = math.sqrt(float(V / bed) / (Phi * (1 - Phi)))
    assert sol.index == pytest.approx(index, rel=1e-8, abs=0)
    # away from half fill the weights differ from x, so the shooting must have moved u0 off Phi
    assert abs(sol.u0 - Phi) > 1e-4


@pytest.mark.parametrize("s,Phi", [(10.0, 0.3)])
def test_surface_shooting_reproduces_half_fill_identity(s, Phi):
    """At f = 1/2 the loading gives u0 = Phi exactly (final2 integrated over the deposition
    half). The public API takes that fast path at f = 0.5 itself, so the shooting is exercised
    at f = 0.5 +- 1e-9, where u0 must be within 1e-7 of Phi (observed 3.6e-10, linear in the
    offset); f = 0.5 returns Phi exactly."""
    for f in (0.5 - 1e-9, 0.5 + 1e-9):
        sol = drumseg.solve(drumseg.Mixture.surface(s), Phi, drum=drumseg.Drum(f), x=[0.3], rtol=1e-10)
        assert sol.success, sol.message
        assert abs(sol.u0 - Phi) < 1e-7
        L, W, _ = mp_surface_bed_integrals(s, sol.u0, f, Phi)
        assert abs(float(L / W) - Phi) <= 1e-10
    assert drumseg.solve(drumseg.Mixture.surface(s), Phi, x=[0.3]).u0 == Phi


def percolation_u0_reference(p, Phi, f):
    """Shooting: brentq on logit(u0) of [int_0^1 phi w dx / int_0^1 w dx - Phi], the integral
    carried along pred7 in t (x dx = e^{-t} dt/2) by solve_ivp (DOP853, rtol 1e-12)."""
    with mp.workdps(30):
        beta = mp_geometry(f)["beta"]
        cb = float(mp.cos(beta) / mp.sin(beta))
        W = float(mp.quad(mp_weight(beta), [0, 1]))

    def excess(y0):
        u0 = 1 / (1 + math.exp(-y0))

        def rhs(t, y):
            ph = perc_phi_scalar(y[0], p)
            x = math.sqrt(-math.expm1(-t))
            return [y[0] - ph, ph * math.acos(cb / math.sqrt(x * x + cb * cb)) * math.exp(-t) / 2]

        r = solve_ivp(rhs, (0.0, 40.0), [u0, 0.0], method="DOP853", rtol=1e-12, atol=1e-15)
        return r.y[1, -1] / W - Phi

    y_Phi = math.log(Phi / (1 - Phi))
    y = brentq(excess, y_Phi - 3, y_Phi + 3, xtol=1e-13, rtol=1e-14)
    return 1 / (1 + math.exp(-y))


@pytest.mark.parametrize(
    "p,Phi,f", [(5.0, 0.3, f) for f in FILLS + [0.5 + 1e-9]] + [(-2.0, 0.6, 0.3), (-2.0, 0.6, 0.5 - 1e-9)])
def test_percolation_shooting_matches_scipy(p, Phi, f):
    """Percolation scene (ODE path) at fill f: sol.u0 against an independent scipy shooting,
    tolerance 1e-7 at rtol = 1e-10 (observed <= 6e-14; an earlier build 3.4e-10). At
    f = 0.5 +- 1e-9 both must give u0 -> Phi (the half-fill identity; this also validates the
    reference shooting)."""
    ref = percolation_u0_reference(p, Phi, f)
    sol = drumseg.solve(drumseg.Mixture.percolation(p), Phi, drum=drumseg.Drum(f), x=[0.3], rtol=1e-10)
    assert sol.success, sol.message
    assert abs(sol.u0 - ref) <= 1e-7, (sol.u0, ref)
    assert abs(sol.loading_residual) <= 1e-8
    if abs(f - 0.5) < 1e-6:
        assert abs(ref - Phi) < 1e-7 and abs(sol.u0 - Phi) < 1e-7
