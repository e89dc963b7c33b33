"""Tables of the benchmark's records: the target table, the auto table, the tolerance table.

:func:`format_table` prints them as text, :func:`markdown_report` writes the generated part of
bench/README_wp.md, :func:`summary_json` the summary stored with the records.
"""

from __future__ import annotations

import statistics
from typing import List, Optional

from .cases import ALL_CASES, TARGET_ERROR
from .timing import MAP_METHOD, MAP_PHI_POINTS

__all__ = ["summarize", "auto_choice", "auto_table", "format_table", "markdown_report", "summary_json"]


def summary_json(records: List[dict]) -> List[dict]:
    """:func:`summarize` with each configuration cut to (method, rtol, error, seconds_per_point)."""
    out = []
    for row in summarize(records):
        d, b, b45, dm = row["drumseg"], row["baseline"], row["baseline_rk45"], row["map"]
        out.append({"scene": row["scene"], "tol": row["tol"], "ratio": row["ratio"], "ratio_rk45": row["ratio_rk45"],
                    "ratio_map": row["ratio_map"],
                    "map": dm and {k: dm[k] for k in ("method", "rtol", "error", "seconds_per_point")},
                    "drumseg": d and {k: d[k] for k in ("method", "rtol", "error", "seconds_per_point")},
                    "baseline": b and {k: b[k] for k in ("method", "rtol", "error", "seconds_per_point")},
                    "baseline_rk45": b45 and {k: b45[k] for k in ("method", "rtol", "error", "seconds_per_point")}})
    return out


def _best(records: List[dict], scene: str, pred, tol: float) -> Optional[dict]:
    ok = [r for r in records if r["scene"] == scene and pred(r["method"]) and r["error"] is not None
          and r["error"] <= tol]
    return min(ok, key=lambda r: r["seconds_per_point"]) if ok else None


def summarize(records: List[dict], tol: float = TARGET_ERROR) -> List[dict]:
    """Per scene: the fastest drumseg configuration for one point alone and the fastest SciPy
    configuration reaching error <= tol, and their ratio (also against RK45 alone); and, where
    it applies, the map path (MAP_METHOD) against the same SciPy figure."""
    out = []
    for scene in dict.fromkeys(r["scene"] for r in records):
        d = _best(records, scene, lambda m: not m.startswith("scipy-") and m != MAP_METHOD, tol)
        dm = _best(records, scene, lambda m: m == MAP_METHOD, tol)
        b = _best(records, scene, lambda m: m.startswith("scipy-"), tol)
        b45 = _best(records, scene, lambda m: m == "scipy-RK45", tol)
        row = {"scene": scene, "tol": tol, "drumseg": d, "baseline": b, "baseline_rk45": b45, "map": dm,
               "ratio": b["seconds_per_point"] / d["seconds_per_point"] if d and b else None,
               "ratio_rk45": b45["seconds_per_point"] / d["seconds_per_point"] if d and b45 else None,
               "ratio_map": b["seconds_per_point"] / dm["seconds_per_point"] if dm and b else None}
        out.append(row)
    return out


def _per_point(method: str) -> bool:
    """A method solve() can use for one point (auto's choices), not a SciPy baseline or the map path."""
    return not method.startswith("scipy-") and method != MAP_METHOD


def auto_choice(records: List[dict], scene: str, rtol: float) -> Optional[dict]:
    """The cheapest drumseg method meeting error <= rtol at the requested rtol itself."""
    ok = [r for r in records if r["scene"] == scene and r["rtol"] == rtol and _per_point(r["method"])
          and r["error"] is not None and r["error"] <= rtol]
    return min(ok, key=lambda r: r["seconds_per_point"]) if ok else None


def auto_table(records: List[dict]) -> List[dict]:
    """Per (scene, rtol): the cheapest method meeting error <= rtol at that rtol, and what the
    core's "auto" picked (``auto_method`` of the records, asked of the core) and what that costs
    (None when that method was not measured there)."""
    rows = []
    keys = dict.fromkeys((r["scene"], r["rtol"]) for r in records if _per_point(r["method"]))
    for scene, rtol in keys:
        rs = [r for r in records if r["scene"] == scene and r["rtol"] == rtol and _per_point(r["method"])]
        am = (rs[0].get("auto_method") or "").replace("ode-", "")
        rows.append({"scene": scene, "rtol": rtol, "kappa": rs[0].get("kappa"), "u_inf": rs[0].get("u_inf"),
                     "lam_wall": rs[0].get("lam_wall"), "best": auto_choice(records, scene, rtol),
                     "auto": next((r for r in rs if r["method"] == am), None), "auto_method": am,
                     "auto_measured": any(r["method"] == am for r in rs)})
    return rows


def _fmt(v, spec):
    return "-" if v is None else format(v, spec)


