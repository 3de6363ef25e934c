"""Small things (issue 19, item 15): reproduce says why it has no robust rows, a directory
given as a sweep spec is named as one, the license is an SPDX expression."""

from __future__ import annotations

import tomllib
from pathlib import Path

from typer.testing import CliRunner

from dualarm.cli import app

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]


def test_reproduce_robust_on_paper_says_why_there_are_no_robust_rows(tmp_path):
    (tmp_path / "notes.txt").write_text("someone else's")  # stops the run before any work
    r = runner.invoke(app, ["reproduce", "-s", "paper", "--robust", "--out", str(tmp_path)])
    assert r.exit_code == 2
    assert "no robust rows for paper: it has no [uncertainty] section" in r.stderr


def test_a_directory_as_sweep_spec_is_named_a_directory(tmp_path):
    r = runner.invoke(app, ["sweep", str(tmp_path), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and r.stderr.count("\n") == 1
    assert "is a directory, not a sweep spec file" in r.stderr


def test_the_license_is_an_spdx_expression():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert project["project"]["license"] == "MIT"
