"""Figures of a measured profile (matplotlib's object interface only: no pyplot, no global state)."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_profile", "plot_index_series", "plot_cross_section"]


def _new_figure(ncols: int):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.0 * ncols, 4.0), layout="constrained")
    return fig, [fig.add_subplot(1, ncols, i + 1) for i in range(ncols)]


def plot_profile(ds, ax=None):
    """Draw the measured phi_alpha(x) with its standard errors (and the bin widths).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`drumseg.measure`.
    ax : matplotlib Axes, optional
        Draw the profile there; without it a new Figure holds two panels, the profile and
        the index series (:func:`plot_index_series`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if ax is None:
        fig, (ax, ax2) = _new_figure(2)
        plot_index_series(ds, ax2)
    else:
        fig = ax.figure
    x = ds["x"].values
    xerr = np.vstack([x - ds["x_lo"].values, ds["x_hi"].values - x])
    a = ds.attrs
    ax.errorbar(x, ds["phi_alpha"].values, yerr=ds["phi_alpha_err"].values, xerr=xerr, fmt="o", ms=4,
                capsize=2, label=f"measured ({a.get('n_steady', '?')} snapshots)")
    Phi = float(ds["Phi"])
    ax.axhline(Phi, ls=":", c="0.5", label=f"Phi = {Phi:.3f}")
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("x (deposition half: streamline leaving the surface at x)")
    ax.set_ylabel(f"phi_alpha ({a.get('fraction', '')} fraction of type {a.get('alpha', '?')})")
    ax.set_title(f"fill {a.get('fill', float('nan')):.3f}, surface {a.get('surface_angle', float('nan')):.1f} deg, "
                 f"index {float(ds['index']):.3f} +- {float(ds['index_err']):.3f}", fontsize=9)
    ax.legend(fontsize=8)
    return fig


def plot_index_series(ds, ax=None):
    """The index of every snapshot against its number, the steady window shaded."""
    if ax is None:
        fig, (ax,) = _new_figure(1)
    else:
        fig = ax.figure
    k = ds["snapshot"].values
    ax.plot(k, ds["index_series"].values, ".-", ms=3, lw=0.8)
    k0 = int(ds.attrs.get("steady_from", 0))
    ax.axvspan(k0, k[-1], color="C2", alpha=0.12, label="steady window")
    ax.axhline(float(ds["index"]), c="C3", lw=1, label=f"index {float(ds['index']):.3f}")
    ax.set_xlabel("snapshot k")
    ax.set_ylabel("segregation index of the snapshot")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    return fig


def plot_cross_section(snapshot, ds, k=None, ax=None):
    """One snapshot in the drum: grains by species, the bed (solid) and the flowing layer
    (faint), the fitted surface line and the flowing layer's lower edge delta(s).

    Parameters
    ----------
    snapshot : Snapshot
        A 2-D snapshot (or a 3-D one seen along its axis z).
    ds : xarray.Dataset
        The :func:`drumseg.measure` result the snapshot belongs to.
    k : int, optional
        Its index in ``ds.snapshot`` (for its own surface line); default the steady mean line.
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    import math

    from matplotlib.collections import EllipseCollection

    if ax is None:
        fig, (ax,) = _new_figure(1)
        fig.set_size_inches(5.0, 5.0)
    else:
        fig = ax.figure
    a = ds.attrs
    cx, cy, R, L = a["centre_x"], a["centre_y"], a["drum_radius"], a["L"]
    ang = a["surface_angle"] if k is None else float(ds["surface_angle_series"][k])
    d = a["surface_offset"] if k is None else float(ds["surface_offset_series"][k])
    sign = -1.0 if a["rotation"] == "cw" else 1.0
    th = math.radians(ang)
    e_s, e_n = np.array([math.cos(th), math.sin(th)]), np.array([-math.sin(th), math.cos(th)])
    px, py = snapshot.x - cx, snapshot.y - cy
    s = px * e_s[0] + py * e_s[1]
    depth = -(px * e_n[0] + py * e_n[1]) - d
    delta = np.interp(sign * s / L, ds["s_over_L"].values, ds["layer_thickness"].values)
    bed = depth > np.where(np.abs(s) < L, delta, 0.0)
    is_a = snapshot.type == a["alpha"]
    rad = snapshot.radius if snapshot.radius is not None else np.full(px.size, R / 80)
    colours = np.where(is_a[:, None], np.array([[0.12, 0.47, 0.71]]), np.array([[0.89, 0.47, 0.10]]))
    rgba = np.c_[colours, np.where(bed, 1.0, 0.3)]
    ax.add_collection(EllipseCollection(2 * rad, 2 * rad, 0, units="xy", offsets=np.c_[px, py],
                                        offset_transform=ax.transData, facecolors=rgba, edgecolors="none"))
    t = np.linspace(0, 2 * np.pi, 361)
    ax.plot(R * np.cos(t), R * np.sin(t), c="k", lw=1)
    foot = -d * e_n  # the chord's midpoint: d below the centre along the normal
    ends = np.array([foot - L * e_s, foot + L * e_s])
    ax.plot(ends[:, 0], ends[:, 1], c="k", lw=1, ls="--", label=f"surface {ang:.1f} deg")
    sl = np.linspace(-1, 1, 101)
    dl = np.interp(sign * sl, ds["s_over_L"].values, ds["layer_thickness"].values)
    edge = foot[None, :] + (sl * L)[:, None] * e_s[None, :] - dl[:, None] * e_n[None, :]
    ax.plot(edge[:, 0], edge[:, 1], c="C3", lw=1.2, label="bed / flowing layer")
    ax.plot([0], [0], "k+")
    ax.set_aspect("equal")
    ax.set_xlim(-1.05 * R, 1.05 * R)
    ax.set_ylim(-1.05 * R, 1.05 * R)
    ax.set_axis_off()
    ax.legend(loc="upper left", fontsize=8, frameon=False)
    ax.set_title(f"type {a['alpha']} (blue) and {a.get('beta_species', '')} (orange); faint: flowing layer",
                 fontsize=9)
    return fig
