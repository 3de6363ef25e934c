"""Planning to a fraction of the limits (issue 19, item 13): --torque-scale / --velocity-scale
on optimize and bound plan the scenario with the scaled limits and report the answer at the
full ones; a bad fraction is one line naming the flag (exit 2)."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from dualarm.cli import app
from dualarm.plan.limits_scale import scaled_scenario
from dualarm.scenario import load_scenario

runner = CliRunner()


def test_the_scaled_scenario_has_the_fraction_of_the_limits():
    sc = load_scenario("paper")
    s = scaled_scenario(sc, 0.95, 0.5)
    assert s.arms[1].torque_max == pytest.approx([28.5] * 3)
    assert s.arms[0].velocity_max == pytest.approx([5.0] * 3)
    assert scaled_scenario(sc) is sc


def test_optimize_plans_to_the_fraction_and_reports_the_full_limits(tmp_path):
    out = tmp_path / "r.json"
    r = runner.invoke(
        app, ["optimize", "-m", "exact", "--torque-scale", "0.95", "--json", str(out)]
    )
    assert r.exit_code == 0, r.output
    assert "planned to 0.95 x the torque" in r.stdout
    d = json.loads(out.read_text())
    assert d["limits_scale"] == {"torque": 0.95, "velocity": 1.0}
    assert d["margins"]["torque"] == pytest.approx(0.0, abs=1e-6)  # at the scaled limits
    full = d["full_limits"]
    assert full["feasible"] and full["margins"]["torque"] == pytest.approx(0.05, abs=1e-5)
    assert full["binding"]["limit"] == 30.0


def test_bound_plans_to_the_fraction(tmp_path):
    out = tmp_path / "b.json"
    r = runner.invoke(app, ["bound", "--no-closed", "--velocity-scale", "0.5", "--json", str(out)])
    assert r.exit_code == 0, r.output
    d = json.loads(out.read_text())
    assert d["limits_scale"] == {"torque": 1.0, "velocity": 0.5}
    assert d["full_limits"]["margins"]["joint_velocity"] >= 0.5 - 1e-6


@pytest.mark.medium
@pytest.mark.parametrize("value", ["0", "-0.5", "1.01", "nan", "inf"])
@pytest.mark.parametrize("cmd", [["optimize", "-m", "exact"], ["bound"]])
@pytest.mark.parametrize("flag", ["--torque-scale", "--velocity-scale"])
def test_a_bad_fraction_names_the_flag(cmd, flag, value):
    r = runner.invoke(app, [*cmd, flag, value])
    assert r.exit_code == 2
    assert r.stderr.count("\n") == 1 and flag in r.stderr and "(0, 1]" in r.stderr
