"""The report page of a study in headless Chromium: its size, load time, console errors, plots
drawn and numbers against summary.json (README, "The report"; goals: <= 2 s, <= 15 MB).

    python benchmarks/page_load.py DIR [--runs 3] [--screenshot shot.png]

DIR is a folder a run wrote (``dualarm reproduce --out DIR``). The load time is from the start
of loading to every plot in a 1280 x 900 window drawn (what a person waits for), the median of
``--runs`` fresh browser tabs; ``all drawn`` also draws the plots below the window;
``bundle alone`` is the load time of an empty page with plotly.min.js only, measured
interleaved with the page's runs (on a shared machine most of the load time is the bundle's).
Sizes in MB (2**20 bytes), times in s. Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import sys
import tempfile
from pathlib import Path

from dualarm.report.page import PAGE, PLOTLY_JS
from dualarm.report.page_check import check_numbers, page_cells, view_page

_EMPTY = '<!DOCTYPE html><html><head><script defer src="{js}"></script></head><body></body></html>'


def measure(out: Path, runs: int, screenshot: Path | None) -> dict[str, object]:
    page = out / PAGE
    html = page.read_text(encoding="utf-8")
    beside = set(re.findall(r'(?:src)="([^"]+)"', html))
    sizes = {name: (out / name).stat().st_size for name in beside | {PAGE}}
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    checked = check_numbers(page_cells(page), summary)
    views, bundle = [], []
    with tempfile.TemporaryDirectory() as tmp:  # the same machine's cost of the bundle alone
        empty = Path(tmp) / PAGE
        empty.write_text(_EMPTY.format(js=(out / PLOTLY_JS).resolve().as_uri()), "utf-8")
        for i in range(runs):  # interleaved: the load of a shared machine hits both alike
            views.append(view_page(page, screenshot if i == 0 else None))
            bundle.append(view_page(empty).load_time)
    v = views[0]
    return {
        "page_mb": sizes[PAGE] / 2**20,
        "page_and_files_mb": sum(sizes.values()) / 2**20,
        "files": sorted(beside),
        "plots": len(v.plots),
        "plots_drawn": sum(p["drawn"] for p in v.plots.values()),
        "console_errors": v.errors,
        "numbers_checked": checked,
        "first_paint_s": statistics.median(x.first_paint for x in views),
        "load_s": statistics.median(x.load_time for x in views),
        "bundle_alone_s": statistics.median(bundle),
        "all_drawn_s": statistics.median(x.all_drawn for x in views),
        "load_s_runs": [round(x.load_time, 3) for x in views],
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--screenshot", type=Path)
    a = ap.parse_args(argv)
    res = measure(a.out, a.runs, a.screenshot)
    print(json.dumps(res, indent=2))
    ok = not res["console_errors"] and res["plots_drawn"] == res["plots"]
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
