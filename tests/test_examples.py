"""The examples run as documented, and the example scenario works from the CLI."""

import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "long_forearm.toml"


@pytest.mark.medium
def test_quickstart_runs():
    r = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "quickstart.py"), str(EXAMPLE)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert "closed-loop optimum" in r.stdout and "torque limit" in r.stdout


def test_example_scenario_from_the_cli(tmp_path):
    runner = CliRunner()
    assert runner.invoke(app, ["scenario", "check", str(EXAMPLE)]).exit_code == 0
    r = runner.invoke(app, ["optimize", "-s", str(EXAMPLE), "-m", "bisect", "-t", "cubic"])
    assert r.exit_code == 0, r.output
    assert "long-forearm cubic bisect (closed loop)" in r.stdout
    sc = dualarm.load_scenario(str(EXAMPLE))
    assert sc.plant.control_period == 0.002 and sc.plant.object_mass_scale == 1.1


def test_grasp_summary_reports_both_contacts(tmp_path):
    import json

    js = tmp_path / "s.json"
    r = CliRunner().invoke(app, ["simulate", "-s", str(EXAMPLE), "-T", "2", "--json", str(js)])
    assert r.exit_code == 0, r.output
    g = json.loads(js.read_text())["grasp"]
    assert len(g["min_normal_force"]) == 2 and len(g["max_abs_moment"]) == 2
    assert "smallest normal force" in r.stdout
