"""The exported picture (PNG): the current point drawn with drumseg.plot, as the figures are.

Matplotlib on an Agg canvas (no pyplot): the cross-section (:func:`drumseg.plot.drum` with the
explorer's Section) beside the u and phi profiles (:func:`drumseg.plot.profile`, validity band
shaded), the paper's closed forms and a measured profile when they are shown on the page.
"""

from __future__ import annotations

import io
import textwrap

import numpy as np

from .. import plot
from .shapes import TILT
from .state import PointResult

__all__ = ["png"]


def png(result: PointResult, show_printed: bool = False, measured=None, dpi: int = 110) -> bytes:
    """The current point as a PNG image (bytes).

    Parameters
    ----------
    result : PointResult
    show_printed : bool
        Draw the paper's closed forms (dashed) on the profiles.
    measured : xarray.Dataset, optional
        A measured profile, drawn with its error bars on the phi profile.
    dpi : int
    """
    fig = plot.new_figure((13.0, 6.0))
    if not result.ok:
        fig.text(0.5, 0.5, textwrap.fill(result.status_text, 100), ha="center", va="center")
        return _to_png(fig, dpi)
    sol = result.solution
    ax_drum = fig.add_axes([0.03, 0.1, 0.4, 0.8])
    plot.drum(sol, ax=ax_drum, section=result.section, tilt=TILT, legend=False, colorbar=True,
              title=f"{sol.mixture!r}, Phi = {sol.Phi:g}, fill = {sol.drum.fill:g}\n"
                    f"index = {sol.index:.4g}, phi_core = {sol.phi_core:.4g}, method {sol.method}")
    for k, q in enumerate(("u_alpha", "phi_alpha")):
        ax = fig.add_axes([0.53, 0.56 - 0.45 * k, 0.44, 0.36])
        plot.profile(sol, q, ax=ax, labels=["model"], legend=False)
        if show_printed:
            for c in result.curves:
                ax.plot(sol.x, getattr(c, q), "--" if c.printed else ":", lw=1.2, label=c.label)
        if q == "phi_alpha" and measured is not None:
            keep = np.asarray(measured["count"].values) > 0
            ax.errorbar(measured["x"].values[keep], measured["phi_alpha"].values[keep],
                        yerr=measured["phi_alpha_err"].values[keep], fmt="o", ms=3, color="k", label="measured")
        ax.set_ylim(-0.02, 1.02)
        plot.legend_lines_first(ax, fontsize=7)
    fig.text(0.53, 0.02, textwrap.fill(result.status_text, 110), fontsize=7)
    return _to_png(fig, dpi)


def _to_png(fig, dpi: int) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()
