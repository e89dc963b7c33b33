"""The paper's figures 3-10 reproduced, with the errata overlays, and a drum picture.

Chakraborty, Nott & Ravi Prakash, "Analysis of radial segregation of granular mixtures
in a rotating drum", section "Model Predictions": every case at Phi = 0.5 in a
half-filled drum, profiles against the surface coordinate x in (-1, 1).

- Figs 3, 4 (labels shap_r1, shap_fi1): grains differing only in surface properties,
  s = 1.5 and 10 (pred8, closed form).
- Figs 5, 6 (pert1_u, pert1_fi): slightly different sizes, theta = 0.1, very smooth
  grains (gamma_c/gamma_a << 1). Figs 7, 8 (pert2_u, pert2_fi): very rough grains
  (gamma_c/gamma_a >> 1). MODEL.md erratum 4: the printed pert6/pert11 do not follow
  from the model's equations (A), (B); each figure draws the nonlinear solution of the
  model equations (solid), the first-order-in-theta solution derived from them
  (MODEL.md section 5, dotted) and the printed formula (dashed).
- Figs 9, 10 (perc_u, perc_fii): widely different sizes, percolation p = 2. MODEL.md
  erratum 3: the printed perc3 has the sign of the exponent reversed; the dashed curves
  show what the printed closure gives.
- ``fig_drum``: drum cross-sections coloured by the bed composition.
- ``fig_map``: the segregation index of the surface scene over (s, Phi).

``make_figures(out_dir)`` writes them all as PNG; each ``figNN()`` helper returns the
:class:`matplotlib.figure.Figure` so that its drawn data can be checked.
"""

from __future__ import annotations

import math
import pathlib
import textwrap
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from matplotlib.figure import Figure

from . import plot
from .printed import pert6, pert11, perc3_profile, size_first_order
from .scenes import Drum, Mixture
from .solution import Solution, default_x, solve
from . import sweep  # the public function drumseg.sweep

__all__ = [
    "PHI", "THETA", "SMOOTH", "ROUGH", "P_PERC", "FIGURES", "make_figures",
    "fig03", "fig04", "fig05", "fig06", "fig07", "fig08", "fig09", "fig10", "fig_drum", "fig_map",
]

PHI = 0.5                 # the paper: "The mean number fraction has been set to 0.5 in all the cases"
FILL = 0.5                # the paper's half-filled drum
THETA = 0.1               # figs 5-8: "for theta = 0.1"
SMOOTH = dict(gamma_a=1.0, gamma_c=0.1)   # "very smooth", gamma_c/gamma_a << 1
ROUGH = dict(gamma_a=1.0, gamma_c=10.0)   # "very rough",  gamma_c/gamma_a >> 1
P_PERC = 2.0              # figs 9, 10: "for p = 2"
S_VALUES = (1.5, 10.0)    # figs 3, 4
DPI = 120

_X = default_x(801)       # clustered towards x = +-1 where the profiles are steepest
_C_ALPHA, _C_BETA = "C0", "C1"


# ------------------------------------------------------------------------ helpers
def _figure(figsize=(10.0, 6.2)):
    """A profile figure: axes on the left, room for the legend on the right and the caption below."""
    fig = plot.new_figure(figsize)
    ax = fig.add_axes([0.07, 0.29, 0.6, 0.64])
    return fig, ax


def _legend(ax) -> None:
    plot.legend_lines_first(ax, fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)


def _caption(fig: Figure, text: str, width: int = 175) -> None:
    """Caption under the axes (what is drawn and which curve is which)."""
    fig.text(0.015, 0.012, textwrap.fill(text, width), ha="left", va="bottom", fontsize=7.5)


def _solve(mixture: Mixture) -> Solution:
    return solve(mixture, PHI, drum=Drum(FILL), x=_X)


def _band_text(sol: Solution) -> str:
    """The validity band of sol as text, e.g. '-0.41 < x < 0.47'."""
    xs = sol.x[sol.valid]
    if xs.size == 0:
        return "nowhere"
    return f"{xs.min():.2f} < x < {xs.max():.2f}"


