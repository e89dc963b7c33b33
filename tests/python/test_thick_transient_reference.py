"""The thick-layer transient reference (drumseg.references.thick_transient) and the core's transient
(`drumseg._core.thick_evolve`) against it.

Every expected value is independent of the code checked: Lambda = 0 keeps c = Phi exactly; the
alpha inventory is a conservation identity; the long-time state is the steady reference
(references/thick.py, a Newton solve of the steady equations, no time stepping); the delay line's
interpolation is exact for cubics (a closed form); the bed first releases what it held (THICK_LAYER.md
3: a pure delay, closed form at short times); the time error falls with rtol; the right-hand side is
thick.py's cell balance. The core is compared within the two solvers' joint grid error, estimated by
refinement as tests/python/test_thick_vs_reference.py does for the steady state.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from drumseg.references.refinement import grid_error, observed_order
from drumseg.references.thick import _residual_and_jacobian, thick_reference
from drumseg.references.thick_transient import DepositHistory, thick_transient_reference, transient_problem

GRID = dict(nx=24, neta=8)  # coarse: each run well under a second or two
DEM = (0.36, 0.458, 11.4, 0.5, 0.5034)  # eps, Lambda, Pe, Phi, fill of the shared DEM run's fit


def _bed(sol) -> np.ndarray:
    """Every band's composition at every output (labelled and unlabelled)."""
    return np.c_[sol["phi_alpha"], sol["phi_inner"]]


def _zero_mean_profile(p, Phi: float, amplitude: float) -> np.ndarray:
    """A bed start phi0 (one value per band) whose bed mean, dead core at Phi, is Phi."""
    A = p.coef.bed_area
    shape = np.cos(3.0 * np.linspace(0.0, math.pi, A.size))
    shape -= (A @ shape) / A.sum()  # the core holds no perturbation: zero mean over the bands alone
    return Phi + amplitude * shape / np.max(np.abs(shape))


# ---- exact properties ---------------------------------------------------------------------------

@pytest.mark.parametrize("eps, fill, Phi", [(0.2, 0.3, 0.3), (0.3, 0.7, 0.6)])
def test_lambda_zero_stays_uniform(eps, fill, Phi):
    sol = thick_transient_reference(eps, 0.0, 5.0, Phi, fill, 1.0, n_out=5, rtol=1e-4, **GRID)
    assert sol["success"], sol["message"]
    assert np.max(np.abs(_bed(sol) - Phi)) < 1e-12
    assert np.max(np.abs(sol["c"] - Phi)) < 1e-12
    assert np.max(sol["index"]) < 1e-10 and np.max(sol["index_drum"]) < 1e-10


@pytest.mark.parametrize("point", [(0.2, 2.0, 5.0, 0.3, 0.3), DEM, (0.3, 1.0, 1.0, 0.6, 0.7)])
def test_inventory_to_rounding_from_a_non_uniform_start(point):
    """Every BDF step and every dense output (the test reads the max over both)."""
    p = transient_problem(*point, **GRID)
    phi0 = _zero_mean_profile(p, point[3], 0.25)
    sol = thick_transient_reference(*point, 1.5, n_out=7, rtol=1e-4, phi0=phi0, **GRID)
    assert sol["success"], sol["message"]
    assert sol["inventory_error"] < 1e-12
    assert sol["steps"] > 50  # many steps, each one checked
    assert 0.0 <= sol["range"][0] and sol["range"][1] <= 1.0  # not enforced: a check at moderate Lambda Pe


@pytest.mark.parametrize("point, grid, revolutions", [
    ((0.36, 1.0, 5.0, 0.5, 0.5), GRID, 16.0),
    ((0.3, 1.0, 0.5, 0.5, 0.7), dict(nx=16, neta=6), 50.0),  # dead core r = 0.037, 2 bands without label
])
def test_long_time_state_is_the_steady_reference(point, grid, revolutions):
    """The steady reference solves the steady equations by Newton (no time); the transient settles on
    it (the remaining gap, ~1e-11 at these times, is the approach itself, not a tolerance)."""
    steady = thick_reference(*point, tol=1e-12, **grid)
    sol = thick_transient_reference(*point, revolutions, n_out=3, rtol=1e-5, **grid)
    assert sol["success"], sol["message"]
    final = _bed(sol)[-1]
    assert np.max(np.abs(final - np.r_[steady["phi_alpha"], steady["phi_inner"]])) < 1e-9
    assert np.max(np.abs(sol["c"] - steady["c"])) < 1e-9
    assert sol["index"][-1] == pytest.approx(steady["index"], abs=1e-9)
    assert sol["index_drum"][-1] == pytest.approx(steady["index_drum"], abs=1e-9)
    np.testing.assert_allclose(sol["x"], steady["x"], atol=1e-14)