def format_table(records: List[dict], tol: float = TARGET_ERROR) -> str:
    lines = []
    lines.append(f"{'scene':22s} {'method':13s} {'rtol':>7s} {'error':>9s} {'us/point':>10s} {'nfev':>8s} "
                 f"{'RK45 us':>10s} {'speedup':>8s}")
    for r in records:
        sp = (r["baseline_seconds_per_point"] / r["seconds_per_point"]
              if r["baseline_seconds_per_point"] and not r["method"].startswith("scipy-") else None)
        lines.append(f"{r['scene']:22s} {r['method']:13s} {r['rtol']:7.0e} {_fmt(r['error'], '9.2e')} "
                     f"{r['seconds_per_point'] * 1e6:10.1f} {_fmt(r['nfev'], '8.0f')} "
                     f"{_fmt(r['baseline_seconds_per_point'] and r['baseline_seconds_per_point'] * 1e6, '10.0f')} "
                     f"{_fmt(sp, '8.0f')}")
    lines.append("")
    lines.append(f"At error <= {tol:g}: fastest drumseg vs fastest plain SciPy (both from this run)")
    lines.append(f"{'scene':22s} {'drumseg':24s} {'us':>9s} {'scipy':24s} {'us':>11s} {'ratio':>8s} {'vs RK45':>8s} "
                 f"{'map us':>8s} {'map ratio':>9s}")
    for row in summarize(records, tol):
        d, b, dm = row["drumseg"], row["baseline"], row["map"]
        dn = f"{d['method']}@{d['rtol']:.0e}" if d else "none"
        bn = f"{b['method']}@{b['rtol']:.0e}" if b else "none"
        lines.append(f"{row['scene']:22s} {dn:24s} {_fmt(d and d['seconds_per_point'] * 1e6, '9.1f')} {bn:24s} "
                     f"{_fmt(b and b['seconds_per_point'] * 1e6, '11.0f')} {_fmt(row['ratio'], '8.0f')} "
                     f"{_fmt(row['ratio_rk45'], '8.0f')} {_fmt(dm and dm['seconds_per_point'] * 1e6, '8.2f')} "
                     f"{_fmt(row['ratio_map'], '9.0f')}")
    lines.append(f"(map: {MAP_METHOD}, the variance table of sweep() over a column of {MAP_PHI_POINTS} Phi values "
                 "at the scene's mixture, per point, one thread; index error at the scene's Phi)")
    lines.append("")
    lines.append("method='auto': cheapest method meeting error <= rtol at the requested rtol, against the core's "
                 "choice (asked of the core; 'not measured' where the case does not time that method)")
    lines.append(f"{'scene':22s} {'rtol':>6s} {'kappa':>8s} {'u_inf':>6s} {'lam':>8s} {'cheapest':>16s} "
                 f"{'core auto':>26s}")

    def cell(r, name, measured=True):
        if not measured:
            return f"{name}:not measured"
        if r is None:
            return f"{name or '-'}:n/a"
        ok = r["error"] is not None and r["error"] <= r["rtol"]
        return f"{name}:{r['seconds_per_point'] * 1e6:.0f}us{'' if ok else '(err>rtol)'}"

    for row in auto_table(records):
        b = row["best"]
        lines.append(f"{row['scene']:22s} {row['rtol']:6.0e} {_fmt(row['kappa'], '8.3g')} "
                     f"{_fmt(row['u_inf'], '6.3g')} {_fmt(row['lam_wall'], '8.3g')} "
                     f"{(cell(b, b['method']) if b else 'none'):>16s} "
                     f"{cell(row['auto'], row['auto_method'], row['auto_measured']):>26s}")
    return "\n".join(lines)


def _us(sec):
    return "-" if sec is None else (f"{sec * 1e6:.1f}" if sec < 1e-3 else f"{sec * 1e6:.0f}")


