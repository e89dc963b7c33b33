"""Figures of fits: data with errors, the fitted models, and the normalised residuals.

Built on :class:`matplotlib.figure.Figure` (no pyplot, no global state): the caller saves it.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

__all__ = ["plot_fits"]

_COLOURS = ("C3", "C0", "C2", "C1", "C4", "C5")


def _label(res) -> str:
    vals = ", ".join(f"{k} = {res.values[k]:.3g} ± {res.errors[k]:.2g}" for k in res.free)
    return f"{res.scene}: {vals}; χ²/ndf = {res.chi2:.3g}/{res.ndf}"


def plot_fits(results: Sequence, fig=None, labels: Optional[Sequence[str]] = None, title: Optional[str] = None):
    """One figure for fits of the same data: data and models above, residuals below.

    A profile is drawn against x (bins as horizontal bars, the model's bin means as open
    markers, its point profile phi_alpha(x) as a line); metrics against their observation.
    """
    from matplotlib.figure import Figure

    if not results:
        raise ValueError("plot_fits needs at least one FitResult")
    data = results[0].data
    fig = fig or Figure(figsize=(7.0, 5.6), layout="constrained")
    ax, axr = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": (3, 1.3)})
    labels = list(labels) if labels is not None else [_label(r) for r in results]
    profile = [b for b in data.blocks if b.what == "phi_alpha"]
    if profile and len(data.conditions) == 1:
        b = profile[0]
        xerr = None if b.x_lo is None else np.vstack([b.x - b.x_lo, b.x_hi - b.x])
        ax.errorbar(b.x, b.y, yerr=b.err, xerr=xerr, fmt="o", color="k", ms=4, capsize=2, label="data", zorder=5)
        lo = float(b.x_lo.min() if b.x_lo is not None else b.x.min())
        hi = float(b.x_hi.max() if b.x_hi is not None else b.x.max())
        xs = np.linspace(max(lo - 0.05, 1e-3), min(hi + 0.02, 1 - 1e-6), 300)
        xpos = b.x
        ax.set_ylabel(r"$\phi_\alpha$ (bed, per streamline)")
        axr.set_xlabel(r"$x$ (deposition half; streamline radius $\rho = \sqrt{x^2 + \cot^2\beta}$)")
    else:
        xpos = np.arange(data.size, dtype=float)
        ax.errorbar(xpos, data.y, yerr=data.err, fmt="o", color="k", ms=4, capsize=2, label="data", zorder=5)
        axr.set_xticks(xpos)
        axr.set_xticklabels(data.labels(), rotation=60, ha="right", fontsize=7)
        ax.set_ylabel("metric")
    n = len(results)
    for i, (res, lab) in enumerate(zip(results, labels)):
        col = _COLOURS[i % len(_COLOURS)]
        if profile and len(data.conditions) == 1 and np.isfinite(res.chi2):
            ax.plot(xs, res.model(xs), "-", color=col, lw=1.4, label=lab)
            k = profile[0].y.size
            ax.plot(xpos, res.prediction[:k], "s", mfc="none", color=col, ms=6)
        else:
            ax.plot(xpos, res.prediction, "s", mfc="none", color=col, ms=6, label=lab)
        off = (i - (n - 1) / 2) * 0.006 * (1 if profile else 20)
        axr.plot(np.asarray(xpos)[:res.residuals.size] + off, res.residuals, "o", color=col, ms=4)
    axr.axhline(0, color="0.5", lw=0.8)
    for s in (-2, 2):
        axr.axhline(s, color="0.8", lw=0.6, ls="--")
    axr.set_ylabel("(model − data)/σ")
    ax.legend(fontsize=7.5, loc="best")
    frac = data.fraction
    if title is None:
        c = data.conditions[0]
        title = (f"fit to {data.size} observations" + (f" ({frac} fraction)" if frac else "")
                 + (f"; the data's Φ = {c['Phi']:.3g}, fill = {c['fill']:.3g}" if len(data.conditions) == 1 else ""))
    ax.set_title(title, fontsize=9)
    return fig
