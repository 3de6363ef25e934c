"""Every trajectory kind on the command line: optimize, simulate, animate, reproduce; bad kinds and
methods exit 2 naming them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from dualarm.cli import app
from dualarm.report.page_check import check_numbers, page_cells

runner = CliRunner()
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "long_forearm.toml"


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def one_line_error(result, code, *needles):
    assert result.exit_code == code, result.output
    err = result.stderr.strip()
    assert len(err.splitlines()) == 1 and err.startswith("dualarm: error:"), err
    for n in needles:
        assert n in err, err


def test_optimize_topp_alone_works_and_writes_details(tmp_path):
    js = tmp_path / "topp.json"
    r = run("optimize", "-t", "topp", "--json", js)
    assert r.exit_code == 0, r.output
    assert "paper topp lp (closed loop)" in r.stdout and "x the time-optimal bound" in r.stdout
    d = json.loads(js.read_text())
    assert d["coefficients"] is None and d["details"]["ratio_to_bound"] <= 1.02


def test_optimize_spline_on_a_second_robot(tmp_path):
    js = tmp_path / "spline.json"
    r = run("optimize", "-t", "spline", "-s", EXAMPLE, "--budget", "60", "--json", js)
    assert r.exit_code == 0, r.output
    d = json.loads(js.read_text())
    assert d["scenario"] == "long-forearm" and d["method"] == "cmaes" and d["feasible"]
    assert d["history"] and d["details"]["control_points"][:3] == [0.0, 0.0, 0.0]


@pytest.mark.medium
def test_simulate_and_animate_a_topp_reference(tmp_path):
    js = tmp_path / "sim.json"
    r = run("simulate", "-t", "topp", "-T", "1.3", "--json", js)
    assert r.exit_code == 0, r.output
    d = json.loads(js.read_text())
    assert d["trajectory"] == "topp" and d["coefficients"] is None and d["feasible"] is True
    gif = tmp_path / "m.gif"
    r = run("animate", "-t", "topp", "-T", "1.3", "--out", gif, "--fps", "5")
    assert r.exit_code == 0 and gif.stat().st_size > 1000


@pytest.mark.parametrize(
    "args,needles",
    [
        (("optimize", "-t", "septic"), ("--trajectory", "septic")),
        (("optimize", "-t", "topp", "-m", "ga"), ("--method", "'ga'", "topp", "lp")),
        (("optimize", "-t", "quintic", "-m", "cmaes"), ("--method", "quintic")),
        (("optimize", "-t", "topp", "--budget", "10"), ("budget", "topp")),
        (("optimize", "-t", "spline", "--budget", "0"), ("--budget",)),
        (("simulate", "-t", "septic", "-T", "1"), ("--trajectory",)),
        (("animate", "-t", "septic", "-T", "1"), ("--trajectory",)),
        (("reproduce", "--kinds", "quintic,septic"), ("--kinds", "septic")),
    ],
)
def test_bad_kinds_and_methods_exit_2(args, needles):
    one_line_error(run(*args), 2, *needles)


@pytest.mark.medium
def test_reproduce_fastest_kinds_table(tmp_path):
    out = tmp_path / "out"
    r = run("reproduce", "-s", "paper", "--kinds", "topp", "--no-distribution", "--out", out)
    assert r.exit_code == 0, r.output
    doc = json.loads((out / "summary.json").read_text())
    assert doc["cases"] == [] and doc["kinds"] == ["topp"]
    (fast,) = doc["fastest"]
    assert fast["fastest"] == "topp" and fast["free_path_bound"] is None
    assert fast["free_path_ocp_optimum"] is None  # the accurate name beside the kept one
    topp = fast["kinds"]["topp"]
    assert topp["feasible"] and topp["ratio_to_straight_path_bound"] <= 1.02
    assert topp["ratio_to_quintic"] < 0.8
    md = (out / "summary.md").read_text()
    assert "fastest kinds" in md and "| paper | topp | lp |" in md
    assert "free-path OCP optimum [s]" in md and "free-path bound" not in md  # not a bound
    for f in ("paper_phase_plane.png", "paper_fastest_torques.png", "paper_fastest.gif"):
        assert (out / f).stat().st_size > 1000
    assert "The fastest motion" in r.stdout
    # the page: its tables are summary.json's numbers, the GIF and the bundle beside it
    page = out / "index.html"
    assert f"report: {page.resolve().as_uri()}" in r.stdout
    assert check_numbers(page_cells(page), doc) >= 6
    html = page.read_text()
    assert 'src="paper_fastest.gif"' in html and "Phase plane" in html
    assert (out / "plotly.min.js").is_file()
    manifest = json.loads((out / ".dualarm-run.json").read_text())["files"]
    assert {"index.html", "plotly.min.js", "paper_fastest.gif"} <= set(manifest)