def _noroot_text(sol: Solution) -> str:
    nan = np.isnan(sol.u_alpha)
    if not nan.any():
        return ""
    return (f" The closure (A) has no root in [0, 1] for x < {sol.x[~nan].min():.3f} on the erosion half "
            "(MODEL.md section 2: F -> 1 and phi collapses to 0 there), so the model curves stop there "
            "(hatched gap): the profile is undefined, not zero.")


# ------------------------------------------------------------------- figures 3, 4
def _surface(quantity: str, number: int) -> Figure:
    sols = [_solve(Mixture.surface(s)) for s in S_VALUES]
    fig, ax = _figure()
    sym = plot.QUANTITY_LABELS[quantity]
    plot.profile(sols, quantity, ax=ax, labels=[f"{sym}, s = {s:g}" for s in S_VALUES],
                 colors=["C0", "C3"], gid="model:", legend=False)
    _legend(ax)
    where = "active layer" if quantity == "u_alpha" else "passive layer (interface)"
    ax.set_title(f"Fig. {number}: {sym} in the {where}, grains differing only in surface properties",
                 fontsize=10)
    ax.set_ylabel(sym)
    ax.set_ylim(-0.02, 1.0)
    _caption(fig, (
        f"Paper's Fig. {number} (label {'shap_r1' if number == 3 else 'shap_fi1'}): number fraction of the "
        f"rougher species alpha in the {where} along the interface, Mixture.surface(s) (c_alpha = s c_beta, all "
        "gamma^a equal), Phi = 0.5, half-filled drum; pred8 in closed form. The rougher grains are depleted "
        "at both ends and gather in the core, more so for larger s. Grey: outside the closure's validity band "
        f"0 < F < 1 (s = 1.5: {_band_text(sols[0])}; s = 10: {_band_text(sols[1])}; darker where both are "
        "outside; dotted lines: band edges), where the slope function F = f^a(psi) has no real slope psi."))
    return fig


def fig03() -> Figure:
    """Fig. 3: u_alpha against x, surface scene s = 1.5 and 10 (pred8)."""
    return _surface("u_alpha", 3)


def fig04() -> Figure:
    """Fig. 4: phi_alpha against x, surface scene s = 1.5 and 10 (pred8)."""
    return _surface("phi_alpha", 4)