def test_time_error_falls_with_rtol():
    """Tolerance proportionality: against rtol = 1e-7, the error (max over outputs of index and bed
    profile, first revolution) falls by about a decade per decade of rtol (measured: 9.6e-3, 9.6e-4,
    6.4e-5 at rtol 1e-3, 1e-4, 1e-5)."""
    point = (0.36, 1.0, 5.0, 0.5, 0.5)
    run = lambda rtol: thick_transient_reference(*point, 1.0, n_out=5, rtol=rtol, **GRID)
    ref = run(1e-7)
    err = []
    for rtol in (1e-3, 1e-5):
        sol = run(rtol)
        err.append(max(np.max(np.abs(sol["index"] - ref["index"])), np.max(np.abs(_bed(sol) - _bed(ref)))))
    order = math.log10(err[0] / err[1]) / 2.0
    assert 0.7 < order < 1.5, dict(err=err, order=order)
    assert err[1] < 1e-3


# ---- closed forms -------------------------------------------------------------------------------

def test_delay_history_is_exact_for_cubics():
    """Cubic Hermite from values and derivatives at irregular steps: exact for cubic histories, its
    integrals too; the start's value before t = 0."""
    rng = np.random.default_rng(3)
    coeffs = rng.normal(size=(4, 5))  # five bands, a cubic each
    p = lambda t: coeffs[0] + coeffs[1] * t + coeffs[2] * t**2 + coeffs[3] * t**3
    dp = lambda t: coeffs[1] + 2 * coeffs[2] * t + 3 * coeffs[3] * t**2
    P = lambda t: coeffs[0] * t + coeffs[1] * t**2 / 2 + coeffs[2] * t**3 / 3 + coeffs[3] * t**4 / 4
    before = rng.uniform(size=5)
    h = DepositHistory(p(0.0), dp(0.0), before)
    for t in np.cumsum(rng.uniform(0.05, 0.3, size=40)):
        h.append(t, p(t), dp(t))
    s = rng.uniform(0.0, h.t_last, size=5)
    assert np.allclose(h.at(s), np.diag(np.array([p(si) for si in s])), atol=1e-12, rtol=0)
    assert np.allclose(h.integral(s), np.diag(np.array([P(si) for si in s])), atol=1e-12, rtol=0)
    assert np.array_equal(h.at(-s), before)
    assert np.allclose(h.integral(-s), -s * before, atol=1e-15)


def test_delay_history_converges_at_fourth_order():
    """A smooth history sin(t): the interpolated delayed value and the window mean (what a band
    holds) converge at order 4 as the steps halve."""
    errors = []
    for n in (20, 40, 80):
        t = np.linspace(0.0, 4.0, n + 1)
        h = DepositHistory(np.zeros(1), np.ones(1), np.zeros(1))
        for ti in t[1:]:
            h.append(ti, np.array([math.sin(ti)]), np.array([math.cos(ti)]))
        s = np.linspace(0.013, 3.99, 97)
        e_at = max(abs(h.at(np.array([si]))[0] - math.sin(si)) for si in s)
        tau = np.array([1.3])
        e_mean = abs(h.window_mean(3.7, tau)[0] - (math.cos(3.7 - 1.3) - math.cos(3.7)) / 1.3)
        errors.append((e_at, e_mean))
    p = observed_order(*np.array(errors))
    assert np.all((p > 3.5) & (p < 4.6)), p


