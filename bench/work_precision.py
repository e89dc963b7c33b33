"""Work-precision of drumseg's methods against the plain SciPy way (thin wrapper).

    python bench/work_precision.py [--quick] [--json FILE] [--plots bench/plots] [--readme bench/README_wp.md]

Runs drumseg.benchmark.run (the same as `drumseg bench`), prints the table, writes the JSON
records and one work-precision PNG per scene. See bench/README_wp.md for the results.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile

from drumseg import benchmark


def main() -> int:
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", default=os.path.join(tempfile.gettempdir(), "drumseg_work_precision.json"),
                    help="records file (written by a run, read by --replot)")
    ap.add_argument("--plots", default=os.path.join(here, "plots"))
    ap.add_argument("--scenes", nargs="+", choices=list(benchmark.ALL_CASES))
    ap.add_argument("--replot", action="store_true", help="only redraw the plots (and README tables) from --json")
    ap.add_argument("--readme", default=os.path.join(here, "README_wp.md"),
                    help="refresh the generated tables of this markdown file (between its markers); '' to skip")
    a = ap.parse_args()
    if not a.replot:
        benchmark.run(quick=a.quick, json_path=a.json, _scenes=a.scenes)
    with open(a.json) as fh:
        data = json.load(fh)
    records = data["records"]
    meta = data.get("meta", {})
    refs = meta.get("references", {})
    print(benchmark.format_table(records))
    if a.readme and os.path.exists(a.readme):
        with open(a.readme) as fh:
            text = fh.read()
        begin, end = "<!-- BEGIN GENERATED (bench/work_precision.py) -->", "<!-- END GENERATED -->"
        if begin in text and end in text:
            head, rest = text.split(begin, 1)
            _, tail = rest.split(end, 1)
            with open(a.readme, "w") as fh:
                fh.write(head + begin + "\n" + benchmark.markdown_report(records, meta) + "\n" + end + tail)
            print(f"refreshed {a.readme}")
    floors = {k: v["radau_check"] for k, v in refs.items() if v.get("radau_check")}
    for path in benchmark.plot_work_precision(records, a.plots, floors=floors or None):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