# ------------------------------------------------------------------- figures 5-8
def _size(kind: str, layer: str, number: int) -> Figure:
    params = SMOOTH if kind == "smooth" else ROUGH
    mix = Mixture.size(THETA, **params)
    sol = _solve(mix)
    ratio = params["gamma_c"] / params["gamma_a"]
    qa, qb = ("u_alpha", "u_beta") if layer == "u" else ("phi_alpha", "phi_beta")
    sa, sb = plot.QUANTITY_LABELS[qa], plot.QUANTITY_LABELS[qb]
    fig, ax = _figure()
    plot.profile(sol, (qa, qb), ax=ax, labels=[f"{sa} (model equations)", f"{sb} (model equations)"],
                 colors=[_C_ALPHA, _C_BETA], gid="model:", legend=False)
    # first order in theta, derived from the same equations (MODEL.md section 5)
    u1, p1 = size_first_order(_X, mix, PHI)
    a1 = u1 if layer == "u" else p1
    ax.plot(_X, a1, ":", color=_C_ALPHA, lw=1.4, label=f"{sa}, first order in $\\vartheta$ (MODEL.md §5)",
            gid=f"first:{qa}")
    ax.plot(_X, 1.0 - a1, ":", color=_C_BETA, lw=1.4, label=f"{sb}, first order in $\\vartheta$", gid=f"first:{qb}")
    # the paper's printed closed forms
    if kind == "smooth":
        up, pp = pert6(_X, THETA, ratio, PHI)
        name = "pert6"
    else:
        up, pp = pert11(_X, THETA, PHI)
        name = "pert11"
    ap = up if layer == "u" else pp
    ax.plot(_X, ap, "--", color=_C_ALPHA, lw=1.2, label=f"{sa} as printed ({name})", gid=f"printed:{qa}")
    ax.plot(_X, 1.0 - ap, "--", color=_C_BETA, lw=1.2, label=f"{sb} as printed ({name})", gid=f"printed:{qb}")
    where = "active layer" if layer == "u" else "passive layer (interface)"
    adj = "very smooth" if kind == "smooth" else "very rough"
    ax.set_title(f"Fig. {number}: {sa}, {sb} in the {where}, slightly different sizes, {adj} grains",
                 fontsize=10)
    ax.set_ylabel(f"{sa}, {sb}")
    if kind == "rough" and layer == "u":
        ax.set_ylim(0.3, 0.7)   # the rough-grain active layer stays within a few per cent of Phi
    else:
        ax.set_ylim(-0.02, 1.02)
    _legend(ax)
    label = {5: "pert1_u", 6: "pert1_fi", 7: "pert2_u", 8: "pert2_fi"}[number]
    printed = ("u = Phi + theta (g_c/g_a) Phi(1-Phi) ln(1-x^2)" if kind == "smooth"
               else "u = Phi - theta Phi(1-Phi) ln(1-x^2)")
    finding = (
        "The model equations give the small grains slightly depleted on the innermost streamline "
        "(phi(0) = Phi - theta Phi(1-Phi)), enriched at mid-radius and depleted towards the deposition end and the wall; "
        "the first-order solution, with amplitude theta g_a/g_c, follows them until u nears 0 or 1. The printed "
        "pert6 is nearly flat (amplitude theta g_c/g_a = 0.01) and would need F outside (0,1) (K0 < 0)."
        if kind == "smooth" else
        "The model equations follow pert11 near the core, where K0 ~ g_c/g_a, and turn away from it towards "
        "the ends, where K0 changes sign (F leaves (0,1)) at x ~ 0.9; the printed pert11 diverges "
        "logarithmically at x = +-1.")
    _caption(fig, (
        f"Paper's Fig. {number} (label {label}): alpha (smaller) and beta (larger) grains in the {where}, "
        f"Mixture.size(theta = {THETA:g}, gamma_a = {params['gamma_a']:g}, gamma_c = {params['gamma_c']:g}), Phi = 0.5, "
        f"half fill. Solid: nonlinear solution of the model equations (drumseg.solve). Dotted: first order "
        f"in theta from the same equations. Dashed: the paper's {name} as printed ({printed}); MODEL.md "
        f"erratum 4: it does not follow from the model's equations. {finding} Grey: outside the validity "
        f"band 0 < F < 1 (valid only for {_band_text(sol)}).{_noroot_text(sol)}"))
    return fig


def fig05() -> Figure:
    """Fig. 5: u_alpha, u_beta, small size difference theta = 0.1, very smooth grains."""
    return _size("smooth", "u", 5)


def fig06() -> Figure:
    """Fig. 6: phi_alpha, phi_beta, small size difference theta = 0.1, very smooth grains."""
    return _size("smooth", "phi", 6)


def fig07() -> Figure:
    """Fig. 7: u_alpha, u_beta, small size difference theta = 0.1, very rough grains."""
    return _size("rough", "u", 7)


def fig08() -> Figure:
    """Fig. 8: phi_alpha, phi_beta, small size difference theta = 0.1, very rough grains."""
    return _size("rough", "phi", 8)


