"""The C++ thick-layer solver (`drumseg._core.thick_solve`, notes/thick_interface.md) against the
independent SciPy reference (drumseg.references.thick) and the model's analytic checks (docs/thick.md).

Tolerances are the solvers' own discretisation errors: each solver runs on three grids refined by 2.
The error of each one's finest value is estimated by Roache's grid convergence index
(drumseg.references.refinement.grid_error: Fs = 1.25 at the observed order when the three values
converge monotonically at an order in [0.5, 2.5], else Fs = 3 at order 1), and the two finest values
must agree within the sum of the two estimates. Nothing is tuned to the core's numbers.
Power (docs/thick.md): with the reference standing in for the core, a core whose Lambda is 20 %
off fails at 3 of the 7 points; a 5 % error passes (the first-order reference's GCI is 1-3 %).

Until the core has `thick_solve` these tests skip. `DRUMSEG_THICK_VS=reference` runs them with the
reference on other grids standing in for the core, to check the tests' own logic.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from drumseg.references.refinement import grid_error, observed_order
from drumseg.references.thick import thick_reference
from drumseg.references.thick_geometry import areas, geometry
from drumseg.references.thick_limits import slow_limit_index, sorted_split

REFERENCE_LEVELS = ((40, 10), (80, 20), (160, 40))
CORE_LEVELS = ((40, 10), (80, 20), (160, 40))
LABELS = np.array([0.4, 0.55, 0.75])  # above x_min at every point below (x_min <= 0.356)

# fills 0.3, 0.5, 0.7; eps 0.1, 0.36 (0.36 is refused at fill 0.3: (R - d)/2 = 0.359); Lambda 0.5-5; Pe 5-50
POINTS = [  # eps, Lambda, Pe, Phi, fill
    (0.36, 0.5, 5.0, 0.5, 0.5),
    (0.1, 1.0, 5.0, 0.5, 0.3),
    # issue 18, open: the core is off the reference by 0.00089 at one of five quantities (phi at 0.4) where
    # the two grid-convergence estimates sum to 0.00086
    pytest.param((0.36, 2.0, 10.0, 0.5, 0.7), marks=pytest.mark.xfail(
        reason="core vs reference 0.00089 apart at phi(0.4), joint GCI 0.00086 (issue 18, open)")),
    # Lambda Pe = 250: converges on all three grids since Newton's fraction-to-the-boundary rule leaves
    # cells within rounding of 0 or 1 alone (thick_newton.cpp, BOUND_SLACK)
    (0.1, 5.0, 50.0, 0.5, 0.5),
    (0.1, 0.5, 20.0, 0.4, 0.7),
    (0.1, 5.0, 5.0, 0.6, 0.3),
    (0.36, 1.0, 6.5, 0.5, 0.503),  # the shared DEM run's geometry
]


def _stand_in(eps, Lambda, Pe, Phi, fill, x=None, nx=0, neta=0, tol=1e-10):
    """The reference in the core's place (DRUMSEG_THICK_VS=reference), on grids 1.5 times finer."""
    r = thick_reference(eps, Lambda, Pe, Phi, fill, x=x, nx=int(1.5 * nx) // 2 * 2 or 160,
                        neta=int(1.5 * neta) or 40)
    return dict(r, status=0, success=True)


def _core_solver():
    if os.environ.get("DRUMSEG_THICK_VS") == "reference":
        return _stand_in
    from drumseg import _core

    if not hasattr(_core, "thick_solve"):
        pytest.skip("drumseg._core.thick_solve is not built yet (issue 18): run after the core's merge")
    return _core.thick_solve


@pytest.fixture(scope="module")
def core():
    return _core_solver()


def _quantities(sol) -> np.ndarray:
    return np.r_[sol["index"], sol["index_drum"], sol["phi_alpha"]]


def _levels(solve, point, levels) -> np.ndarray:
    """index, index_drum, phi_alpha(LABELS) on each grid of levels (rows)."""
    vals = []
    for nx, neta in levels:
        sol = solve(*point, x=LABELS, nx=nx, neta=neta)
        assert sol["success"], sol.get("message")
        vals.append(_quantities(sol))
    return np.array(vals)


def _refined(solve, point, levels):
    """Finest values and their GCI (no order assumed beyond the fallback to 1). Richardson
    extrapolation of the first-order reference was tried and dropped: at fronts (point 4's
    phi(0.75)) it lands outside [0, 1] while its observed order looks asymptotic (0.87)."""
    vals = _levels(solve, point, levels)
    return vals[-1], grid_error(*vals, formal_order=1.0)


@pytest.mark.parametrize("point", POINTS)
def test_core_matches_reference_within_joint_grid_error(core, point):
    ref, ref_err = _refined(thick_reference, point, REFERENCE_LEVELS)
    val, val_err = _refined(core, point, CORE_LEVELS)
    gap = np.abs(val - ref)
    assert np.all(gap <= ref_err + val_err), dict(gap=gap, ref_err=ref_err, core_err=val_err)


