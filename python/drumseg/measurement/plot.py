"""Figures of a measured profile (matplotlib's object interface only: no pyplot, no global state)."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_profile", "plot_index_series"]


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