# ------------------------------------------------------------------- figures 9, 10
def _perc(layer: str, number: int) -> Figure:
    mix = Mixture.percolation(P_PERC)
    sol = _solve(mix)
    printed = perc3_profile(mix, PHI, _X)   # the model's closure with p -> -p (MODEL.md erratum 3)
    qa, qb = ("u_alpha", "u_beta") if layer == "u" else ("phi_alpha", "phi_beta")
    sa, sb = plot.QUANTITY_LABELS[qa], plot.QUANTITY_LABELS[qb]
    fig, ax = _figure()
    plot.profile(sol, (qa, qb), ax=ax,
                 labels=[f"{sa} (model: $\\phi_\\alpha = ue^{{pu}}/(ue^{{pu}}+1-u)$)", f"{sb} (model)"],
                 colors=[_C_ALPHA, _C_BETA], gid="model:", legend=False)
    plot.profile(printed, (qa, qb), ax=ax,
                 labels=[f"{sa} as printed (perc3): $\\phi_\\alpha = u/(u+(1-u)e^{{pu}})$", f"{sb} as printed (perc3)"],
                 colors=[_C_ALPHA, _C_BETA], linestyle="--", lw=1.2, shade=False, gid="printed:", legend=False)
    where = "active layer" if layer == "u" else "passive layer (interface)"
    ax.set_title(f"Fig. {number}: {sa}, {sb} in the {where}, grains differing widely in size (p = {P_PERC:g})",
                 fontsize=10)
    ax.set_ylabel(f"{sa}, {sb}")
    ax.set_ylim(-0.02, 1.02)
    _legend(ax)
    label = "perc_u" if number == 9 else "perc_fii"
    _caption(fig, (
        f"Paper's Fig. {number} (label {label}): alpha (smaller) and beta (larger) grains in the {where}, "
        f"Mixture.percolation(p = {P_PERC:g}) (capture of the small alpha grains raised by m_alpha = exp(p u_alpha), the "
        "screening of the large grains from the interface by percolated small ones), Phi = 0.5, half fill. "
        "Solid: the model, phi = u e^{pu}/(u e^{pu} + 1 - u): small grains in the core, large grains at the "
        "ends, as the paper's text says. Dashed: the profile the printed perc3, phi = u/(u + (1-u) e^{+pu}), "
        "gives (du/dt = u - phi in t = -ln(1-x^2), u(0) = Phi): the small grains at the ends instead, "
        "MODEL.md erratum 3. Grey: outside the validity band 0 < F < 1 of the model curves "
        f"(valid for {_band_text(sol)})."))
    return fig


def fig09() -> Figure:
    """Fig. 9: u_alpha, u_beta, percolation p = 2, model and printed perc3."""
    return _perc("u", 9)


def fig10() -> Figure:
    """Fig. 10: phi_alpha, phi_beta, percolation p = 2, model and printed perc3."""
    return _perc("phi", 10)


# ------------------------------------------------------------------- drum pictures
#: (mixture, fill) of the drum cross-sections of :func:`fig_drum`.
DRUM_CASES = (
    (Mixture.surface(10.0), 0.5),
    (Mixture.surface(10.0), 0.15),
    (Mixture.percolation(P_PERC), 0.7),
)


def fig_drum(cases: Sequence[Tuple[Mixture, float]] = DRUM_CASES, tilt: float = math.radians(30.0),
             resolution: int = 140) -> Figure:
    """Drum cross-sections coloured by the bed composition phi_alpha per streamline.

    Parameters
    ----------
    cases : sequence of (Mixture, fill)
        One panel each, Phi = 0.5.
    tilt : float
        Picture rotated clockwise by this angle (a repose angle), radians.
    resolution : int
        Streamline rings per panel.

    Returns
    -------
    matplotlib.figure.Figure
        Panel axes in ``fig.axes`` order of ``cases`` (colour bars follow them).
    """
    n = len(cases)
    fig = plot.new_figure((5.6 * n, 6.4))
    axes = [fig.add_subplot(1, n, i + 1) for i in range(n)]
    for ax, (mix, fill) in zip(axes, cases):
        sol = solve(mix, PHI, drum=Drum(fill))
        plot.drum(sol, ax=ax, resolution=resolution, tilt=tilt, colorbar=False, legend=False,
                  title=f"{mix!r}, fill = {fill:g}\nphi_core = {sol.phi_core:.3f}, index = {sol.index:.3f}")
    fig.subplots_adjust(left=0.04, right=0.9, top=0.86, bottom=0.22, wspace=0.15)
    seen = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            key = "dead core" if lab.startswith("dead core") else lab
            seen.setdefault(key, (h, lab))
    fig.legend([h for h, _ in seen.values()], [lab for _, lab in seen.values()], loc="lower center",
               bbox_to_anchor=(0.47, 0.085), ncol=4, fontsize=8, frameon=False)
    cax = fig.add_axes([0.92, 0.25, 0.012, 0.55])
    mesh = [c for c in axes[0].collections if c.get_gid() == "bed"][0]
    cb = fig.colorbar(mesh, cax=cax)
    cb.set_label(r"$\phi_\alpha$ (bed, by streamline);  $u_\alpha$ (active layer)")
    fig.suptitle("Drum cross-sections (Phi = 0.5): bed composition on each circular streamline = "
                 r"$\phi_\alpha(+x)$ at its deposition-side exit point", fontsize=11)
    fig.text(0.02, 0.012, textwrap.fill(
        "Drum axis at the origin, lengths in units of the free surface's half-length L; picture tilted by a "
        "30 degree repose angle, drum turning clockwise (deposition at x > 0, erosion at x < 0). Active layer "
        "(exaggerated thickness ~ 1 - x^2) coloured by u_alpha(x). Hatched: streamlines deposited outside the "
        "closure's validity band 0 < F < 1. For fill > 1/2 the dead core (dashed) never reaches the surface and "
        "is taken to keep the loaded composition Phi (MODEL.md section 4). Rougher (surface scene) or smaller "
        "(percolation) alpha grains gather in the core and are depleted near the wall.", 230),
        fontsize=7.5, ha="left", va="bottom")
    return fig


