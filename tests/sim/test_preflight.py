"""No internal errors on input: each mistake is exit 2 and one line naming the value, found
before any work starts (nothing printed first, nothing allocated); usage errors are the same
one line; exit codes are in every help; stdout that cannot be written is an output error."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from importlib import resources

import numpy as np
import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.plan.search.search_preflight import MAX_ROLLOUT_STEPS, check_seed
from dualarm.sim.preflight import MAX_RECORD_BYTES, record_bytes, sample_count
from dualarm.sim.simulate import sample_times

runner = CliRunner()
PAPER = resources.files("dualarm").joinpath("scenarios/paper.toml").read_text()


def variant(tmp_path, old, new):
    assert old in PAPER, old
    f = tmp_path / "s.toml"
    f.write_text(PAPER.replace(old, new, 1))
    return str(f)


def one_line(args, code, *needles):
    r = runner.invoke(app, list(args))
    assert r.exit_code == code, r.output
    err = r.stderr.strip()
    assert len(err.splitlines()) == 1 and err.startswith("dualarm: error:"), err
    assert "Traceback" not in r.output and "internal error" not in err, err
    for n in needles:
        assert n in err, err
    return r


@pytest.mark.parametrize("command", [["optimize"], ["reproduce", "--out", "never-made"]])
def test_negative_seed(command):
    # before: internal error (exit 3) from numpy
    one_line([*command, "--seed", "-1"], 2, "--seed", "greater than or equal to 0")


def test_negative_seed_in_the_api():
    with pytest.raises(dualarm.DualArmError, match="seed must be an integer >= 0"):
        dualarm.optimize("paper", "quintic", "exact", seed=-1)
    assert check_seed(np.int64(3)) == 3
    with pytest.raises(dualarm.DualArmError):
        check_seed(1.5)


def test_unreachable_initial_error_is_refused_before_any_output(tmp_path):
    # before: half a report on stdout, then internal error (exit 3)
    f = variant(tmp_path, "initial_error = [0.0, 0.0, 0.0]", "initial_error = [5.0, 0.0, 0.0]")
    r = one_line(["simulate", "-s", f, "-T", "2"], 2, "plant.initial_error", "out of reach")
    assert r.stdout == ""
    one_line(["optimize", "-s", f, "-m", "bisect"], 2, "plant.initial_error")


def test_huge_horizon_is_refused_with_its_size():
    # before: a 7.45 GiB allocation, then internal error (exit 3)
    r = one_line(["simulate", "-T", "1e6"], 2, "1,000,000,001 samples", "GiB", "simulation.dt")
    assert r.stdout == ""
    assert record_bytes(1, 2001) < MAX_RECORD_BYTES < record_bytes(1, 10**9)
    for span, dt in ((2.0, 1e-3), (1.0005, 1e-3), (0.7, 3e-4)):  # as the kernel samples
        assert sample_count(span, dt) == len(sample_times(0.0, span, dt))


def test_dt_against_the_durations(tmp_path):
    # before: dt = 5 s passed `scenario check`
    f = variant(tmp_path, "dt = 0.001", "dt = 5.0")
    one_line(["scenario", "check", f], 2, "simulation.dt", "duration_bounds", "0.025")
    one_line(["simulate", "-T", "0.005"], 2, "--duration", "10 simulation steps")


@pytest.mark.parametrize(
    "point,ok",
    [
        ("[-0.6, 0.0]", False),  # 0.45 m beyond the 0.3 m wide object's face (the case)
        ("[0.0, 0.0]", False),  # the centre: inside, on no face
        ("[-0.15, 0.3]", False),  # on the face's line, beyond the corner
        ("[-0.151, 0.0]", True),  # 1 mm off: within the tolerance (2 mm)
        ("[-0.05, 0.1]", True),  # on the top face
    ],
)
def test_grasp_points_on_the_object_boundary(tmp_path, point, ok):
    f = variant(tmp_path, "grasp_point = [-0.15, 0.0]", f"grasp_point = {point}")
    if ok:
        assert dualarm.load_scenario(f).arms[0].grasp_point[0] < 0
    else:
        one_line(["scenario", "check", f], 2, "arms[0].grasp_point", "boundary", "0.3 x 0.2 m")


@pytest.mark.medium
def test_wide_duration_bounds(tmp_path):
    # before: bisect ran for minutes; the GA landed 10 % high without a word
    f = variant(tmp_path, "duration_bounds = [0.5, 10.0]", "duration_bounds = [0.2, 1e5]")
    for method in ("bisect", "ga"):
        one_line(["optimize", "-s", f, "-m", method], 2, "optimizer.duration_bounds", "100000 s")
    # the open loop is closed form (no simulation): the GA runs, and warns
    r = runner.invoke(app, ["optimize", "-s", f, "-m", "ga", "--loop", "open"])
    assert r.exit_code == 0, r.output
    assert r.stderr.startswith("dualarm: warning: optimizer.duration_bounds") and "wide" in r.stderr
    res = dualarm.optimize(f, "quintic", "ga", "open")
    assert any(n.startswith("warning: ") for n in res.notes)
    # the paper's own bounds give no warning
    assert not any("warning" in n for n in dualarm.optimize("paper", "quintic", "ga", "open").notes)
    assert 10.0 / 1e-3 < MAX_ROLLOUT_STEPS


@pytest.mark.parametrize(
    "args,needle",
    [
        (["optimize", "--bogus"], "No such option: --bogus"),
        (["optimize", "-m"], "requires an argument"),
        (["simulate", "-T", "abc"], "--duration"),
        (["scenario", "nope"], "No such command"),
        (["simulate", "--speed", "1"], "No such option: --speed"),
    ],
)
def test_usage_errors_are_one_line(args, needle):
    # before: typer's multi-line boxed message
    one_line(args, 2, needle)


@pytest.mark.parametrize(
    "args",
    [[], ["optimize"], ["simulate"], ["reproduce"], ["bound"], ["animate"], ["scenario", "check"]],
)
def test_exit_codes_in_every_help(args):
    r = runner.invoke(app, [*args, "--help"])
    assert r.exit_code == 0
    text = " ".join(r.stdout.split())
    assert "Exit codes: 0 success; 1 no feasible answer" in text and "3 a bug" in text


def test_stdout_that_cannot_be_written():
    # before: internal error (exit 3); now an output error, one line, and nothing else
    with open("/dev/full", "w") as full:
        p = subprocess.run(
            [sys.executable, "-m", "dualarm", "scenario", "show"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
        )
    assert p.returncode == 2, p.stderr
    assert p.stderr.strip().splitlines() == [
        "dualarm: error: cannot write to standard output: No space left on device"
    ]


def test_a_closed_pipe_ends_quietly():
    p = subprocess.Popen(
        [sys.executable, "-m", "dualarm", "scenario", "show"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    p.stdout.close()  # the reader goes away before the first line
    err = p.stderr.read().decode()
    p.stderr.close()
    assert p.wait(timeout=120) == 0 and err == ""


def test_progress_stays_off_a_non_terminal_stderr():
    r = runner.invoke(app, ["optimize", "-m", "bisect", "--loop", "open"])
    assert r.exit_code == 0 and r.stderr == ""


def test_bounds_are_checked_in_the_api_too():
    sc = dualarm.load_scenario("paper")
    far = sc.replace(optimizer=dataclasses.replace(sc.optimizer, duration_bounds=(0.5, 5000.0)))
    with pytest.raises(dualarm.DualArmError, match="duration_bounds"):
        dualarm.optimize(far, "cubic", "bisect")
