"""The reproduced figures: files written, and the data drawn is what it claims to be.

Model curves are compared with ``drumseg.solve`` at the drawn x (and the surface scene
with the independent pred8 reference of drumseg.references.pred8); the "as printed" curves with the
paper's printed formulas written out again here (pert6, pert11) or integrated with
scipy (perc3); the first-order curves with a scipy quadrature of MODEL.md section 5;
the drum picture's colours with phi_alpha on the streamline of each ring.
"""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

import drumseg
from drumseg import cross_section, figures, plot, printed
from drumseg.references.pred8 import np_pred8_u

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _lines(fig):
    """gid -> Line2D of every line drawn in the figure's axes."""
    out = {}
    for ax in fig.axes:
        for ln in ax.lines:
            if ln.get_gid():
                out[ln.get_gid()] = ln
    return out


def _xy(line):
    return np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)


def _same(a, b, rtol=1e-10, atol=1e-12):
    """Equal, with NaN in the same places."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape
    np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
    np.testing.assert_allclose(a[~np.isnan(a)], b[~np.isnan(b)], rtol=rtol, atol=atol)


# ------------------------------------------------------------------------ files
def test_make_figures_writes_nonempty_pngs(tmp_path):
    paths = figures.make_figures(tmp_path / "figs")
    names = [p.name for p in paths]
    for n in range(3, 11):
        assert any(name.startswith(f"fig{n:02d}_") for name in names), n
    assert "fig_drum.png" in names
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == PNG_SIGNATURE, p
        assert data[12:16] == b"IHDR"
        width, height = struct.unpack(">II", data[16:24])
        assert width >= 600 and height >= 400, (p, width, height)
        assert len(data) > 20_000, (p, len(data))   # not a blank canvas


def test_make_figures_rejects_unknown_name(tmp_path):
    with pytest.raises(ValueError, match="unknown figure"):
        figures.make_figures(tmp_path, names=["fig99"])


# ------------------------------------------------------------------ figs 3, 4
@pytest.mark.parametrize("builder, quantity", [(figures.fig03, "u_alpha"), (figures.fig04, "phi_alpha")])
def test_surface_figures_draw_the_solver_output(builder, quantity):
    fig = builder()
    lines = _lines(fig)
    for i, s in enumerate(figures.S_VALUES):
        x, y = _xy(lines[f"model:{quantity}:{i}"])
        sol = drumseg.solve(drumseg.Mixture.surface(s), figures.PHI, x=x)
        _same(y, getattr(sol, quantity))
        # and it is pred8 (independent float64 reference), Phi = 0.5 at half fill
        u = np_pred8_u(s, figures.PHI, x)
        ref = u if quantity == "u_alpha" else s * u / (1 + (s - 1) * u)
        np.testing.assert_allclose(y, ref, rtol=1e-7, atol=1e-12)
    ax = fig.axes[0]
    assert ax.get_xlim() == (-1.0, 1.0)
    assert "Fig. 3" in ax.get_title() or "Fig. 4" in ax.get_title()
    assert plot.VALIDITY_LABEL in [t.get_text() for t in ax.get_legend().get_texts()]


# ------------------------------------------------------------------ figs 5-8
def _pert6(x, theta, r, Phi):
    L = np.log(1 - x**2)
    return Phi + theta * r * Phi * (1 - Phi) * L, Phi + theta * r * Phi * (1 - Phi) * (1 + L)


def _pert11(x, theta, Phi):
    L = np.log(1 - x**2)
    return Phi - theta * Phi * (1 - Phi) * L, Phi - theta * Phi * (1 - Phi) * (1 + L)


def _first_order_quad(x, g_a, g_c, a, theta, Phi):
    """MODEL.md 5 by quadrature: u' = (g_a/g_c) Phi(1-Phi) int_0^x K0 q dx."""
    def K0(xx):
        q = 2 * xx / (1 - xx * xx)
        return (a * g_c - q) / (a * g_a + q)

    J = quad(lambda xx: K0(xx) * 2 * xx / (1 - xx * xx), 0.0, x, epsabs=1e-13, epsrel=1e-12, limit=200)[0]
    c = (g_a / g_c) * Phi * (1 - Phi)
    up = c * J
    return Phi + theta * up, Phi + theta * (up - c * K0(x))