# ------------------------------------------------------------------------ a map
def fig_map(n_s: int = 36, n_phi: int = 36) -> Figure:
    """Segregation index of the surface scene over (s, Phi), half-filled drum.

    One :func:`drumseg.sweep` call, drawn with :func:`drumseg.plot.heatmap` (log s axis). With 16
    or more Phi values the map takes its variance table (docs/methods.md), within the requested
    accuracy (rtol 1e-8) of :func:`drumseg.solve` point by point (pred8), not bit for bit.
    """
    s = np.geomspace(1.01, 100.0, n_s)
    Phi = np.linspace(0.02, 0.98, n_phi)
    ds = sweep("surface", s=s, Phi=Phi, fill=FILL, outputs=("index",), progress=False)
    Z = ds["index"].transpose("Phi", "s").values
    fig = plot.new_figure((7.6, 6.0))
    ax = fig.add_axes([0.1, 0.24, 0.72, 0.68])
    plot.heatmap(Z, x=s, y=Phi, ax=ax, levels=[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9],
                 vmin=0.0, vmax=1.0, clabel="segregation index (0 mixed, 1 segregated)",
                 xlabel=r"$s = \gamma^c_\alpha / \gamma^c_\beta$ (relative roughness of $\alpha$)",
                 ylabel=r"$\Phi$ (mean number fraction of $\alpha$)",
                 title="Surface scene, half-filled drum: intensity of segregation")
    _caption(fig, (
        "Intensity of segregation sqrt(<(phi - Phi)^2>_area / (Phi(1-Phi))) over the bed (MODEL.md section 7) "
        "for grains differing only in surface properties (pred8), as a function of the capture ratio s and the "
        "loading Phi. Segregation grows with s; at large s it is strongest for a minority of the rougher species."),
        width=135)
    return fig


#: File stem -> figure builder, in the order :func:`make_figures` writes them.
FIGURES: Dict[str, Callable[[], Figure]] = {
    "fig03_surface_u": fig03,
    "fig04_surface_phi": fig04,
    "fig05_size_smooth_u": fig05,
    "fig06_size_smooth_phi": fig06,
    "fig07_size_rough_u": fig07,
    "fig08_size_rough_phi": fig08,
    "fig09_percolation_u": fig09,
    "fig10_percolation_phi": fig10,
    "fig_drum": fig_drum,
    "fig_map_surface_index": fig_map,
}


def make_figures(out_dir, names: Optional[Sequence[str]] = None, dpi: int = DPI) -> List[pathlib.Path]:
    """Write the paper's figures 3-10, the drum cross-sections and a map as PNG files.

    Parameters
    ----------
    out_dir : str or os.PathLike
        Directory (created if missing).
    names : sequence of str, optional
        Subset of :data:`FIGURES` keys; default all.
    dpi : int
        Resolution of the PNGs.

    Returns
    -------
    list of pathlib.Path
        The files written, in order.
    """
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    names = list(FIGURES) if names is None else list(names)
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise ValueError(f"unknown figure names {unknown}; choose from {list(FIGURES)}")
    paths = []
    for name in names:
        fig = FIGURES[name]()
        path = out / f"{name}.png"
        fig.savefig(path, dpi=dpi)
        paths.append(path)
    return paths