def markdown_report(records: List[dict], meta: Optional[dict] = None, tol: float = TARGET_ERROR) -> str:
    """The generated part of bench/README_wp.md: target table, auto-rule table, tolerance
    reliability, and per scene error / time of every method at every rtol."""
    L = []
    meta = meta or {}
    if meta:
        L.append(f"Run: {'quick' if meta.get('quick') else 'full'}, {meta.get('seconds', 0):.0f} s, "
                 f"load average at the end {', '.join(f'{x:.1f}' for x in meta.get('load_average', []))} "
                 f"on {meta.get('cpus')} CPUs, core built {meta.get('core', {}).get('mtime')}.")
        L.append("")
    L.append(f"### Speed at error <= {tol:g} (fastest configuration of each side, same run)")
    L.append("")
    L.append(f"Per point alone (solve_batch of identical points, one thread), and in a map where the scene allows "
             f"it ({MAP_METHOD}: sweep()'s variance table over {MAP_PHI_POINTS} Phi values at the scene's mixture, "
             f"index error at the scene's Phi), against the same SciPy figure.")
    L.append("")
    L.append("| scene | drumseg (method @ rtol) | error | us/point | nfev | fastest SciPy (method @ rtol) | error "
             "| us/point | ratio | ratio vs RK45 | >= 1000x | map-table us/point | map ratio |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for row in summarize(records, tol):
        d, b, b45, dm = row["drumseg"], row["baseline"], row["baseline_rk45"], row["map"]
        ok = "yes" if row["ratio"] and row["ratio"] >= 1000 else ("no" if row["ratio"] else "-")
        L.append(f"| {row['scene']} | {d['method'] + ' @ ' + format(d['rtol'], '.0e') if d else 'none'} | "
                 f"{_fmt(d and d['error'], '.1e')} | {_us(d and d['seconds_per_point'])} | {_fmt(d and d['nfev'], '.0f')} | "
                 f"{b['method'] + ' @ ' + format(b['rtol'], '.0e') if b else 'none'} | {_fmt(b and b['error'], '.1e')} | "
                 f"{_us(b and b['seconds_per_point'])} | {_fmt(row['ratio'], '.0f')} | {_fmt(row['ratio_rk45'], '.0f')} "
                 f"| {ok} | {_fmt(dm and dm['seconds_per_point'] * 1e6, '.2f')} | {_fmt(row['ratio_map'], '.0f')} |")
    L.append("")
    L.append("### method=\"auto\": cheapest method meeting error <= rtol at the requested rtol")
    L.append("")
    L.append("core auto: the method the core's method=\"auto\" takes for the case (asked of the core, "
             "`_core.choose_method`). kappa: max |1 - dphi/du| over compositions (the steepest spot of phi); u_inf, lam: "
             "the fixed point the trajectory settles on towards the wall and |1 - dphi/du| there (both from the "
             "reference closure). Cells: method, us/point; (miss) = error > rtol; x = failed; "
             "not measured = the case does not time that method.")
    L.append("")
    L.append("| scene | kappa | u_inf | lam | rtol | cheapest | core auto | core auto / cheapest |")
    L.append("|---|---|---|---|---|---|---|---|")

    def cell(r, name, measured=True):
        if not measured:
            return f"{name} (not measured)"
        if r is None or r["error"] is None:
            return f"{name or '-'} x"
        return f"{name} {_us(r['seconds_per_point'])}{'' if r['error'] <= r['rtol'] else ' (miss)'}"

    for row in auto_table(records):
        if row["rtol"] not in (1e-4, 1e-6, 1e-8, 1e-10, 1e-12):
            continue
        b, a = row["best"], row["auto"]
        slow = (a["seconds_per_point"] / b["seconds_per_point"]) if (a and b and a["error"] is not None) else None
        L.append(f"| {row['scene']} | {_fmt(row['kappa'], '.3g')} | {_fmt(row['u_inf'], '.3g')} | "
                 f"{_fmt(row['lam_wall'], '.3g')} | {row['rtol']:.0e} | {cell(b, b['method']) if b else 'none'} | "
                 f"{cell(a, row['auto_method'], row['auto_measured'])} | {_fmt(slow, '.1f')} |")
    L.append("")
    L.append("### Do the methods meet their tolerance? (error / rtol over every scene and rtol)")
    L.append("")
    L.append("| method | runs | failed | worst error/rtol | median error/rtol | misses (error > rtol) |")
    L.append("|---|---|---|---|---|---|")
    methods = list(dict.fromkeys(r["method"] for r in records))
    for m in methods:
        rs = [r for r in records if r["method"] == m]
        fails = [r for r in rs if r["error"] is None]
        ratios = [r["error"] / r["rtol"] for r in rs if r["error"] is not None]
        miss = sorted({r["scene"] for r in rs if r["error"] is not None and r["error"] > r["rtol"]
                       and r["error"] > 1e-12})
        L.append(f"| {m} | {len(rs)} | {len(fails)}{' (' + ', '.join(sorted({r['scene'] for r in fails})) + ')' if fails else ''} "
                 f"| {_fmt(max(ratios) if ratios else None, '.3g')} | {_fmt(statistics.median(ratios) if ratios else None, '.3g')} "
                 f"| {', '.join(miss) if miss else '-'} |")
    L.append("")
    L.append("### Every scene: max error / us per point (nfev) at each rtol")
    for scene in dict.fromkeys(r["scene"] for r in records):
        rs = [r for r in records if r["scene"] == scene]
        rt = sorted({r["rtol"] for r in rs}, reverse=True)
        rt = [x for x in rt if x in (1e-4, 1e-6, 1e-8, 1e-10, 1e-12)] or rt
        label = ALL_CASES[scene].label if scene in ALL_CASES else scene
        L.append("")
        L.append(f"**{scene}** ({label})")
        L.append("")
        L.append("| method | " + " | ".join(f"rtol {x:.0e}" for x in rt) + " |")
        L.append("|---|" + "---|" * len(rt))
        for m in dict.fromkeys(r["method"] for r in rs):
            cells = []
            for x in rt:
                r = next((r for r in rs if r["method"] == m and r["rtol"] == x), None)
                if r is None:
                    cells.append("")
                elif r["error"] is None:
                    cells.append(f"failed / {_us(r['seconds_per_point'])}")
                else:
                    cells.append(f"{r['error']:.1e} / {_us(r['seconds_per_point'])} ({_fmt(r['nfev'], '.0f')})")
            L.append(f"| {m} | " + " | ".join(cells) + " |")
    return "\n".join(L)


