"""drumseg.evolve for the paper's thin-layer scenes (docs/evolve.md).

Independent values: solve's steady profile averaged over evolve's cells by pred7's identity
(int_a^b phi e^{-t} dt = u_a s_a - u_b s_b, from solve's u at the edges); the half-fill ramp in
closed form (every circle circulates for pi/omega and u0 = Phi at every pass, so the arc means rise
linearly for half a revolution); the inventory summed here over the returned profiles; the slow mode
of the approach from the linearised delay map's leading root, computed here from pred8 in SciPy.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq, fsolve

import drumseg
from drumseg import _core
from drumseg.evolution import FRACTION_63, bed_cells, evolve

SCENES = {
    "identical": drumseg.Mixture.identical(),
    "surface": drumseg.Mixture.surface(s=10),
    "percolation": drumseg.Mixture.percolation(p=3),
    "size": drumseg.Mixture.size(theta=0.3),
    "general": drumseg.Mixture(gamma_a=((1.0, 1.5), (0.7, 1.0)), gamma_c=(1.2, 1.0)),
}
PHI = 0.4


def solve_cell_means(mixture, Phi, fill, x_edge):
    """solve's deposition-half profile as means over evolve's cells (exact from u at the edges)."""
    sol = drumseg.solve(mixture, Phi, drumseg.Drum(fill), x=x_edge[1:-1])
    s = 1.0 - x_edge ** 2
    u = np.r_[sol.u0, sol.u_alpha, 0.0]
    return (u[:-1] * s[:-1] - u[1:] * s[1:]) / (s[:-1] - s[1:]), sol


def cells_index(phi, area, area_dead, Phi):
    return math.sqrt(float(area @ (phi - Phi) ** 2) / (area.sum() + area_dead) / (Phi * (1 - Phi)))


@pytest.mark.parametrize("name", list(SCENES))
@pytest.mark.parametrize("fill, revolutions, tol", [(0.5, 1.0, 1e-6), (0.3, 40.0, 5e-5)])
def test_last_state_is_solves_steady_bed(name, fill, revolutions, tol):
    mix = SCENES[name]
    ds = evolve(mix, PHI, drumseg.Drum(fill), revolutions, n_out=11)
    assert ds.attrs["success"]
    ref, sol = solve_cell_means(mix, PHI, fill, ds.x_edge.values)
    # The bed: the deposition half's profile of solve (the same u0 by the loading), cell by cell. At half fill
    # u0 = Phi exactly; elsewhere the cells' inventory is a second-order quadrature of solve's loading.
    assert np.max(np.abs(ds.phi_alpha.values[-1] - ref)) <= tol
    area = ds.cell_area.values
    dead = drumseg.Drum(fill).geometry()["area_dead"]
    assert abs(float(ds["index"][-1]) - cells_index(ref, area, dead, PHI)) <= tol
    # The continuous index (solve's) differs by the cells' own within-cell variance: O(cells^-2).
    assert abs(float(ds["index"][-1]) - sol.index) <= 5e-4 * max(sol.index, 1e-3)


def test_fixed_point_converges_on_solve_at_second_order():
    # fill != 1/2: the cells' loading is a quadrature of solve's; doubling the cells quarters u0's offset.
    mix = SCENES["percolation"]
    sol = drumseg.solve(mix, PHI, drumseg.Drum(0.3))
    err = [abs(float(evolve(mix, PHI, drumseg.Drum(0.3), 0.1, n_out=2, cells=n).u0_steady) - sol.u0)
           for n in (100, 200)]
    assert 2.5 < err[0] / err[1] < 6.0


@pytest.mark.parametrize("name", ["surface", "size"])
@pytest.mark.parametrize("fill", [0.5, 0.3, 0.7])
def test_alpha_inventory_is_conserved(name, fill):
    ds = evolve(SCENES[name], PHI, drumseg.Drum(fill), 5.0, n_out=51)
    g = drumseg.Drum(fill).geometry()
    inventory = ds.phi_alpha.values @ ds.cell_area.values + PHI * g["area_dead"]
    assert np.max(np.abs(inventory - PHI * g["area_bed"])) <= 1e-11 * g["area_bed"]
    assert ds.attrs["inventory_error"] <= 1e-10


def test_identical_species_stay_at_Phi():
    ds = evolve(SCENES["identical"], PHI, drumseg.Drum(0.3), 3.0)
    assert np.max(np.abs(ds.phi_alpha.values - PHI)) <= 1e-9
    assert np.max(ds["index"].values) <= 1e-9
    assert np.isnan(float(ds.t63)) and "no rise" in ds.t63.attrs["note"]


@pytest.mark.parametrize("name", ["surface", "percolation", "general"])
def test_half_fill_rises_linearly_for_half_a_revolution(name):
    # Every circle circulates pi/omega and the layer sees u0 = Phi at every pass: the arc means are
    # (1 - t/pi) Phi + (t/pi) phi_steady, so index(t) = min(2 rev, 1) index_steady.
    ds = evolve(SCENES[name], PHI, drumseg.Drum(0.5), 2.0, n_out=41)
    rev = ds.revolution.values
    expected = np.minimum(2 * rev, 1.0) * float(ds.index_steady)
    assert np.max(np.abs(ds["index"].values - expected)) <= 1e-12
    assert float(ds.t50) == pytest.approx(0.25, abs=1e-12)
    assert float(ds.t63) == pytest.approx(FRACTION_63 / 2, abs=1e-12)
    assert float(ds.t90) == pytest.approx(0.45, abs=1e-12)


def test_start_from_the_steady_bed_stays_there():
    mix = SCENES["percolation"]
    steady = evolve(mix, PHI, drumseg.Drum(0.3), 0.1, n_out=2)
    ds = evolve(mix, None, drumseg.Drum(0.3), 3.0, phi0=steady.phi_steady.values)
    assert ds.attrs["Phi"] == pytest.approx(PHI, abs=1e-12)
    assert np.max(np.abs(ds.phi_alpha.values - steady.phi_steady.values)) <= 1e-7


# -- the approach's slow mode: the linearised map, independently -------------------------------------

def pred8_u(s, u0, t):
    """u(t) of the surface scene from u0 (pred8: u/(1-u)^s = C1 e^{-(s-1)t}), by root finding in logit u."""
    target = math.log(u0) - s * math.log1p(-u0) - (s - 1) * t
    f = lambda y: y + (s - 1) * math.log1p(math.exp(y)) - target if y < 30 else y * s - target  # noqa: E731
    return 1 / (1 + math.exp(-brentq(f, -800, 800, xtol=1e-14)))


def test_surface_slow_mode_matches_the_linearised_delay_map():
    s, Phi, fill = 10.0, 0.5, 0.3
    cells = bed_cells(drumseg.Drum(fill), 100)
    xe, area = cells["x_edge"], cells["area"]
    se = 1 - xe ** 2
    te = -np.log(se[1:-1])
    # circulation times from the arc angle 2 W(x), W = atan2(x, cot beta), averaged over each cell's x dx
    cot = drumseg.Drum(fill).geometry()["cot_beta"]
    xs = np.linspace(0, 1, 400001)
    G = np.concatenate([[0.0], np.cumsum(np.diff(xs) * 0.5 * (2 * np.arctan2(xs[1:], cot) * xs[1:]
                                                              + 2 * np.arctan2(xs[:-1], cot) * xs[:-1]))])
    tau = np.diff(np.interp(xe, xs, G)) / (0.5 * (se[:-1] - se[1:]))

    def dep(u0):
        u = np.r_[u0, [pred8_u(s, u0, t) for t in te], 0.0]
        return (u[:-1] * se[:-1] - u[1:] * se[1:]) / (se[:-1] - se[1:])

    # the fixed point (the cells' inventory at Phi), then K_c = flux_c d dep_c / d u0
    u_star = brentq(lambda u: area @ dep(u) - Phi * area.sum(), 0.3, 0.8, xtol=1e-13)
    h = 1e-6
    K = (se[:-1] - se[1:]) * (dep(u_star + h) - dep(u_star - h)) / (2 * h)
    assert K.sum() == pytest.approx(1.0, abs=1e-6)  # the layer passes on what it gets

    def char(z):
        lam = z[0] + 1j * z[1]
        v = np.sum(K * np.exp(-lam * tau)) - 1
        return [v.real, v.imag]

    roots = []
    for re in (-0.05, -0.2, -0.5):
        for im in np.linspace(0.0, 3.0, 13):
            z, info, ok, _ = fsolve(char, [re, im], full_output=True)
            if ok == 1 and z[0] < -1e-6 and np.hypot(*char(z)) < 1e-10:
                roots.append(z)
    lead = max(roots, key=lambda z: z[0])  # the slowest decaying mode
    rate = -lead[0] * 2 * np.pi  # e-folds per revolution

    ds = evolve(drumseg.Mixture.surface(s=s), Phi, drumseg.Drum(fill), 30.0, n_out=301, cells=100,
                steps_per_revolution=400)
    rev, du0 = ds.revolution.values[1:], np.abs(ds.u0.values[1:] - float(ds.u0_steady))
    late = (rev > 4) & (rev < 14)
    # the envelope's decay over the window (local maxima of |u0 - u0*| if it oscillates)
    slope = np.polyfit(rev[late], np.log(du0[late]), 1)[0] if abs(lead[1]) < 1e-6 else None
    if slope is None:
        peaks = [k for k in np.nonzero(late)[0][1:-1] if du0[k] >= du0[k - 1] and du0[k] >= du0[k + 1]]
        slope = np.polyfit(rev[peaks], np.log(du0[peaks]), 1)[0]
    assert -slope == pytest.approx(rate, rel=0.02)  # measured: 0.3925 against 0.3927 e-folds per revolution


# -- asymmetric scenes: what is true in evolve's reading ----------------------------------------------

@pytest.mark.parametrize("name", ["size", "general"])
def test_asymmetric_scenes_layer_is_symmetric_in_evolves_reading(name):
    # The erosion half is fed by the bed (phi(-x) = phi(+x)), so its bounded solution of pred7 is the
    # deposition half's u: u(-x) = u(+x). solve's erosion half (closure-driven) is not: it differs by a
    # few per cent where the closure has a root and is NaN elsewhere.
    mix = SCENES[name]
    ds = evolve(mix, 0.5, drumseg.Drum(0.5), 1.0, n_out=3)
    ue, ud = ds.u_erosion.values[:-1], ds.u_deposition.values[:-1]
    assert np.max(np.abs(ue - ud)) <= 1e-12
    xe = ds.x_edge.values[1:-1]
    sol = drumseg.solve(mix, 0.5, x=-xe)
    ok = np.isfinite(sol.u_alpha)
    assert np.nanmax(np.abs(ue[1:][ok] - sol.u_alpha[ok])) > 1e-2
    assert sol.asymmetry > 0.1


# -- the batch for maps, and refusals ----------------------------------------------------------------

def test_evolve_batch_matches_single_runs():
    mixes = [SCENES["surface"], SCENES["percolation"], SCENES["size"]]
    cols = {k: [] for k in ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "p", "a", "Phi", "fill", "revolutions")}
    for m in mixes:
        for fill in (0.5, 0.3):
            c = m.to_core()
            for k in ("g_aa", "g_ab", "g_ba", "g_bb", "c_a", "c_b", "p", "a"):
                cols[k].append(getattr(c, k))
            cols["Phi"].append(PHI)
            cols["fill"].append(fill)
            cols["revolutions"].append(3.0)
    cols["fill"][-1] = 1.5  # a point outside the model: NaN and its status, the batch goes on
    cols = {k: np.asarray(v, dtype=float) for k, v in cols.items()}
    out = _core.evolve_batch(cols, workers=2)
    assert out["status"][-1] < 0 and np.isnan(out["t63"][-1])
    for i in range(len(cols["Phi"]) - 1):
        m = mixes[i // 2]
        ds = evolve(m, PHI, drumseg.Drum(float(cols["fill"][i])), 3.0)
        assert out["t63"][i] == float(ds.t63) and out["index_steady"][i] == float(ds.index_steady)


@pytest.mark.parametrize("kwargs, name", [
    (dict(revolutions=-1.0), "revolutions"), (dict(Phi=1.5), "Phi"), (dict(cells=1), "cells"),
    (dict(n_out=1), "n_out"), (dict(rtol=0.0), "rtol"), (dict(phi0=np.full(7, 0.4)), "phi0"),
    (dict(phi0=np.full(200, 0.3)), "phi0"), (dict(drum=0.5), "drum"), (dict(steps_per_revolution=0.5),
                                                                       "steps_per_revolution"),
])
def test_bad_input_is_refused_naming_the_parameter(kwargs, name):
    args = dict(mixture=SCENES["surface"], Phi=PHI, drum=drumseg.Drum(0.5), revolutions=1.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        evolve(**args)


def test_a_failed_thin_run_is_a_dataset_that_says_why():
    """Where the core fails (size at theta 0.5, gamma_c 0.1, fill 0.15: no closure root on the deposition
    half), evolve returns success 0 with the core's message and NaN, not xarray's size error."""
    import numpy as np

    ev = drumseg.evolve(drumseg.Mixture.size(theta=0.5, gamma_c=0.1), Phi=0.5, drum=drumseg.Drum(fill=0.15),
                        revolutions=2)
    assert ev.attrs["success"] == 0 and ev.attrs["status"] < 0
    assert "closure has no root" in ev.attrs["message"]
    assert np.isnan(float(ev.t63)) and np.all(np.isnan(ev["u_deposition"].values))
