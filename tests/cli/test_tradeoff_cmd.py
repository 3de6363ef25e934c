"""``dualarm tradeoff``: bad input is one line and exit 2; a small front writes its files."""

from __future__ import annotations

import csv

import pytest
from typer.testing import CliRunner

from dualarm.cli import app

runner = CliRunner()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["-t", "free", "--compare"], "not for -t free"),
        (["-t", "bogus"], "--trajectory"),
        (["--objective", "speed"], "objective"),
        (["--span", "1:2"], "--span"),
        (["--span", "0.5:1.5:3"], "below T*"),
        (["--span", "1.5:1.0:3"], "LO <= HI"),
        (["--durations", "1,abc"], "--durations"),
        (["--span", "1:2:3", "--durations", "2"], "not both"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, words):
    r = runner.invoke(app, ["tradeoff", *args])
    assert r.exit_code == 2, r.output
    err = r.stderr if hasattr(r, "stderr") else r.output
    assert words in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.medium
def test_small_quintic_front_writes_its_files(tmp_path):
    out = tmp_path / "front"
    js = tmp_path / "front.json"
    r = runner.invoke(
        app,
        ["tradeoff", "-t", "quintic", "--objective", "losses", "--span", "1:1.2:3",
         "--budget", "10", "--out", str(out), "--json", str(js)],
    )  # fmt: skip
    assert r.exit_code == 0, r.output
    rows = list(csv.DictReader((out / "front.csv").open()))
    assert len(rows) == 3
    assert list(rows[0])[:9] == [
        "duration", "objective", "value", "energy", "losses", "jerk", "feasible",
        "saving_vs_stretched", "method",
    ]  # fmt: skip
    assert all(row["feasible"] == "true" and float(row["saving_vs_stretched"]) >= 0 for row in rows)
    assert (out / "front.parquet").stat().st_size > 0 and (out / "front.png").stat().st_size > 0
    assert js.stat().st_size > 0
