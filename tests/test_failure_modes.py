"""Bad input and failure modes: each class gets one clear line, the documented exit code, and
never a traceback, a partial file or a silent NaN."""

import json
import os
import signal
import subprocess
import sys
import time
from importlib import resources

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.errors import ScenarioError
from dualarm.scenario import parse_scenario

runner = CliRunner()
PAPER = resources.files("dualarm").joinpath("scenarios/paper.toml").read_text()


def scenario_file(tmp_path, old, new, name="s.toml"):
    assert old in PAPER, old
    f = tmp_path / name
    f.write_text(PAPER.replace(old, new, 1))
    return str(f)


def check(args, code, *needles):
    r = runner.invoke(app, list(args))
    assert r.exit_code == code, r.output
    err = r.stderr.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in r.output, r.output
    for n in needles:
        assert n in err, err
    return r


def test_start_unreachable(tmp_path):
    f = scenario_file(tmp_path, "start = [0.54, 1.4, 0.0]", "start = [3.0, 1.4, 0.0]")
    check(["optimize", "-s", f, "-m", "bisect"], 2, "arm", "out of reach", "z=[3, 1.4, 0]")


def test_start_outside_joint_limits(tmp_path):
    # arm 1's first joint starts at 2.34 rad; a range [2.5, 3.0] excludes it
    f = scenario_file(tmp_path, "joint_min = [0.3, -1.5, -1.5]", "joint_min = [2.5, -1.5, -1.5]")
    check(["simulate", "-s", f, "-T", "2"], 2, "arm 1", "start pose outside the joint limits")


def test_path_leaves_workspace_midway(tmp_path):
    # start and goal are reachable, but arm 2 cannot follow the straight line between them
    f = scenario_file(tmp_path, "goal = [1.3, 1.85, 0.5235987755982988]", "goal = [1.3, 1.25, 0.0]")
    sc = dualarm.load_scenario(f)
    system = dualarm.DualArmSystem(sc)
    system.joint_angles(np.array(sc.task.goal))  # the goal itself is reachable
    check(["optimize", "-s", f, "-m", "ga"], 2, "arm 2", "out of reach")


def test_stretched_singular_goal(tmp_path):
    # arm 1 fully stretched at the goal (|sin θ_12| = 0): refused before any simulation; on the
    # straight way there the arm first folds past its reach, so either reason may come first
    sc = dualarm.load_scenario("paper")
    a = sc.arms[0]
    x = a.base[0] + sum(a.link_lengths) - a.grasp_point[0] - 1e-12
    with pytest.raises(dualarm.UnreachableError, match="singular"):
        dualarm.DualArmSystem(sc).joint_angles(np.array([x, a.base[1], 0.0]))
    f = scenario_file(
        tmp_path, "goal = [1.3, 1.85, 0.5235987755982988]", f"goal = [{x!r}, {a.base[1]!r}, 0.0]"
    )
    r = check(["optimize", "-s", f, "-m", "exact"], 2, "arm 1")
    assert "singular" in r.stderr or "out of reach" in r.stderr


def test_path_leaves_joint_limits_is_infeasible(tmp_path):
    # narrow arm 2's third joint so that the goal configuration violates it: exit 1
    sc = dualarm.load_scenario("paper")
    q = dualarm.DualArmSystem(sc).joint_angles(np.array(sc.task.goal))
    hi = float(q[5]) - 0.05  # below the goal's θ_23, above its start value
    f = scenario_file(
        tmp_path,
        "grasp_angle = 3.141592653589793\njoint_min = [0.3, -1.5, -1.5]\n"
        "joint_max = [3.0, 6.0, 6.0]",
        f"grasp_angle = 3.141592653589793\njoint_min = [0.3, -1.5, -1.5]\n"
        f"joint_max = [3.0, 6.0, {hi!r}]",
    )
    check(["optimize", "-s", f, "-m", "bisect"], 1, "no duration can be feasible", "θ_23")


@pytest.mark.parametrize("value", ["0", "-1.5"])
def test_duration_not_positive(value):
    check(["simulate", "-T", value], 2, "duration")


def test_bounds_reversed_in_file(tmp_path):
    f = scenario_file(tmp_path, "duration_bounds = [0.5, 10.0]", "duration_bounds = [10.0, 0.5]")
    check(["optimize", "-s", f], 2, "optimizer.duration_bounds", "below")


def test_no_feasible_duration_names_the_constraint(tmp_path):
    f = scenario_file(tmp_path, "duration_bounds = [0.5, 10.0]", "duration_bounds = [0.5, 1.0]")
    check(["optimize", "-s", f, "-m", "ga"], 1, "no feasible duration", "torque")
    check(["optimize", "-s", f, "-m", "bisect"], 1, "upper bound 1 s", "torque")


def test_a_loop_too_stiff_to_simulate_is_refused_naming_the_stable_step(tmp_path):
    # absurd gains: the closed loop's fastest mode needs RK4 steps of ~6e-8 s, more than 1000
    # sub-steps per 1-ms sample: refused before any work as bad input, never an infeasibility
    # the integrator made up
    f = scenario_file(
        tmp_path,
        "Ks = [200.0, 200.0, 200.0, 200.0, 200.0, 200.0]",
        "Ks = [1e7, 1e7, 1e7, 1e7, 1e7, 1e7]",
    )
    check(["simulate", "-s", f, "-T", "2"], 2, "too stiff", "at most 6.06e-08 s")
    check(["optimize", "-s", f, "-m", "bisect"], 2, "too stiff")
    with pytest.raises(ScenarioError, match="too stiff"):
        dualarm.simulate(
            dualarm.load_scenario(f),
            dualarm.trajectory.task_trajectory(dualarm.load_scenario(f), "quintic", 2.0),
        )