@pytest.mark.parametrize("builder, kind, layer", [
    (figures.fig05, "smooth", "u"), (figures.fig06, "smooth", "phi"),
    (figures.fig07, "rough", "u"), (figures.fig08, "rough", "phi"),
])
def test_size_figures(builder, kind, layer):
    params = figures.SMOOTH if kind == "smooth" else figures.ROUGH
    mix = drumseg.Mixture.size(figures.THETA, **params)
    qa, qb = ("u_alpha", "u_beta") if layer == "u" else ("phi_alpha", "phi_beta")
    fig = builder()
    lines = _lines(fig)

    # the nonlinear model curves are the solver's output at the drawn x, NaN gap included
    x, ya = _xy(lines[f"model:{qa}:0"])
    sol = drumseg.solve(mix, figures.PHI, x=x)
    _same(ya, getattr(sol, qa), rtol=1e-9)
    _same(_xy(lines[f"model:{qb}:0"])[1], getattr(sol, qb), rtol=1e-9)
    assert np.isnan(ya).any() and np.all(x[np.isnan(ya)] < 0), "the erosion-side gap is drawn as a gap"

    # "as printed" = the printed closed forms
    xp, yp = _xy(lines[f"printed:{qa}"])
    if kind == "smooth":
        ref = _pert6(xp, figures.THETA, params["gamma_c"] / params["gamma_a"], figures.PHI)
    else:
        ref = _pert11(xp, figures.THETA, figures.PHI)
    ref = ref[0] if layer == "u" else ref[1]
    np.testing.assert_allclose(yp, ref, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(_xy(lines[f"printed:{qb}"])[1], 1 - ref, rtol=1e-12, atol=1e-14)
    assert lines[f"printed:{qa}"].get_linestyle() == "--"

    # first order in theta (closed form in printed.py) = quadrature of MODEL.md section 5
    xf, yf = _xy(lines[f"first:{qa}"])
    for xi in (-0.35, -0.1, 0.05, 0.3, 0.7, 0.95):
        j = int(np.argmin(np.abs(xf - xi)))
        u1, p1 = _first_order_quad(xf[j], params["gamma_a"], params["gamma_c"], 1.0, figures.THETA, figures.PHI)
        assert yf[j] == pytest.approx(u1 if layer == "u" else p1, rel=1e-9, abs=1e-12)

    text = " ".join(t.get_text() for t in fig.texts)
    assert "erratum 4" in text and "no root" in text


def test_first_order_is_the_small_theta_limit_of_the_solver():
    """The dotted curve is what the nonlinear solution tends to: error O(theta^2).

    Phi = 0.3: at Phi = 1/2 swapping the species (theta -> -theta, u -> 1 - u) makes
    u - Phi odd in theta and the error O(theta^3) instead.
    """
    x = np.array([-0.3, -0.1, 0.2, 0.6, 0.9])
    errs = {}
    for Phi in (0.3, 0.5):
        errs[Phi] = []
        for th in (2e-3, 1e-3):
            mix = drumseg.Mixture.size(th, **figures.SMOOTH)
            sol = drumseg.solve(mix, Phi, x=x, rtol=1e-12)
            u1, p1 = printed.size_first_order(x, mix, Phi)
            errs[Phi].append(max(np.max(np.abs(sol.u_alpha - u1)), np.max(np.abs(sol.phi_alpha - p1))))
    assert errs[0.3][0] / errs[0.3][1] == pytest.approx(4.0, rel=0.1)
    assert errs[0.5][0] / errs[0.5][1] == pytest.approx(8.0, rel=0.1)


# ------------------------------------------------------------------ figs 9, 10
def _printed_perc_u(x, p, Phi):
    """du/dt = u - phi_printed(u) in t = -ln(1-x^2), u(0) = Phi (both halves symmetric)."""
    def rhs(t, u):
        return u - u / (u + (1 - u) * np.exp(p * u))

    t = -np.log1p(-x**2)
    tu, inv = np.unique(t, return_inverse=True)   # +-x share t
    sol = solve_ivp(rhs, (0.0, tu[-1]), [Phi], t_eval=tu, method="DOP853", rtol=1e-12, atol=1e-14)
    assert sol.success
    return sol.y[0][inv]


@pytest.mark.parametrize("builder, layer", [(figures.fig09, "u"), (figures.fig10, "phi")])
def test_percolation_figures(builder, layer):
    p = figures.P_PERC
    qa, qb = ("u_alpha", "u_beta") if layer == "u" else ("phi_alpha", "phi_beta")
    fig = builder()
    lines = _lines(fig)
    x, ya = _xy(lines[f"model:{qa}:0"])
    sol = drumseg.solve(drumseg.Mixture.percolation(p), figures.PHI, x=x)
    _same(ya, getattr(sol, qa), rtol=1e-9)
    _same(_xy(lines[f"model:{qb}:0"])[1], getattr(sol, qb), rtol=1e-9)
    # model: small grains (alpha) in the core of the bed (MODEL.md erratum 3)
    if layer == "phi":
        assert ya[np.argmin(np.abs(x))] > 0.7 and ya[0] < 0.2

    xp, yp = _xy(lines[f"printed:{qa}:0"])
    u = _printed_perc_u(xp, p, figures.PHI)
    ref = u if layer == "u" else u / (u + (1 - u) * np.exp(p * u))
    np.testing.assert_allclose(yp, ref, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(_xy(lines[f"printed:{qb}:0"])[1], 1 - ref, rtol=1e-6, atol=1e-8)
    assert lines[f"printed:{qa}:0"].get_label().startswith(plot.QUANTITY_LABELS[qa] + " as printed (perc3)")


def test_perc3_printed_formula():
    u = np.linspace(0.01, 0.99, 7)
    np.testing.assert_allclose(printed.perc3_printed(u, 2.0), u / (u + (1 - u) * np.exp(2 * u)))


# ------------------------------------------------------- printed curves of one point
def test_curves_size_smooth_and_rough():
    x = np.array([-0.3, 0.0, 0.4, 0.8])
    smooth = drumseg.Mixture.size(0.1, gamma_a=1.0, gamma_c=0.1)
    cs, note = printed.curves(smooth, 0.5, 0.5, x)
    assert note == "" and [c.name for c in cs] == ["first order", "pert6"]
    np.testing.assert_allclose(cs[1].u_alpha, _pert6(x, 0.1, 0.1, 0.5)[0], rtol=1e-13)
    np.testing.assert_allclose(cs[1].phi_alpha, _pert6(x, 0.1, 0.1, 0.5)[1], rtol=1e-13)
    assert cs[1].printed and not cs[0].printed
    for xi, u, ph in zip(x, cs[0].u_alpha, cs[0].phi_alpha):
        u1, p1 = _first_order_quad(xi, 1.0, 0.1, 1.0, 0.1, 0.5)
        assert (u, ph) == (pytest.approx(u1, rel=1e-9), pytest.approx(p1, rel=1e-9))
    rough = drumseg.Mixture.size(0.1, gamma_a=1.0, gamma_c=10.0)
    cs, _ = printed.curves(rough, 0.3, 0.5, x)
    assert [c.name for c in cs] == ["first order", "pert11"]
    np.testing.assert_allclose(cs[1].u_alpha, _pert11(x, 0.1, 0.3)[0], rtol=1e-13)


def test_curves_percolation_is_the_printed_perc3_profile():
    x = np.array([-0.9, -0.5, 0.1, 0.6, 0.95])
    cs, note = printed.curves(drumseg.Mixture.percolation(2.0), 0.5, 0.5, x)
    assert note == "" and [c.name for c in cs] == ["perc3"] and cs[0].printed
    u = _printed_perc_u(x, 2.0, 0.5)
    np.testing.assert_allclose(cs[0].u_alpha, u, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(cs[0].phi_alpha, u / (u + (1 - u) * np.exp(2.0 * u)), rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("mix, fill, says", [
    (drumseg.Mixture.size(0.1), 0.3, "half-filled"),
    (drumseg.Mixture.percolation(2.0), 0.7, "half-filled"),
    (drumseg.Mixture.surface(10.0), 0.5, "pred8"),
    (drumseg.Mixture.identical(), 0.5, "no closed form"),
])
def test_curves_none_with_a_reason(mix, fill, says):
    cs, note = printed.curves(mix, 0.5, fill, np.array([0.0, 0.5]))
    assert cs == [] and says in note


def test_size_first_order_needs_the_size_scene():
    with pytest.raises(ValueError, match="Mixture.size"):
        printed.size_first_order(np.array([0.1]), drumseg.Mixture.surface(2.0), 0.5)


# ------------------------------------------------------------------- map figure
def test_fig_map_draws_the_index_of_solve():
    """One sweep call; its cells are solve() point by point: bitwise on a small map (the same C++
    point solver), within the requested rtol = 1e-8 on the figure's 36 x 36 (its variance table)."""
    fig = figures.fig_map(n_s=5, n_phi=4)
    V = np.ma.getdata(_mesh(fig.axes[0], "map").get_array()).reshape(4, 5)
    s = np.geomspace(1.01, 100.0, 5)
    Phi = np.linspace(0.02, 0.98, 4)
    for i, P in enumerate(Phi):
        for j, sj in enumerate(s):
            assert V[i, j] == drumseg.solve(drumseg.Mixture.surface(sj), P, x=np.array([0.0])).index
    # and the index itself is the surface scene's (pred8 in closed form): more segregated with s
    assert np.all(np.diff(V[1]) > 0)
    fig = figures.fig_map()
    V = np.ma.getdata(_mesh(fig.axes[0], "map").get_array()).reshape(36, 36)
    s, Phi = np.geomspace(1.01, 100.0, 36), np.linspace(0.02, 0.98, 36)
    for i, j in ((0, 0), (7, 30), (18, 18), (35, 3), (35, 35)):
        ref = drumseg.solve(drumseg.Mixture.surface(s[j]), Phi[i]).index
        assert V[i, j] == pytest.approx(ref, rel=1e-8, abs=1e-12)


# ----------------------------------------------------------------- drum picture
def _mesh(ax, gid):
    found = [c for c in ax.collections if c.get_gid() == gid]
    assert len(found) == 1, gid
    return found[0]


@pytest.mark.parametrize("mix, fill, tilt", [
    (drumseg.Mixture.surface(10.0), 0.15, 0.4),
    (drumseg.Mixture.surface(10.0), 0.5, 0.0),
    (drumseg.Mixture.percolation(2.0), 0.7, -0.2),
])
def test_drum_colours_are_phi_on_the_streamline(mix, fill, tilt):
    sol = drumseg.solve(mix, 0.5, drum=drumseg.Drum(fill))
    ax = plot.drum(sol, resolution=24, tilt=tilt)
    geo = sol.drum.geometry()
    c = geo["cot_beta"]
    Rw = 1 / math.sin(geo["beta"])
    mesh = _mesh(ax, "bed")
    V = np.ma.getdata(mesh.get_array()).reshape(24, -1)
    P = mesh.get_coordinates()
    rho = np.hypot(P[..., 0], P[..., 1])
    # rings: constant radius along each vertex row, wall at the last row
    np.testing.assert_allclose(rho, rho[:, :1] * np.ones_like(rho), rtol=1e-12, atol=1e-12)
    assert rho[-1, 0] == pytest.approx(Rw, rel=1e-12)
    assert rho[0, 0] == pytest.approx(abs(c), rel=1e-12, abs=1e-12)
    # each ring's colour is phi_alpha at the deposition point of its mid streamline
    xs = np.sqrt(np.maximum(rho[:, 0] ** 2 - c * c, 0.0))
    xm = 0.5 * (xs[1:] + xs[:-1])
    ref = drumseg.solve(mix, 0.5, drum=sol.drum, x=xm).phi_alpha
    np.testing.assert_allclose(V, np.repeat(ref[:, None], V.shape[1], axis=1), rtol=1e-9, atol=1e-12)
    # the bed lies below the chord y = -cot(beta) (in the untilted frame)
    ct, st = math.cos(tilt), math.sin(tilt)
    Y0 = st * P[..., 0] + ct * P[..., 1]   # undo the clockwise tilt
    assert np.all(Y0 <= -c + 1e-9)
    if fill > 0.5:
        core = _mesh(ax, "dead_core")
        np.testing.assert_array_equal(np.ma.getdata(core.get_array()), 0.5)
        assert np.all(np.hypot(*np.moveaxis(core.get_coordinates(), -1, 0)) <= -c + 1e-12)
    else:
        assert not [cc for cc in ax.collections if cc.get_gid() == "dead_core"]
    # active layer: coloured by u_alpha along the chord
    act = _mesh(ax, "active_layer")
    A = act.get_coordinates()
    xa = 0.5 * (A[0, 1:, 0] + A[0, :-1, 0]) * ct - 0.5 * (A[0, 1:, 1] + A[0, :-1, 1]) * st
    ua = drumseg.solve(mix, 0.5, drum=sol.drum, x=xa).u_alpha
    np.testing.assert_allclose(np.ma.getdata(act.get_array()).ravel(), ua, rtol=1e-9, atol=1e-12)


def test_drum_pixel_colour():
    """A rendered pixel inside a ring has the colour of phi_alpha(+x) of that streamline."""
    from matplotlib import colormaps

    sol = drumseg.solve(drumseg.Mixture.surface(1.5), 0.5)   # fill 1/2: rho = x
    ax = plot.drum(sol, resolution=80, tilt=0.0, annotate=False, show_band=False)
    fig = ax.figure
    fig.set_dpi(100)
    fig.canvas.draw()
    img = np.asarray(fig.canvas.buffer_rgba())
    for xs in (0.15, 0.3, 0.45):
        px, py = ax.transData.transform((0.0, -xs))   # straight below the axis, radius xs
        rgb = img[int(round(img.shape[0] - py)), int(round(px)), :3] / 255.0
        phi = drumseg.solve(sol.mixture, 0.5, x=np.array([xs])).phi_alpha[0]
        np.testing.assert_allclose(rgb, colormaps["viridis"](phi)[:3], atol=0.02)


@pytest.mark.parametrize("valid", [
    [True, True, True], [False, True, False, False], [False] * 5, [True, False, True, False, True, False],
])
def test_invalid_runs_cover_exactly_the_invalid_rings(valid):
    runs = cross_section.invalid_runs(valid)
    covered = np.zeros(len(valid), bool)
    for i, j in runs:
        assert not covered[i:j + 1].any()
        covered[i:j + 1] = True
    np.testing.assert_array_equal(covered, ~np.asarray(valid))
    assert all(j + 1 < k for (_, j), (k, _) in zip(runs, runs[1:]))   # maximal runs


def test_drum_pieces_draw_a_precomputed_section():
    """The explorer's use: compute the section once, draw the pieces on its own axes."""
    sol = drumseg.solve(drumseg.Mixture.percolation(2.0), 0.4, drum=drumseg.Drum(0.7))
    sec = cross_section.section(sol, 12)
    assert sec.has_dead_core and sec.resolution == 12
    ax = plot.new_figure().add_subplot(1, 1, 1)
    mesh = plot.draw_bed(ax, sec, tilt=0.3)
    plot.draw_dead_core(ax, sec, tilt=0.3)
    plot.draw_flowing_layer(ax, sec, tilt=0.3)
    np.testing.assert_array_equal(np.ma.getdata(mesh.get_array()).reshape(12, -1)[:, 0], sec.phi_ring)
    assert np.all(np.ma.getdata(_mesh(ax, "dead_core").get_array()) == 0.4)
    # the same section through drum(): the same colours
    ax2 = plot.drum(sol, section=sec, tilt=0.3)
    np.testing.assert_array_equal(np.ma.getdata(_mesh(ax2, "bed").get_array()), np.ma.getdata(mesh.get_array()))


def test_no_pyplot_and_no_backend_change():
    """Plots and figures never touch matplotlib's global state (pyplot, the backend)."""
    import subprocess
    import sys

    # the raw rcParams entry: matplotlib.get_backend() itself imports pyplot to resolve "auto"
    code = ("import matplotlib, sys; b = dict.__getitem__(matplotlib.rcParams, 'backend'); "
            "import drumseg.plot, drumseg.figures, drumseg.maps, drumseg.printed, drumseg.cross_section; "
            "drumseg.plot.drum(drumseg.solve(drumseg.Mixture.surface(2.0), 0.5), resolution=4); "
            "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'; "
            "assert dict.__getitem__(matplotlib.rcParams, 'backend') == b, 'backend changed'")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr


def test_drum_bad_resolution():
    sol = drumseg.solve(drumseg.Mixture.identical(), 0.5)
    with pytest.raises(ValueError, match="resolution"):
        plot.drum(sol, resolution=2)


# ------------------------------------------------------------------- profile
def test_profile_shades_exactly_the_invalid_points():
    x = np.linspace(-0.99, 0.99, 199)
    sol = drumseg.solve(drumseg.Mixture.size(0.1, gamma_c=10.0), 0.5, x=x)
    ax = plot.profile(sol, ("u_alpha", "phi_alpha"))
    grey = [p for p in ax.patches if p.get_facecolor()[3] > 0]
    spans = [(p.get_x(), p.get_x() + p.get_width()) for p in grey]
    inside = np.array([any(a <= xi <= b for a, b in spans) for xi in x])
    np.testing.assert_array_equal(inside, ~sol.valid)
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert plot.VALIDITY_LABEL == "outside validity band (F not in (0,1))"
    assert plot.VALIDITY_LABEL in texts and plot.NOROOT_LABEL in texts
    y = ax.lines[0].get_ydata()
    np.testing.assert_array_equal(np.isnan(y), np.isnan(sol.u_alpha))


def test_profile_rejects_unknown_quantity():
    sol = drumseg.solve(drumseg.Mixture.identical(), 0.5)
    with pytest.raises(ValueError, match="quantity"):
        plot.profile(sol, "nonsense")
    with pytest.raises(ValueError, match="flow"):
        plot.profile(sol, "v")


# ------------------------------------------------------------------- heatmap
def test_heatmap_numpy_and_xarray_agree():
    xr = pytest.importorskip("xarray")
    s = np.geomspace(1, 100, 7)
    Phi = np.linspace(0.1, 0.9, 5)
    Z = np.add.outer(Phi, np.log(s))            # shape (len(y), len(x))
    ax1 = plot.heatmap(Z, x=s, y=Phi)
    assert ax1.get_xscale() == "log" and ax1.get_yscale() == "linear"
    da = xr.DataArray(Z.T, coords={"s": s, "Phi": Phi}, dims=("s", "Phi"), name="index")
    ax2 = plot.heatmap(xr.Dataset({"index": da}), var="index")
    m1, m2 = _mesh(ax1, "map"), _mesh(ax2, "map")
    np.testing.assert_array_equal(np.ma.getdata(m1.get_array()), np.ma.getdata(m2.get_array()))
    assert ax2.get_xlabel() == "s" and ax2.get_ylabel() == "Phi"
    with pytest.raises(ValueError, match="shape"):
        plot.heatmap(Z.T, x=s, y=Phi)
