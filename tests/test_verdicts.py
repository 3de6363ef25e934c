"""One verdict, one exit code: a run that breaks a limit exits 1, the exact optimum is never
contradicted by its own margins, a goal equal to the start gets one answer everywhere, and a
run cut short is no verdict on the motion."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.plan import DurationProblem
from dualarm.trajectory import task_trajectory

runner = CliRunner()


def one_line(result, code, *needles):
    assert result.exit_code == code, result.output
    err = result.stderr.strip()
    assert len(err.splitlines()) == 1 and err.startswith("dualarm: error:"), err
    for n in needles:
        assert n in err, err


def test_simulate_over_a_limit_exits_1_after_its_verdict():
    # before: "INFEASIBLE (ok)" and exit 0
    r = runner.invoke(app, ["simulate", "-T", "1.5"])
    assert r.exit_code == 1, r.output
    assert "INFEASIBLE (a limit of eq. 19 is broken)" in r.stdout and "binding: torque" in r.stdout
    assert r.stderr == ""
    assert runner.invoke(app, ["simulate", "-T", "2"]).exit_code == 0


def test_rollout_carries_its_verdict(paper):
    ro = dualarm.simulate(paper, task_trajectory(paper, "quintic", 1.5))
    m = dualarm.sim.rollout_margins(ro)
    np.testing.assert_array_equal(ro.margins.margin, m.margin)
    assert ro.completed and ro.covers_motion and not ro.feasible
    assert ro.margins.by_kind["torque"] < 0
    ok = dualarm.simulate(paper, task_trajectory(paper, "quintic", 2.0))
    assert ok.feasible and min(ok.margins.by_kind.values()) >= 0


def heavy(vmax: float):
    """A 10 kg object with low joint velocity limits (the velocity limit binds)."""
    sc = dualarm.load_scenario("paper")
    arms = tuple(
        dataclasses.replace(a, velocity_max=(vmax,) * 3, torque_max=(60.0,) * 3) for a in sc.arms
    )
    obj = dataclasses.replace(sc.object, mass=10.0, inertia=4 * sc.object.inertia)
    opt = dataclasses.replace(sc.optimizer, duration_bounds=(0.5, 30.0))
    return sc.replace(arms=arms, object=obj, optimizer=opt)


@pytest.mark.medium
@pytest.mark.parametrize("kind", ["cubic", "quintic"])
@pytest.mark.parametrize("vmax", [0.5, 1.0])
def test_exact_optimum_is_never_contradicted_by_its_margins(kind, vmax):
    # before: the margins interpolated a parabola through the grid and overshot the polished
    # peak by ~8e-12, so "feasible": false came with exit 0 (the quintic at these limits)
    sc = heavy(vmax)
    res = dualarm.optimize(sc, kind, "exact")
    d = res.to_dict()
    assert d["feasible"] is True and min(d["margins"].values()) >= 0.0, d["margins"]
    assert res.binding.kind == "joint_velocity" and res.binding.margin >= 0.0
    # tight: 1e-9 shorter is infeasible by the same evaluation
    prof = DurationProblem(sc, kind, "open").profile
    assert not prof.margins(res.duration * (1 - 1e-9)).feasible
    # and by an independent brute-force re-check on 50001 points with the numpy model: the
    # sampled velocity peak within 1e-12 of the limit (rounding), 1e-6 shorter breaks it (the
    # grid misses the true peak by ~1e-9 relative, far below the 1e-6 step)
    system = dualarm.DualArmSystem(sc)
    for T, inside in ((res.duration, True), (res.duration * (1 - 1e-6), False)):
        tr = DurationProblem(sc, kind).trajectory(T)
        z, zd, _ = tr.evaluate(np.linspace(0.0, T, 50001))
        A, _ = system.velocity_maps(z, zd)
        peak = np.max(np.abs((A @ zd[:, :, None])[:, :, 0]) / vmax)
        assert (peak <= 1 + 1e-12) == inside, (T, peak)


def test_exact_json_agrees_with_its_margins(tmp_path):
    sc = heavy(1.0)
    f = tmp_path / "heavy.toml"
    f.write_text(dualarm.scenario.dumps_scenario(sc))
    js = tmp_path / "r.json"
    r = runner.invoke(
        app, ["optimize", "-s", str(f), "-t", "quintic", "-m", "exact", "--json", str(js)]
    )
    assert r.exit_code == 0, r.output
    d = json.loads(js.read_text())
    assert d["feasible"] is True and min(d["margins"].values()) >= 0.0


@pytest.fixture
def same_pose(tmp_path):
    sc = dualarm.load_scenario("paper")
    other = sc.replace(task=dataclasses.replace(sc.task, goal=sc.task.start))
    f = tmp_path / "same.toml"
    f.write_text(dualarm.scenario.dumps_scenario(other))
    return str(f)


@pytest.mark.parametrize(
    "args",
    [
        ["scenario", "check"],
        ["optimize", "-m", "exact"],
        ["optimize", "-m", "bisect"],
        ["optimize", "-m", "ga"],
        ["bound"],
    ],
)
def test_goal_equal_to_start_is_one_answer_everywhere(same_pose, args):
    # before: check ok, bisect 0.2 s, GA 0.2007 s, exact numpy warnings and exit 1
    full = [*args, same_pose] if args[0] == "scenario" else [*args, "-s", same_pose]
    r = runner.invoke(app, full)
    one_line(r, 2, "task.goal", "equals task.start", "no motion to plan")
    assert "Warning" not in r.output


def test_goal_equal_to_start_in_the_api(same_pose):
    with pytest.raises(dualarm.ScenarioError, match="no motion to plan"):
        dualarm.optimize(same_pose, "quintic", "exact")
    # holding the object still is a run like any other
    sc = dualarm.load_scenario(same_pose)
    assert dualarm.simulate(sc, task_trajectory(sc, "quintic", 1.0)).feasible


def test_t_end_before_the_motion_ends_is_refused():
    # before: the first second of a 2-s motion was reported as the whole motion, feasible
    one_line(runner.invoke(app, ["simulate", "-T", "2", "--t-end", "1"]), 2, "--t-end", "T_f = 2 s")
    assert runner.invoke(app, ["simulate", "-T", "2", "--t-end", "2.3"]).exit_code == 0


def test_a_run_cut_short_is_no_verdict_in_the_api(paper):
    ro = dualarm.simulate(paper, task_trajectory(paper, "quintic", 2.0), t_end=1.0)
    assert ro.completed and ro.margins.feasible  # what was simulated is inside the limits
    assert not ro.covers_motion and not ro.feasible  # but it is not the whole motion