def test_bed_first_releases_what_it_held():
    """Lambda = 0, bands started at phi0, layer at Phi: until t = tau_j band j releases phi0_j and
    takes in the layer's deposit, still Phi to O(t^2) at the start (the layer's deposit cells see
    uniform neighbours at t = 0), so b_j(t) = phi0_j + (Phi - phi0_j) t / tau_j + O(t^2) (THICK_LAYER.md
    3: the bed carries the deposit for its time in the bed, a pure delay)."""
    point = (0.36, 0.0, 5.0, 0.5, 0.5)
    p = transient_problem(*point, **GRID)
    phi0 = _zero_mean_profile(p, 0.5, 0.3)
    gaps = []
    for t in (0.02, 0.01):
        sol = thick_transient_reference(*point, t / (2 * math.pi), n_out=2, rtol=1e-10, phi0=phi0, **GRID)
        gaps.append(np.max(np.abs(_bed(sol)[-1] - (phi0 + (0.5 - phi0) * t / p.tau))))
    assert gaps[0] < 2e-4 * 0.3 and gaps[1] < gaps[0] / 3.5, gaps  # O(t^2): the gap quarters


def test_lambda_zero_mixes_a_non_uniform_start_to_phi():
    """Lambda = 0 is advection and diffusion only: any start with bed mean Phi ends uniform at Phi."""
    point = (0.36, 0.0, 1.0, 0.4, 0.5)
    p = transient_problem(*point, **GRID)
    phi0 = _zero_mean_profile(p, 0.4, 0.3)
    sol = thick_transient_reference(*point, 8.0, n_out=3, rtol=1e-5, phi0=phi0, **GRID)
    assert sol["index"][0] > 0.1
    assert np.max(np.abs(_bed(sol)[-1] - 0.4)) < 1e-6 and np.max(np.abs(sol["c"] - 0.4)) < 1e-6


# ---- the right-hand side is thick.py's balance ----------------------------------------------------

def test_rhs_is_the_steady_balance_with_the_delayed_inflow():
    """area dc/dt = -(thick.py's cell balance), the first cell's balance restored as minus the sum of
    the others', the x < 0 bottom faces fed by the delayed deposit instead of the mirror's; band
    rows A_j b_j' = F_j (dep_j - delayed_j). And the Jacobian against central differences."""
    point = (0.3, 1.7, 4.0, 0.4, 0.6)
    p = transient_problem(*point, **GRID)
    rng = np.random.default_rng(5)
    y = rng.uniform(0.05, 0.95, size=p.n_cells + p.nh)
    delayed = rng.uniform(0.05, 0.95, size=p.nh)
    c = y[: p.n_cells]
    F, _ = _residual_and_jacobian(c, p.coef, point[3])
    F[0] = -np.sum(F[1:])
    nx, neta, nh = p.coef.nx, p.coef.neta, p.nh
    W = np.diff(p.coef.Q_faces)[:nh]
    for i in range(nh):  # column i's bottom inflow: its band's (fed by column nx-1-i) delayed deposit
        cell, mirror = i * neta + neta - 1, (nx - 1 - i) * neta + neta - 1
        F[cell] += W[i] * (c[mirror] - delayed[nx - 1 - i - nh])
    dep = c[(nh + np.arange(nh)) * neta + neta - 1]
    expected = np.r_[-F / p.coef.cell_area.ravel(), p.flux * (dep - delayed) / p.coef.bed_area]
    got = p.rhs(y, delayed)
    assert np.max(np.abs(got - expected)) < 1e-12 * np.max(np.abs(expected))
    J = p.jacobian(0.0, y).toarray()
    for k in rng.choice(y.size, size=12, replace=False):
        e = np.zeros(y.size)
        e[k] = 1e-6
        fd = (p.rhs(y + e, delayed) - p.rhs(y - e, delayed)) / 2e-6
        assert np.max(np.abs(J[:, k] - fd)) < 1e-7 * max(1.0, np.max(np.abs(fd)))
    # conservation's two identities: w . f = 0 for any state and delayed input, w . J = 0
    assert abs(p.weights @ got) < 1e-14 * np.sum(np.abs(p.weights * got))
    assert np.max(np.abs(p.weights @ J)) < 1e-13


@pytest.mark.parametrize("kwargs, name", [
    (dict(revolutions=0.0), "revolutions"), (dict(revolutions=float("nan")), "revolutions"),
    (dict(rtol=1.0), "rtol"), (dict(n_out=1), "n_out"), (dict(Lambda=-1.0), "Lambda"),
    (dict(eps=0.36, fill=0.3), "eps"), (dict(nx=25), "nx"), (dict(phi0=np.full(3, 0.5)), "phi0"),
    (dict(phi0=np.full(12, 0.6)), "phi0")])
