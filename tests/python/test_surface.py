"""Surface-property scene (pred8) against an independent mpmath solution of the closed form.

pred8:  phi = s u / (1 + (s-1) u)   and   u / (1-u)^s = C1 (1 - x^2)^(s-1),
C1 = Phi / (1-Phi)^s at half fill (u0 = Phi, MODEL.md section 4). The reference solves the
second relation at 40 digits in logit space (drumseg.references.pred8.mp_pred8_logit), for the exact binary
value of each x, so points within 1e-12 of +-1 are resolved.
"""

import math

import numpy as np
import pytest

import drumseg
from drumseg.references.pred8 import mp_index_half_fill, mp_surface_u


def _random_cases(n=60, seed=20240611):
    rng = np.random.default_rng(seed)
    cases = []
    for _ in range(n):
        s = float(np.exp(rng.uniform(math.log(0.05), math.log(50.0))))
        Phi = float(rng.uniform(0.02, 0.98))
        xs = [
            float(rng.uniform(-1, 1)),
            float(rng.uniform(0, 1)),             # deposition half
            -float(rng.uniform(0, 1)),            # erosion half
            1.0 - 1e-12 * float(rng.uniform(0.1, 1)),   # within 1e-12 of +1
            -1.0 + 1e-12 * float(rng.uniform(0.1, 1)),  # within 1e-12 of -1
            1.0 - 10.0 ** float(rng.uniform(-12, -1)),
            0.0,
        ]
        cases.append((s, Phi, xs))
    return cases


CASES = _random_cases()


@pytest.mark.parametrize("s,Phi,xs", CASES, ids=[f"s={c[0]:.3g}-Phi={c[1]:.2f}" for c in CASES])
def test_pred8_profile_matches_mpmath(s, Phi, xs):
    """pred8 (both relations) at random (s, Phi, x), both halves and x within 1e-12 of +-1.

    Absolute error <= 1e-10 on u_alpha and phi_alpha; for tiny u (u_ref < 1/2, not
    underflowed) also relative error <= 1e-9, since an absolute bound says nothing there.
    Observed: absolute <= 2e-15, relative <= 1e-13.
    """
    sol = drumseg.solve(drumseg.Mixture.surface(s), Phi, x=np.array(xs))
    assert sol.success, sol.message
    assert sol.method == "closed-form"
    for j, x in enumerate(xs):
        u, phi = mp_surface_u(s, Phi, x)
        assert abs(sol.u_alpha[j] - float(u)) <= 1e-10, (x, sol.u_alpha[j], u)
        assert abs(sol.phi_alpha[j] - float(phi)) <= 1e-10, (x, sol.phi_alpha[j], phi)
        if 1e-300 < u < 0.5:
            assert abs(sol.u_alpha[j] - float(u)) <= 1e-9 * float(u), (x, sol.u_alpha[j], u)
            assert abs(sol.phi_alpha[j] - float(phi)) <= 1e-9 * float(phi), (x, sol.phi_alpha[j], phi)
    # pred8 is even in x: phi(-x) = phi(x)
    sym = drumseg.solve(drumseg.Mixture.surface(s), Phi, x=-np.array(xs))
    np.testing.assert_allclose(sym.u_alpha, sol.u_alpha, rtol=1e-14, atol=1e-300)


INDEX_CASES = [(1.5, 0.3), (10.0, 0.3), (0.2, 0.7), (50.0, 0.05), (0.05, 0.5), (1.01, 0.5), (3.0, 0.9)]


@pytest.mark.parametrize("s,Phi", INDEX_CASES)
def test_index_and_lacey_match_mpmath_quadrature(s, Phi):
    """index (MODEL.md 7) from mpmath.quad of the pred8 closed form, at rtol = 1e-9.

    Tolerance: relative 10*rtol = 1e-8 on index (the core's bed quadrature asks for
    1e-2*rtol); lacey = 1 - index^2 to the same absolute accuracy. Observed: <= 1e-14.
    """
    rtol = 1e-9
    ref = mp_index_half_fill(s, Phi)
    sol = drumseg.solve(drumseg.Mixture.surface(s), Phi, x=[0.25], rtol=rtol)
    assert sol.success, sol.message
    assert abs(sol.index - float(ref)) <= 10 * rtol * float(ref), (sol.index, ref)
    assert abs(sol.lacey - float(1 - ref**2)) <= 10 * rtol, (sol.lacey, 1 - ref**2)
    assert abs(sol.lacey - (1 - sol.index**2)) <= 1e-15
    assert sol.loading_residual == pytest.approx(0.0, abs=1e-12)
    assert sol.u0 == Phi  # half fill: u0 = Phi exactly (MODEL.md section 4)


@pytest.mark.parametrize("s", [0.05, 0.3, 0.9, 1.1, 1.5, 10.0, 50.0])
@pytest.mark.parametrize("Phi", [0.05, 0.3, 0.5, 0.8])
def test_phi_core_and_phi_wall_limits(s, Phi):
    """phi_core = s Phi / (1 + (s-1) Phi) (pred8 at x -> 0 with u0 = Phi);
    phi_wall = lim_{x->1} phi: 0 for s > 1 (u -> 0 as (1-x^2)^(s-1)), 1 for s < 1."""
    sol = drumseg.solve(drumseg.Mixture.surface(s), Phi, x=[0.5])
    assert sol.phi_core == pytest.approx(s * Phi / (1 + (s - 1) * Phi), rel=1e-14, abs=0)
    expected_wall = 0.0 if s > 1 else 1.0
    assert sol.phi_wall == pytest.approx(expected_wall, abs=1e-12)


@pytest.mark.parametrize("s", [1.5, 10.0])
def test_rougher_species_is_rich_in_the_core(s):
    """Physical direction of pred8: the rougher species (s > 1, captured more easily) is
    concentrated in the core (x near 0) and depleted at the ends; s -> 1/s swaps roles."""
    Phi = 0.4
    x = np.linspace(0.0, 0.999, 200)
    rough = drumseg.solve(drumseg.Mixture.surface(s), Phi, x=x)
    assert rough.phi_core > Phi
    assert np.all(np.diff(rough.phi_alpha) < 0)  # phi decreases from the core to the wall
    assert np.all(np.diff(rough.u_alpha) < 0)
    assert rough.phi_alpha[-1] < Phi
    smooth = drumseg.solve(drumseg.Mixture.surface(1 / s), Phi, x=x)
    assert smooth.phi_core < Phi
    assert np.all(np.diff(smooth.phi_alpha) > 0)
    # swapping species (alpha <-> beta, s -> 1/s, Phi -> 1-Phi) maps one profile onto the other
    swapped = drumseg.solve(drumseg.Mixture.surface(1 / s), 1 - Phi, x=x)
    np.testing.assert_allclose(1 - swapped.phi_alpha, rough.phi_alpha, atol=1e-13)
