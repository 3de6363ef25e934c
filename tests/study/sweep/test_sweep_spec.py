"""Sweep specs: axes, values and the product of cases; bad specs are bad input (exit 2) naming
the key, before any work (the CLI exits before a cluster starts)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from dualarm.cli import app
from dualarm.errors import ScenarioError
from dualarm.study.sweep import spec as sweep_spec
from dualarm.study.sweep.spec import load_sweep_spec, parse_sweep_spec

runner = CliRunner()


def spec(*axes: str, plan: str = 'method = "exact"', extra: str = "") -> str:
    text = f'scenario = "paper"\n[plan]\n{plan}\n{extra}\n'
    for a in axes:
        text += f"[[axes]]\n{a}\n"
    return text


def parse(text: str, tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(text)
    return load_sweep_spec(path)


def test_values_linspace_logspace_and_the_product(tmp_path):
    s = parse(
        spec(
            'key = "object.mass"\nvalues = [1, 2.5]',
            'key = "task.goal"\nindex = 0\nlinspace = [1.1, 1.4, 4]',
            'key = "controller.Ks"\nlogspace = [100, 400, 3]',
        ),
        tmp_path,
    )
    assert s.columns == ("object.mass", "task.goal[0]", "controller.Ks")
    assert s.axes[0].values == (1.0, 2.5)
    assert np.allclose(s.axes[1].values, np.linspace(1.1, 1.4, 4), rtol=0, atol=1e-15)
    assert np.allclose(s.axes[2].values, [100.0, 200.0, 400.0], rtol=1e-12)
    assert s.n_cases == 2 * 4 * 3
    cases = list(s.assignments())
    assert len(cases) == 24 and cases[0] == (1.0, 1.1, 100.0)
    assert cases[1][2] == pytest.approx(200.0) and cases[-1][0] == 2.5  # last axis fastest
    assert s.plan.method == "exact" and s.plan.loop == "open"
    assert s.plan.trajectories == ("cubic", "quintic")


def test_arm_keys_write_both_arms_or_one(paper):
    both = parse_sweep_spec(
        {"axes": [{"key": "arms.torque_max", "values": [20.0, [1.0, 2.0, 3.0]]}]}
    ).axes[0]
    one = parse_sweep_spec({"axes": [{"key": "arms[1].torque_max", "index": 2, "values": [7.0]}]})
    data = paper.to_dict()
    both.apply(data, 20.0)
    assert data["arms"][0]["torque_max"] == data["arms"][1]["torque_max"] == [20.0] * 3
    both.apply(data, [1.0, 2.0, 3.0])
    assert data["arms"][0]["torque_max"] == data["arms"][1]["torque_max"] == [1.0, 2.0, 3.0]
    one.axes[0].apply(data, 7.0)
    assert data["arms"][0]["torque_max"] == [1.0, 2.0, 3.0]
    assert data["arms"][1]["torque_max"] == [1.0, 2.0, 7.0]


def test_a_scenario_path_is_relative_to_the_spec(tmp_path, paper):
    from dualarm.scenario import dumps_scenario

    (tmp_path / "robot.toml").write_text(dumps_scenario(paper).replace('"paper"', '"mine"'))
    s = parse('scenario = "robot.toml"\n[[axes]]\nkey = "gravity"\nvalues = [9.81]\n', tmp_path)
    assert s.scenario.name == "mine"


BAD = [
    # (spec text, what the one-line error must name)
    (spec('key = "object.colour"\nvalues = [1]'), ["axes[0].key", "object.colour"]),
    (spec('key = "objekt.mass"\nvalues = [1]'), ["axes[0].key", "objekt.mass"]),
    (spec('key = "object.mass"\nvalues = []'), ["axes[0].values", "object.mass", "empty"]),
    (spec('key = "object.mass"\nlinspace = [1, 2, 0]'), ["object.mass", "empty"]),
    (spec('key = "object.mass"\nvalues = [1, "heavy"]'), ["object.mass", "wrong type"]),
    (spec('key = "controller.Ks"\nvalues = [[1, 2]]'), ["controller.Ks", "expected 6 values"]),
    (spec('key = "task.goal"\nindex = 3\nvalues = [1]'), ["axes[0].index", "task.goal"]),
    (spec('key = "object.mass"\nindex = 0\nvalues = [1]'), ["object.mass", "not a vector"]),
    (spec('key = "optimizer.population_size"\nvalues = [2.5]'), ["population_size", "integer"]),
    (spec('key = "plant.torque_saturation"\nvalues = [1]'), ["torque_saturation", "true or"]),
    (spec('key = "object.mass"\nvalues = [1]\nlinspace = [1, 2, 3]'), ["object.mass", "exactly"]),
    (spec('key = "object.mass"'), ["object.mass", "exactly one of"]),
    (spec('key = "object.mass"\nvalue = [1]'), ["axes[0].value", "unknown key"]),
    (spec('key = "object.mass"\nlogspace = [0, 1, 3]'), ["object.mass", "> 0"]),
    (
        spec('key = "arms.torque_max"\nvalues = [1]', 'key = "arms[1].torque_max"\nvalues = [2]'),
        ["axes[1].key", "arms[1].torque_max", "overlaps"],
    ),
    (spec(plan='method = "exact"\nspeed = 1'), ["plan.speed", "unknown key"]),
    (spec('key = "object.mass"\nvalues = [1]', plan='method = "fast"'), ["plan.method"]),
    (spec('key = "object.mass"\nvalues = [1]', plan='trajectories = ["septic"]'), ["septic"]),
    (spec('key = "object.mass"\nvalues = [1]', plan='loop = "closed"'), ["plan.loop", "exact"]),
    (spec(), ["axes", "at least one"]),
    ('scenario = "nowhere.toml"\n[[axes]]\nkey = "gravity"\nvalues = [1]', ["nowhere.toml"]),
    (spec('key = "gravity"\nvalues = [1]', extra="[run]\nchunk_size = -1"), ["run.chunk_size"]),
]


@pytest.mark.parametrize(("text", "needles"), BAD)
def test_bad_specs_name_the_key(tmp_path, text, needles):
    with pytest.raises(ScenarioError) as info:
        parse(text, tmp_path)
    for n in needles:
        assert n in str(info.value)


@pytest.mark.parametrize(("text", "needles"), [BAD[0], BAD[2], BAD[4], BAD[15]])
def test_bad_specs_exit_2_on_the_command_line(tmp_path, text, needles):
    path = tmp_path / "spec.toml"
    path.write_text(text)
    r = runner.invoke(app, ["sweep", str(path), "--out", str(tmp_path / "out")])
    assert r.exit_code == 2, r.output
    err = r.stderr.strip()
    assert len(err.splitlines()) == 1 and err.startswith("dualarm: error:"), err
    assert str(path) in err and all(n in err for n in needles), err
    assert not (tmp_path / "out").exists()  # nothing ran, nothing was written


def test_robust_sweeps_need_robust_planning(tmp_path, monkeypatch):
    text = spec('key = "object.mass"\nvalues = [1]', plan='method = "bisect"\nrobust = true')
    monkeypatch.setattr(sweep_spec, "robust_supported", lambda: False)
    path = tmp_path / "spec.toml"
    path.write_text(text)
    r = runner.invoke(app, ["sweep", str(path), "--out", str(tmp_path / "out")])
    assert r.exit_code == 2 and "robust sweeps need robust planning" in r.stderr, r.output
    monkeypatch.setattr(sweep_spec, "robust_supported", lambda: True)
    assert parse(text, tmp_path).plan.robust is True


def test_robust_support_follows_the_planner_signature():
    import inspect

    from dualarm.plan.optimize import optimize

    assert sweep_spec.robust_supported() == ("robust" in inspect.signature(optimize).parameters)


def test_the_resume_identity_ignores_settings_that_do_not_change_the_answer():
    from dualarm.study.sweep.spec import PlanSpec

    exact = PlanSpec(method="exact", loop="open", seed=1, tol=1e-3)
    assert exact.identity("cubic") == PlanSpec(method="exact", loop="open").identity("cubic")
    ga = PlanSpec(method="ga", loop="closed")
    assert ga.identity("cubic") != PlanSpec(method="ga", loop="closed", seed=1).identity("cubic")
    assert math.isclose(PlanSpec(method="bisect", loop="closed").identity("cubic")["tol"], 1e-6)


def test_the_example_specs_parse():
    from pathlib import Path

    import dualarm
    from dualarm.study.sweep.run import sweep

    root = Path(__file__).resolve().parents[3] / "examples" / "sweeps"
    ws = load_sweep_spec(root / "workspace_map.toml")
    assert ws.n_cases == 400 and ws.columns == ("task.goal[0]", "task.goal[1]")
    assert ws.plan.method == "exact" and ws.plan.trajectories == ("cubic", "quintic")
    design = load_sweep_spec(root / "design.toml")
    assert design.n_cases == 25 and design.plan.loop == "closed"
    assert dualarm.sweep is sweep  # the public API
