"""Sweep cases: a case's scenario is the base with its axis values, checked by the scenario's
own validation (a bad value gives the same one-line error as a bad file); planning a case is
the same as calling optimize on that scenario; resume keys follow the resolved scenario."""

from __future__ import annotations

import dataclasses

import pytest

from dualarm.errors import DualArmError, ScenarioError
from dualarm.plan import optimize
from dualarm.study.sweep.cases import resolve_case, resolve_cases, run_case
from dualarm.study.sweep.spec import parse_sweep_spec


def make(axes, **plan):
    return parse_sweep_spec(
        {"scenario": "paper", "plan": {"method": "exact", **plan}, "axes": axes}
    )


def test_a_case_is_the_base_with_its_values(paper):
    s = make(
        [
            {"key": "object.mass", "values": [4.0]},
            {"key": "task.goal", "index": 1, "values": [1.8]},
            {"key": "arms[0].torque_max", "values": [[31.0, 32.0, 33.0]]},
            {"key": "controller.Ks", "values": [150.0]},
        ]
    )
    (case,) = resolve_cases(s)
    want = paper.replace(
        object=dataclasses.replace(paper.object, mass=4.0),
        task=dataclasses.replace(paper.task, goal=(paper.task.goal[0], 1.8, paper.task.goal[2])),
        arms=(dataclasses.replace(paper.arms[0], torque_max=(31.0, 32.0, 33.0)), paper.arms[1]),
        controller=dataclasses.replace(paper.controller, Ks=(150.0,) * 6),
    )
    assert case.valid and case.scenario == want
    assert case.params == (
        ("object.mass", 4.0),
        ("task.goal[1]", 1.8),
        ("arms[0].torque_max", [31.0, 32.0, 33.0]),
        ("controller.Ks", 150.0),
    )


def test_a_bad_value_is_an_invalid_case_with_the_scenarios_own_error(paper):
    s = make([{"key": "object.mass", "values": [-1.0]}])
    (case,) = resolve_cases(s)
    with pytest.raises(ScenarioError) as info:
        paper.replace(object=dataclasses.replace(paper.object, mass=-1.0))
    assert not case.valid and case.scenario is None
    assert case.reason == str(info.value) == "paper: object.mass: must be > 0, got -1.0"
    (row,) = run_case(case, s.plan)[:1]
    assert row.status == "invalid" and row.reason == case.reason and row.duration is None


def test_an_unreachable_goal_is_an_invalid_case_with_the_planners_error(paper):
    s = make([{"key": "task.goal", "index": 0, "values": [3.3]}], trajectories=["quintic"])
    (case,) = resolve_cases(s)
    far = paper.replace(task=dataclasses.replace(paper.task, goal=(3.3, *paper.task.goal[1:])))
    with pytest.raises(DualArmError) as info:
        optimize(far, "quintic", "exact")
    assert info.value.exit_code == 2
    assert not case.valid and case.scenario == far
    assert case.reason == " ".join(str(info.value).split()) and "out of reach" in case.reason


@pytest.mark.medium
def test_planning_a_case_equals_optimize(paper):
    s = make(
        [{"key": "object.mass", "values": [1.0, 9.0]}, {"key": "arms.torque_max", "values": [25.0]}]
    )
    for case in resolve_cases(s):
        rows = run_case(case, s.plan)
        assert [r.trajectory for r in rows] == ["cubic", "quintic"]
        for r in rows:
            try:
                res = optimize(case.scenario, r.trajectory, "exact")
            except DualArmError as exc:  # the heavy object: the static torque exceeds 25 N m
                assert r.status == "infeasible" and exc.exit_code == 1
                assert r.reason == " ".join(str(exc).split())
                continue
            assert r.status == "ok" and r.feasible and r.duration == res.duration
            b = res.binding
            assert (r.binding_kind, r.binding_arm, r.binding_joint) == (b.kind, b.arm, b.joint)
            assert r.evaluations == res.evaluations and r.margins == res.margins
    statuses = {r.status for c in resolve_cases(s) for r in run_case(c, s.plan)}
    assert statuses == {"ok", "infeasible"}


def test_resume_keys_follow_the_resolved_scenario_and_the_planning():
    s = make([{"key": "object.mass", "values": [2.5, 3.0, 2.5]}])
    a, b, c = resolve_cases(s)
    assert a.keys == c.keys and a.keys != b.keys  # same resolved scenario, same key
    assert len(set(a.keys)) == 2  # one per trajectory kind
    s_ga = make([{"key": "object.mass", "values": [2.5]}], method="ga", loop="closed")
    assert resolve_cases(s_ga)[0].keys != a.keys
    bad = make([{"key": "object.mass", "values": [-1.0, -2.0]}])
    x, y = resolve_cases(bad)
    assert x.keys != y.keys  # invalid cases are keyed on their values


def test_an_unexpected_failure_is_an_error_row(monkeypatch):
    from dualarm.study.sweep import cases as sweep_cases

    s = make([{"key": "object.mass", "values": [2.5]}], trajectories=["quintic"])
    case = resolve_case(s, 0, (2.5,))

    def boom(*args, **kwargs):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(sweep_cases, "optimize", boom)
    (row,) = run_case(case, s.plan)
    assert row.status == "error" and row.reason == "ZeroDivisionError: division by zero"
