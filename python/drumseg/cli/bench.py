"""``drumseg bench [--quick] [--json FILE] [--plots DIR] [--scenes ...]``: the work-precision
table of drumseg's methods against the plain SciPy way, measured side by side (drumseg.benchmark)."""

from __future__ import annotations

from .common import add_verb

__all__ = ["register", "run"]


def register(subparsers):
    p = add_verb(subparsers, "bench", "speed/accuracy table against the plain SciPy way, same run",
                 "Speed against accuracy: work-precision of drumseg's methods against the plain SciPy way.")
    p.add_argument("--quick", action="store_true", help="fewer tolerances and repeats (about 1-2 minutes)")
    p.add_argument("--json", metavar="FILE", help="write the records as JSON {'records': [...], 'meta': {...}}")
    p.add_argument("--plots", metavar="DIR", help="write one work-precision PNG per scene into DIR")
    p.add_argument("--scenes", nargs="+", metavar="CASE",
                   help="only these cases (drumseg.benchmark.ALL_CASES; an unknown name is an error listing them)")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from ..benchmark import ALL_CASES, format_table, plot_work_precision
    from ..benchmark import run as run_benchmark

    unknown = [name for name in args.scenes or () if name not in ALL_CASES]
    if unknown:
        raise ValueError(f"unknown case {unknown[0]!r}: --scenes takes names among {list(ALL_CASES)}")

    records = run_benchmark(quick=bool(args.quick), json_path=args.json, _scenes=args.scenes)
    print(format_table(records))
    if args.plots:
        for path in plot_work_precision(records, args.plots):
            print(f"wrote {path}")
    return 0
