"""Robust failures say how many plants fail, where (constraint, arm, joint, time) and whether
any duration could help; the CLI keeps it one line (exit 1) and writes the details to --json."""

import json
from importlib import resources

import numpy as np
import pytest
from typer.testing import CliRunner

from dualarm.cli import app
from dualarm.plan.robust.failures import failures_of
from dualarm.plan.robust.plants import PlantMargins

runner = CliRunner()
UNCERTAIN = resources.files("dualarm").joinpath("scenarios/uncertain.toml").read_text()


def _margins(bad):
    """4 plants, one candidate; ``bad``: plant -> (row, column, time) of a violated limit."""
    margin = np.ones((1, 4, 3, 6))
    times = np.full_like(margin, 0.5)
    for p, (row, col, t) in bad.items():
        margin[0, p, row, col] = -0.2
        times[0, p, row, col] = t
    status = np.zeros((1, 4), dtype=np.int64)
    return PlantMargins(
        np.arange(4), margin, np.zeros_like(margin), times, status, np.ones((4, 6)), {}
    )


def test_plants_failing_at_the_start_cannot_be_helped():
    f = failures_of(_margins({1: (2, 2, 0.0), 2: (2, 2, 0.001)}), 10.0)
    text = f.describe()
    assert f.failing == 2 == f.at_start
    assert "2 of 4 plants break a limit at the longest duration, 10 s" in text
    assert "2 torque arm 1 joint 3 at t = 0-0.001 s (plants 1, 2)" in text
    assert "no duration helps" in text and "might" not in text
    assert f.to_dict()["duration_could_help"] is False


def test_plants_failing_later_might_pass_with_a_longer_duration():
    f = failures_of(_margins({0: (2, 3, 0.0), 3: (1, 0, 0.7)}), 4.0)
    text = f.describe()
    assert "1 joint_velocity arm 1 joint 1 at t = 0.7 s (plant 3)" in text
    assert "1 torque arm 2 joint 1 at t = 0 s (plant 0)" in text
    assert "1 at the start" in text and "the other 1 might pass above 4 s" in text
    d = f.to_dict()
    assert d["plants_failing"] == 2 and d["plants_failing_at_start"] == 1
    assert d["duration_could_help"] is True


def _kick_scenario(tmp_path, samples=8):
    """The uncertain robot with a grasp error of +-4 mm / +-8 mrad: the controller's first
    command breaks the torque limit at t = 0 on some plants whatever T_f."""
    box = "[[-0.004, -0.004, -0.008], [0.004, 0.004, 0.008]]"
    lines = []
    for line in UNCERTAIN.splitlines():
        if line.startswith("initial_error = { uniform"):
            line = f"initial_error = {{ uniform = {box} }}"
        elif line.startswith("samples = "):
            line = f"samples = {samples}"
        elif line.startswith("validation = "):
            line = "validation = 0"
        lines.append(line)
    path = tmp_path / "kick.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.medium
def test_cli_robust_failure_counts_the_plants_and_says_no_duration_helps(tmp_path):
    path = _kick_scenario(tmp_path)
    out = tmp_path / "fail.json"
    r = runner.invoke(
        app, ["optimize", "--scenario", str(path), "--robust", "-m", "bisect", "--json", str(out)]
    )
    assert r.exit_code == 1, r.output
    err = r.stderr.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in r.output
    assert "3 of 8 plants break a limit at the longest duration, 10 s" in err, err
    assert "torque arm 1 joint 3 at t = 0 s" in err and "no duration helps" in err, err
    doc = json.loads(out.read_text())
    fails = doc["robust_failure"]
    assert doc["exit_code"] == 1 and doc["error"] == err.removeprefix("dualarm: error: ")
    assert fails["plants_checked"] == 8 and fails["plants_failing"] == 3
    assert fails["plants_failing_at_start"] == 3 and fails["duration_could_help"] is False
    assert {c["constraint"] for c in fails["causes"]} >= {"torque arm 1 joint 3"}
    failing = [str(i) for c in fails["causes"] for i in c["plants"]]
    assert sorted(fails["drawn"]) == sorted(failing)  # each failing plant's drawn values
    assert all(len(v["initial_error"]) == 3 for v in fails["drawn"].values())


@pytest.mark.slow
def test_cli_robust_topp_failure_names_the_plants(tmp_path):
    path = _kick_scenario(tmp_path)
    r = runner.invoke(app, ["optimize", "--scenario", str(path), "-t", "topp", "--robust"])
    assert r.exit_code == 1, r.output
    err = r.stderr.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in r.output
    assert "robust topp (8 plants): no shape on the nominal plant and the 8 hardest" in err, err
    assert "3 of 8 plants break a limit at the longest duration, 10 s" in err, err
    assert "no duration helps" in err, err