def test_refusals_name_the_parameter(kwargs, name):
    args = dict(eps=0.2, Lambda=1.0, Pe=5.0, Phi=0.5, fill=0.5, revolutions=1.0, **GRID)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        thick_transient_reference(**args)


# ---- the core's transient against the reference ------------------------------------------------

COMPARE_POINTS = [
    DEM,
    (0.3, 1.0, 1.0, 0.4, 0.7),  # a dead core (r = 0.037) and bands without a label
    (0.2, 2.0, 5.0, 0.5, 0.3),  # Lambda Pe = 10: the core's Newton failed here on T's 8e5988c, not on f7957f6
]
COMPARE_REVOLUTIONS, COMPARE_OUT = 1.0, 5
# (levels, refinement ratio, rtol) per solver: each one's time error well below its grid error
# (the reference's at rtol 1e-4 ~1e-3 over the first revolution on 24 x 8, a tenth of its GCI or
# less, and the worst gap/GCI moves by < 0.02 from rtol 1e-5; the core's at 1e-3 ~1e-4); the
# core's finest grid 48 x 16 keeps its three runs near 2 s a point on a loaded machine
REFERENCE_PLAN = (((20, 6), (40, 12), (80, 24)), 2.0, 1e-4)
CORE_PLAN = (((24, 8), (36, 12), (48, 16)), 1.5, 1e-3)


def _stand_in(eps, Lambda, Pe, Phi, fill, revolutions, n_out=101, rtol=1e-4, nx=0, neta=0):
    """The reference in the core's place (DRUMSEG_THICK_EVOLVE_VS=reference), on grids 1.5 times
    finer and at rtol 1e-5, to check this comparison's own logic."""
    return thick_transient_reference(eps, Lambda, Pe, Phi, fill, revolutions, n_out=n_out, rtol=1e-5,
                                     nx=int(1.5 * nx) // 2 * 2, neta=int(1.5 * neta))


def _core_evolve():
    if os.environ.get("DRUMSEG_THICK_EVOLVE_VS") == "reference":
        return _stand_in
    from drumseg import _core

    if not hasattr(_core, "thick_evolve"):
        pytest.skip("drumseg._core.thick_evolve is not built yet (issue 19): run after the core's merge")
    return _core.thick_evolve


def _refined(evolve, point, plan):
    """index(t) and index_drum(t) after t = 0 on each level of the plan, and the finest values' GCI."""
    levels, ratio, rtol = plan
    vals = []
    for nx, neta in levels:
        sol = evolve(*point, COMPARE_REVOLUTIONS, n_out=COMPARE_OUT, rtol=rtol, nx=nx, neta=neta)
        assert sol["success"], sol["message"]
        assert sol["inventory_error"] < 1e-10
        np.testing.assert_allclose(sol["revolution"], np.linspace(0.0, COMPARE_REVOLUTIONS, COMPARE_OUT))
        vals.append(np.r_[np.asarray(sol["index"])[1:], np.asarray(sol["index_drum"])[1:]])
    vals = np.array(vals)
    return vals[-1], grid_error(*vals, formal_order=1.0, ratio=ratio)


@pytest.mark.parametrize("point", COMPARE_POINTS)
def test_core_transient_matches_reference_within_joint_grid_error(point):
    """|core - reference| <= GCI_core + GCI_reference for index and index_drum at 4 times over the
    first revolution (the fast part of the approach). The first-order reference's GCI is 1e-2 to
    8e-2 at 80 x 24; power (docs/thick.md 7): the reference standing in for the core with its
    Lambda 20 % off fails at the dead core (1.82 of the joint GCI), not at the DEM point (0.90) nor
    at fill 0.3 (0.49)."""
    val, val_err = _refined(_core_evolve(), point, CORE_PLAN)
    ref, ref_err = _refined(thick_transient_reference, point, REFERENCE_PLAN)
    gap = np.abs(val - ref)
    assert np.all(gap <= ref_err + val_err), dict(gap=gap, ref_err=ref_err, core_err=val_err)
