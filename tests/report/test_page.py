"""The HTML page of a run (DESIGN §15): tables equal to summary.json, plots with titles, axes,
units and limits, offline; opened in headless Chromium (skipped, with the reason, where no
browser can be driven)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from dualarm.cli import app
from dualarm.report.page import PAGE, PLOTLY_JS, Column, Page, lookup
from dualarm.report.page_check import (
    BrowserUnavailableError,
    check_numbers,
    find_browser,
    page_cells,
    view_page,
)
from dualarm.report.page_sections import sweep_page, write_page

MAX_BYTES = 15 * 2**20


def test_lookup_and_cells(tmp_path):
    data = {"rows": [{"object.mass": 2.5, "duration": 1.25, "binding": None}], "x": {"y": 3}}
    assert lookup(data, "rows.0.object.mass") == 2.5
    assert lookup(data, "x.y") == 3
    assert lookup(data, "rows.1.duration") is None
    assert lookup(data, "rows.0.binding.time") is None
    page = Page("t")
    cols = [Column("m [kg]", "object.mass", ".3f"), Column("T_f [s]", "duration", ".4f")]
    page.table("c", cols, data["rows"], ["rows.0"])
    files = write_page(page, tmp_path, data)
    assert [f.name for f in files] == ["summary.json", PAGE, PLOTLY_JS]
    cells = page_cells(tmp_path / PAGE)
    assert [c["text"] for c in cells] == ["2.500", "1.2500"]
    assert check_numbers(cells, json.loads((tmp_path / "summary.json").read_text())) == 2
    # no network at view time: the only script is the bundle beside the page
    html = (tmp_path / PAGE).read_text()
    assert re.findall(r'<script[^>]* src="([^"]+)"', html) == [PLOTLY_JS]
    assert "http://" not in html.replace("http://www.w3.org", "")


@pytest.fixture(scope="module")
def browser():
    try:
        return find_browser()
    except BrowserUnavailableError as exc:
        pytest.skip(f"no headless browser: {exc}")


def _check_view(view, summary):
    assert view.errors == [], view.errors
    assert view.plots, "no plot on the page"
    for pid, p in view.plots.items():
        assert p["drawn"], f"{pid} ({p['title']}) was not drawn"
        assert p["title"], f"{pid} has no title"
        assert any("[" in a for a in p["axes"]), f"{pid}: no axis with a unit: {p['axes']}"
    assert check_numbers(view.cells, summary) > 0


def _check_screenshot(path: Path, min_colored: int = 2000) -> None:
    from PIL import Image

    img = np.asarray(Image.open(path).convert("RGB"), dtype=float)
    assert img.shape[0] > 800 and img.shape[1] >= 1000
    assert img.std() > 10, "the screenshot is blank"
    # plotly's blue, orange and green curves are drawn
    for rgb in ((31, 119, 180), (255, 127, 14), (44, 160, 44)):
        near = np.all(np.abs(img - rgb) < 40, axis=2).sum()
        assert near > min_colored // 10, f"no curve of colour {rgb} in the screenshot"
    colored = (img.max(axis=2) - img.min(axis=2) > 60).sum()
    assert colored > min_colored, "no plot drawn in the screenshot"


@pytest.mark.medium
def test_optimize_plots_page_in_browser(tmp_path, browser):
    out = tmp_path / "plots"
    res = CliRunner().invoke(
        app, ["optimize", "-t", "quintic", "-m", "bisect", "--plots", str(out)]
    )
    assert res.exit_code == 0, res.output
    page = out / PAGE
    assert f"report: {page.resolve().as_uri()}" in res.output
    summary = json.loads((out / "summary.json").read_text())
    assert check_numbers(page_cells(page), summary) >= 3
    assert page.stat().st_size + (out / PLOTLY_JS).stat().st_size < MAX_BYTES
    view = view_page(page, tmp_path / "shot.png")
    _check_view(view, summary)
    T = f"T_f = {summary['duration']:.5g} s"
    titles = [p["title"] for p in view.plots.values()]
    for what in ("Joint torques", "Joint velocities", "Joint angles", "Object pose"):
        (t,) = [t for t in titles if t.startswith(what)]
        assert "paper" in t and "quintic" in t and "bisect" in t and T in t, t
    for p in view.plots.values():
        if p["title"].startswith("Joint"):
            assert any("limits" in n for n in p["traces"]), p
    _check_screenshot(tmp_path / "shot.png")


@pytest.mark.medium
def test_sweep_page_in_browser(tmp_path, browser):
    rows = []
    for i, (m, g) in enumerate((m, g) for m in (1.0, 2.0) for g in (0.9, 1.1)):
        for kind in ("cubic", "quintic"):
            ok = not (m == 2.0 and g == 1.1)
            rows.append(
                {
                    "case": i,
                    "object.mass": m,
                    "task.goal[0]": g,
                    "trajectory": kind,
                    "duration": (1.5 if kind == "quintic" else 2.0) * m * g if ok else None,
                    "status": "ok" if ok else "infeasible",
                    "evaluations": 12,
                    "wall_time": 0.25,
                    "reason": "" if ok else "no feasible duration",
                }
            )
    summary = {"rows": rows}
    axes = ("object.mass", "task.goal[0]")
    page = sweep_page(summary, axes, ("cubic", "quintic"), "paper, cubic, quintic, exact")
    write_page(page, tmp_path, summary)
    view = view_page(tmp_path / PAGE, tmp_path / "shot.png")
    _check_view(view, json.loads((tmp_path / "summary.json").read_text()))
    (heat,) = view.plots.values()
    assert "object.mass" in heat["title"] and "exact" in heat["title"]