# ---- exact checks (THICK_LAYER.md 6) -----------------------------------------------------------

@pytest.mark.parametrize("eps, fill", [(0.1, 0.3), (0.36, 0.5), (0.36, 0.503), (0.36, 0.7), (0.05, 0.9)])
def test_core_geometry_matches(core, eps, fill):
    """(0.36, 0.503): x_min = 0.355, the label of r_min = d + eps > -d, although fill > 1/2."""
    sol = core(eps, 1.0, 5.0, 0.5, fill)
    g = geometry(eps, fill)
    a = areas(g)
    for key in ("layer", "bed", "core", "total"):
        assert sol["areas"][key] == pytest.approx(a[key], rel=1e-10, abs=1e-13), key
    assert sol["x_min"] == pytest.approx(g.x_min, abs=1e-12)
    assert sol["r_core"] == pytest.approx(g.r_core, abs=1e-12)
    assert sol["inventory_error"] < 1e-10


@pytest.mark.parametrize("eps, fill, Phi", [(0.3, 0.3, 0.2), (0.36, 0.7, 0.8)])
def test_core_lambda_zero_is_uniform(core, eps, fill, Phi):
    sol = core(eps, 0.0, 5.0, Phi, fill)
    assert np.max(np.abs(np.asarray(sol["c"]) - Phi)) < 1e-12
    assert np.max(np.abs(np.asarray(sol["phi_alpha"]) - Phi)) < 1e-12
    assert sol["index"] < 1e-10


# ---- analytic limits (docs/thick.md) -----------------------------------------------------------

@pytest.mark.parametrize("fill", [0.3, 0.5, 0.7])
def test_core_eps_to_zero_is_first_order(core, fill):
    """phi(eps) - phi(0) = a eps + O(eps^2) at every fill: successive differences at 4 eps, 2 eps,
    eps halve (observed order in [0.8, 1.2]; the reference gives 0.90-0.97 at fill 0.7, where the
    O(eps^2) terms are largest); one grid, so its error cancels to O(eps h)."""
    vals = [core(e, 1.0, 5.0, 0.5, fill, x=LABELS, nx=80, neta=20)["phi_alpha"] for e in (0.04, 0.02, 0.01)]
    p = observed_order(*vals)
    assert np.all((p > 0.8) & (p < 1.2)), p


@pytest.mark.xfail(reason="the core's Newton does not converge at Lambda Pe = 4000 on 80 x 20 (status -20, "
                          "returned as a failure, never a number): the continuation in Lambda Pe gets to ~1800-2200, "
                          "where Newton stalls at a scaled residual ~6e-9 (> tol 1e-10): cells at c ~ 1e-34 whose "
                          "zero-flux boundary values have derivatives ~exp(S delta h / 2D) ~ 1e40; pseudo-transient "
                          "continuation and Newton in logit(c) were tried and did no better (bench/README_thick.md). "
                          "Issue 18, open")
@pytest.mark.parametrize("fill, eps", [(0.5, 0.1), (0.3, 0.1), (0.7, 0.36)])
def test_core_sorted_limit_front(core, fill, eps):
    """Lambda Pe = 4000: the deposit steps from alpha to beta at the sorted state's split x_s
    (thick_limits.sorted_split), to a tenth of a cell (dx = 2/80)."""
    sol = core(eps, 20.0, 200.0, 0.5, fill, nx=80, neta=20)
    x, c = np.asarray(sol["x_dep"]), np.asarray(sol["c_dep"])
    k = int(np.argmax(c < 0.5))
    x_half = np.interp(0.5, [c[k], c[k - 1]], [x[k], x[k - 1]])
    assert abs(x_half - sorted_split(geometry(eps, fill), 0.5)) < 0.1 * 2.0 / 80


def test_core_collapse_in_the_slow_limit(core):
    """At K = Lambda Pe = 1 the index tends to the slow limit's at least as fast as O(Lambda):
    gap(0.05) <= gap(0.2) / 4, with each gap's grid error (GCI over CORE_LEVELS) counted against it."""
    slow = slow_limit_index(geometry(0.36, 0.5), 1.0, 0.5)
    gaps, errs = [], []
    for Lambda in (0.05, 0.2):
        vals = [core(0.36, Lambda, 1.0 / Lambda, 0.5, 0.5, nx=nx, neta=ne)["index"] for nx, ne in CORE_LEVELS]
        gaps.append(vals[-1] - slow)
        errs.append(float(grid_error(*vals, formal_order=1.0)))
    assert gaps[0] + errs[0] <= 0.25 * (gaps[1] - errs[1]), dict(gaps=gaps, errs=errs)
