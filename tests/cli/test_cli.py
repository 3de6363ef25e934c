"""The command line: outputs, exit codes (0 ok, 1 infeasible, 2 bad input) and one-line errors."""

import json
import subprocess
import sys
from importlib import resources

import pytest
from typer.testing import CliRunner

from dualarm.cli import app

runner = CliRunner()
PAPER = resources.files("dualarm").joinpath("scenarios/paper.toml").read_text()


def run(*args):
    return runner.invoke(app, list(args))


def one_line_error(result, code, *needles):
    assert result.exit_code == code, result.output
    err = result.stderr.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("dualarm: error:") and "Traceback" not in result.output
    for n in needles:
        assert n in err, err


def test_scenario_show_prints_resolved_scenario():
    r = run("scenario", "show", "paper")
    assert r.exit_code == 0
    assert 'name = "paper"' in r.stdout and "control_period = 0.0" in r.stdout


def test_scenario_check_ok_and_bad(tmp_path):
    assert run("scenario", "check", "realistic").exit_code == 0
    bad = tmp_path / "bad.toml"
    bad.write_text(PAPER.replace("mass = 2.5", "mass = -2.5"))
    one_line_error(run("scenario", "check", str(bad)), 2, str(bad), "object.mass", "> 0")
    bad.write_text(PAPER.replace("[object]", "[object]\ncolour = 'red'"))
    one_line_error(run("scenario", "check", str(bad)), 2, "object.colour", "unknown key")
    bad.write_text(PAPER + "\n[[[")
    one_line_error(run("scenario", "check", str(bad)), 2, "invalid TOML")


def test_unreachable_goal_is_bad_input(tmp_path):
    f = tmp_path / "far.toml"
    f.write_text(PAPER.replace("goal = [1.3, 1.85", "goal = [3.3, 1.85"))
    one_line_error(run("scenario", "check", str(f)), 2, "arm", "out of reach")
    one_line_error(run("optimize", "-s", str(f), "-m", "exact"), 2, "out of reach")


def test_optimize_json(tmp_path):
    out = tmp_path / "res.json"
    r = run("optimize", "-t", "quintic", "-m", "exact", "--json", str(out))
    assert r.exit_code == 0, r.output
    d = json.loads(out.read_text())
    assert d["method"] == "exact" and d["loop"] == "open" and d["feasible"] is True
    assert d["binding"]["kind"] == "torque" and 1.5 < d["duration"] < 1.8


def test_optimize_infeasible_exits_1(tmp_path):
    f = tmp_path / "short.toml"
    f.write_text(PAPER.replace("duration_bounds = [0.5, 10.0]", "duration_bounds = [0.5, 0.7]"))
    one_line_error(run("optimize", "-s", str(f), "-m", "bisect"), 1, "upper bound", "torque")


def test_simulate_outputs(tmp_path):
    js, csv = tmp_path / "sim.json", tmp_path / "sim.csv"
    r = run("simulate", "-t", "cubic", "-T", "2.5", "--json", str(js), "--csv", str(csv))
    assert r.exit_code == 0, r.output
    d = json.loads(js.read_text())
    assert d["feasible"] is True and d["duration"] == 2.5
    assert len(csv.read_text().splitlines()) == 2502  # header + 2501 samples at 1 ms


@pytest.mark.parametrize(
    "args,needle",
    [
        (("simulate", "-T", "-1"), "duration"),
        (("simulate", "-T", "1", "-t", "septic"), "--trajectory"),
        (("optimize", "-m", "simplex"), "--method"),
        (("optimize", "--loop", "half"), "--loop"),
        (("optimize", "-m", "exact", "--loop", "closed"), "open-loop"),
        (("simulate", "-T", "1", "-s", "nowhere.toml"), "no such file"),
    ],
)
def test_bad_arguments_exit_2(args, needle):
    one_line_error(run(*args), 2, needle)


def test_unwritable_output_exits_2(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    one_line_error(
        run("optimize", "-m", "exact", "--json", str(blocker / "r.json")), 2, str(blocker)
    )


def test_python_dash_m_entry_point():
    r = subprocess.run(
        [sys.executable, "-m", "dualarm", "scenario", "show", "realistic"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0 and 'name = "realistic"' in r.stdout


def test_scenario_commands_take_the_scenario_option():
    r = run("scenario", "show", "--scenario", "realistic")
    assert r.exit_code == 0 and 'name = "realistic"' in r.stdout
    assert run("scenario", "check", "-s", "realistic").exit_code == 0


def test_error_messages_stay_on_one_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[[arms]\n')  # a TOML error whose text could span lines
    one_line_error(run("scenario", "check", str(bad)), 2, "invalid TOML")