def test_a_stiff_loop_is_sub_stepped_and_stays_finite(tmp_path):
    # 100x the paper's gains: stable only with RK4 sub-steps; the run completes, finite
    f = scenario_file(
        tmp_path,
        "Ks = [200.0, 200.0, 200.0, 200.0, 200.0, 200.0]",
        "Ks = [2e4, 2e4, 2e4, 2e4, 2e4, 2e4]",
    )
    sc = dualarm.load_scenario(f)
    ro = dualarm.simulate(sc, dualarm.trajectory.task_trajectory(sc, "quintic", 2.0))
    assert ro.completed
    assert np.all(np.isfinite(ro.z)) and np.all(np.isfinite(ro.tau))


def test_unwritable_outputs(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    check(["simulate", "-T", "2", "--csv", str(blocker / "a.csv")], 2, "cannot")
    check(["reproduce", "--out", str(blocker / "out")], 2, str(blocker))
    check(["animate", "-T", "1", "--out", str(blocker / "m.gif")], 2, str(blocker))


@pytest.mark.medium
def test_animate_arguments(tmp_path):
    check(["animate"], 2, "--duration", "--optimal")
    check(["animate", "-T", "1", "--optimal"], 2, "exactly one")
    check(["animate", "-T", "1", "--out", str(tmp_path / "m.png")], 2, ".gif")
    gif = tmp_path / "m.gif"
    r = runner.invoke(app, ["animate", "-T", "0.3", "--out", str(gif), "--fps", "10"])
    assert r.exit_code == 0 and gif.stat().st_size > 1000


def test_debug_shows_traceback_and_keeps_exit_2(tmp_path):
    # issue 19, item 15: the traceback first, then the same one-line error and exit code
    r = runner.invoke(app, ["simulate", "-T", "-1", "--debug"])
    assert r.exit_code == 2, r.output
    assert r.stderr.startswith("Traceback (most recent call last):")
    assert "dualarm.errors.DualArmError: --duration must be" in r.stderr
    assert r.stderr.strip().splitlines()[-1].startswith("dualarm: error: --duration must be")


@pytest.mark.medium
def test_interrupt_exits_130_and_leaves_no_partial_files(tmp_path):
    out = tmp_path / "out"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    p = subprocess.Popen(
        [sys.executable, "-m", "dualarm", "reproduce", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        # a runner that starts jobs in the background hands them SIGINT ignored, and Python
        # then installs no KeyboardInterrupt handler: give the child the default disposition
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.time() + 120
    while time.time() < deadline and not out.exists():
        time.sleep(0.05)
    # the directory is made once the scenarios are loaded; the study then computes for
    # seconds before it writes anything, so this interrupts the computation
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert b"interrupted" in err and b"Traceback" not in err
    assert list(out.iterdir()) == []  # nothing half-done is left behind


# ---- property-based: the loader either loads or raises ScenarioError ---------------------------
import tomllib  # noqa: E402

BASE = tomllib.loads(PAPER)
values = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-5, 5),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5),
    st.lists(st.floats(-10, 10), max_size=7),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


def _paths(d, prefix=()):
    for k, v in d.items():
        yield (*prefix, k)
        if isinstance(v, dict):
            yield from _paths(v, (*prefix, k))
        if isinstance(v, list) and v and isinstance(v[0], dict):
            for i, item in enumerate(v):
                yield from _paths(item, (*prefix, k, i))


PATHS = list(_paths(BASE))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(path=st.sampled_from(PATHS), value=values, delete=st.booleans())
def test_mutated_scenario_loads_or_fails_cleanly(path, value, delete):
    data = json.loads(json.dumps(BASE))
    node = data
    for k in path[:-1]:
        node = node[k]
    if delete:
        del node[path[-1]]
    elif value is None:
        node[path[-1]] = {"unexpected": 1}
    else:
        node[path[-1]] = value
    try:
        parse_scenario(data, "mutated.toml")
    except dualarm.ScenarioError as exc:
        assert "mutated.toml" in str(exc)


@settings(max_examples=200, deadline=None)
@given(pos=st.integers(0, len(PAPER) - 1), junk=st.text(min_size=1, max_size=4))
def test_corrupted_scenario_text_loads_or_fails_cleanly(tmp_path_factory, pos, junk):
    f = tmp_path_factory.mktemp("c") / "c.toml"
    f.write_text(PAPER[:pos] + junk + PAPER[pos + 1 :], encoding="utf-8")
    try:
        dualarm.load_scenario(str(f))
    except dualarm.ScenarioError as exc:
        assert str(f) in str(exc)


# ---- determinism -------------------------------------------------------------------------------
def _without_wall_times(obj):
    if isinstance(obj, dict):
        return {k: _without_wall_times(v) for k, v in obj.items() if not k.endswith("wall_time")}
    if isinstance(obj, list):
        return [_without_wall_times(v) for v in obj]
    return obj


@pytest.mark.slow
def test_reproduce_is_deterministic(tmp_path):
    docs = []
    for name in ("a", "b"):
        r = runner.invoke(
            app,
            [
                "reproduce",
                "--seed",
                "0",
                "--scenario",
                "realistic",
                "--kinds",
                "cubic,quintic,topp",  # the paper's table and one row of the fastest kinds
                "--out",
                str(tmp_path / name),
            ],
        )
        assert r.exit_code == 0, r.output
        docs.append(json.loads((tmp_path / name / "summary.json").read_text()))
    assert _without_wall_times(docs[0]) == _without_wall_times(docs[1])
    assert (tmp_path / "a" / "polynomials.txt").read_text() == (
        tmp_path / "b" / "polynomials.txt"
    ).read_text()
