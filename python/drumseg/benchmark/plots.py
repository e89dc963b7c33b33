"""Work-precision plots: one PNG per scene, log error against log seconds per point.

Drawn on a :class:`matplotlib.figure.Figure` with its own Agg canvas: no pyplot, no global
matplotlib state (a user's backend stays as it is).
"""

from __future__ import annotations

import math
import os
from typing import Dict, List, Optional

from .cases import ALL_CASES, TARGET_ERROR
from .report import summarize

__all__ = ["plot_work_precision"]

STYLES = {"closed-form": ("k", "o", "-"), "rk8pd": ("tab:blue", "s", "-"), "rkck": ("tab:orange", "^", "-"),
          "rkf45": ("tab:green", "v", "-"), "rk4imp": ("tab:red", "D", "-"), "msbdf": ("tab:purple", "P", "-"),
          "scipy-RK45": ("0.35", "o", "--"), "scipy-DOP853": ("0.55", "s", "--"),
          "scipy-LSODA": ("0.75", "^", "--")}


def plot_work_precision(records: List[dict], outdir: str, floors: Optional[Dict[str, float]] = None) -> List[str]:
    """One PNG per scene: log10 error against log10 seconds per point, a line per method.

    ``floors``: per scene, the accuracy of the reference (drawn as a grey band: errors below
    it are not resolved)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    os.makedirs(outdir, exist_ok=True)
    paths = []
    for scene in dict.fromkeys(r["scene"] for r in records):
        rs = [r for r in records if r["scene"] == scene]
        fig = Figure(figsize=(9.5, 5.4))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        floor = 1e-16
        for m in dict.fromkeys(r["method"] for r in rs):
            pts = sorted((r for r in rs if r["method"] == m), key=lambda r: -r["rtol"])
            xs = [r["seconds_per_point"] for r in pts if r["error"] is not None]
            ys = [max(r["error"], floor) for r in pts if r["error"] is not None]
            col, mk, ls = STYLES.get(m, ("c", "x", ":"))
            if not xs:
                ax.plot([], [], " ", label=f"{m}: failed at every rtol")
                continue
            ax.loglog(xs, ys, color=col, marker=mk, ls=ls, label=m, ms=5)
            placed = []
            for r in pts:
                if r["error"] is not None and r["rtol"] in (1e-4, 1e-8, 1e-12):
                    xy = (r["seconds_per_point"], max(r["error"], floor))
                    if any(abs(math.log10(xy[0] / a)) < 0.12 and abs(math.log10(xy[1] / b)) < 0.3 for a, b in placed):
                        continue  # would print on top of the previous label
                    placed.append(xy)
                    ax.annotate(f"{r['rtol']:.0e}", (r["seconds_per_point"], max(r["error"], floor)), fontsize=6,
                                color=col, xytext=(3, 3), textcoords="offset points")
            failed = [r for r in pts if r["error"] is None]
            if failed:
                bad = ", ".join(format(r["rtol"], ".0e") for r in failed)
                ax.plot([], [], " ", label=f"{m}: failed at rtol {bad}")
        ax.axhline(TARGET_ERROR, color="r", lw=0.8, ls=":")
        ax.text(ax.get_xlim()[0], TARGET_ERROR, " error 1e-8", color="r", fontsize=7, va="bottom")
        fl = (floors or {}).get(scene)
        if fl is None:
            fl = 1e-15 if (scene in ALL_CASES and ALL_CASES[scene].closed_form) else 1e-13
        ax.axhspan(floor * 0.5, max(fl, floor), color="0.9", zorder=0)
        ax.text(ax.get_xlim()[1], max(fl, floor), f"reference accuracy ~{max(fl, floor):.0e} ", color="0.4",
                fontsize=7, va="bottom", ha="right")
        ax.set_ylim(bottom=floor * 0.5)
        label = ALL_CASES[scene].label if scene in ALL_CASES else scene
        row = summarize(rs)[0]
        title = f"work-precision: {label}"
        if row["ratio"]:
            title += f"\nat error<=1e-8: {row['drumseg']['method']} is {row['ratio']:.0f}x faster than " \
                     f"{row['baseline']['method']}"
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("seconds per point (drumseg: solve_batch, one thread; SciPy: one call)")
        ax.set_ylabel("max abs error (profile both halves, index, u0)")
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        fig.tight_layout()
        path = os.path.join(outdir, f"wp_{scene}.png")
        fig.savefig(path, dpi=110)
        paths.append(path)
    return paths
