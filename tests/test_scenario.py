"""Scenario files (the schema of `dualarm scenario show`): the built-in values, the TOML round trip and every kind of bad
file, each of which must raise ScenarioError naming the file and the key."""

from __future__ import annotations

import dataclasses
import math
from importlib import resources
from pathlib import Path

import pytest

import dualarm
from dualarm.scenario import ArmParams, GraspParams, dumps_scenario, load_scenario

PAPER_TEXT = resources.files("dualarm").joinpath("scenarios/paper.toml").read_text()


def _variant(tmp_path: Path, *subs: tuple[str, str], text: str = PAPER_TEXT) -> Path:
    """Write the paper TOML with each (old, new) replaced once (first occurrence: arm 1)."""
    for old, new in subs:
        assert old in text, old
        text = text.replace(old, new, 1)
    path = tmp_path / "variant.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _without_second_arm() -> str:
    first = PAPER_TEXT.index("[[arms]]")
    second = PAPER_TEXT.index("[[arms]]", first + 1)
    return PAPER_TEXT[:second] + PAPER_TEXT[PAPER_TEXT.index("[object]") :]


# ---- the built-in values ----------------------------------------------------------------------
def test_paper_has_the_design_values():
    sc = load_scenario("paper")
    assert sc.name == "paper" and sc.gravity == 9.81
    arm1 = ArmParams(
        base=(0.4, 0.8),
        link_lengths=(1.0, 0.5, 0.2),
        link_com=(0.5, 0.25, 0.1),
        link_masses=(3.0, 1.5, 0.6),
        link_inertias=(0.25, 0.03125, 0.002),
        rotor_inertias=(1.0, 1.0, 0.5),
        elbow=-1,
        grasp_point=(-0.15, 0.0),
        grasp_angle=0.0,
        joint_min=(0.3, -1.5, -1.5),
        joint_max=(3.0, 6.0, 6.0),
        velocity_max=(10.0, 10.0, 10.0),
        torque_max=(30.0, 30.0, 30.0),
    )
    assert sc.arms[0] == arm1
    arm2 = dataclasses.replace(
        arm1, base=(1.4, 0.8), elbow=1, grasp_point=(0.15, 0.0), grasp_angle=math.pi
    )
    assert sc.arms[1] == arm2  # grasp_angle is π to the last digit of the file
    assert sc.object.mass == 2.5 and sc.object.size == (0.3, 0.2)
    # 1e-9: the file writes 0.0270833333 = m (w² + h²) / 12 rounded to 10 digits
    assert sc.object.inertia == pytest.approx(2.5 * (0.3**2 + 0.2**2) / 12, abs=1e-9)
    assert sc.task.start == (0.54, 1.4, 0.0)
    assert sc.task.goal[:2] == (1.3, 1.85)
    assert sc.task.goal[2] == math.pi / 6  # θ_f = π/6 exactly as a double (the paper prints π/6)
    assert sc.task.start_velocity == sc.task.goal_acceleration == (0.0, 0.0, 0.0)
    assert sc.controller.gamma == (10.0,) * 3 and sc.controller.Ks == (200.0,) * 6
    assert sc.plant.is_ideal and sc.plant.initial_error == (0.0, 0.0, 0.0)
    assert sc.simulation.dt == 0.001
    opt = sc.optimizer
    assert (opt.population_size, opt.max_generations, opt.elite_count) == (30, 20, 5)
    assert opt.function_tolerance == 1e-8 and opt.crossover == "scattered"
    assert opt.duration_bounds == (0.5, 10.0)
    assert sc.source == "paper"


def test_realistic_loads_and_differs_only_in_plant():
    paper, real = load_scenario("paper"), load_scenario("realistic")
    assert real.name == "realistic"
    assert real.plant != paper.plant and not real.plant.is_ideal
    assert real.plant.object_mass_scale == 1.2 and real.plant.torque_saturation is True
    assert real.arms == paper.arms and real.object == paper.object and real.task == paper.task
    assert real.controller == paper.controller and real.optimizer == paper.optimizer


@pytest.mark.parametrize("name", ["paper", "realistic", "uncertain", "grasp"])
def test_dumps_round_trip(tmp_path, name):
    """dumps_scenario (tomli-w) reads back to an equal scenario, [grasp] and [uncertainty]
    included."""
    if name == "grasp":
        grasp = GraspParams(normal_force=(1.0, 60.0), friction=0.5, moment_max=2.0)
        sc = load_scenario("uncertain").replace(grasp=grasp)
    else:
        sc = load_scenario(name)
    path = tmp_path / f"{name}.toml"
    path.write_text(dumps_scenario(sc), encoding="utf-8")
    back = load_scenario(path)
    assert back.source == str(path)  # the source records where it was read from ...
    assert dataclasses.replace(back, source=sc.source) == sc  # ... everything else is equal
    assert back.to_dict() == sc.to_dict()
    assert load_scenario(str(path)) == back  # a str path works like a Path


def test_loads_from_a_path(tmp_path):
    path = _variant(tmp_path, ('name = "paper"', 'name = "copy"'))
    sc = load_scenario(path)
    assert sc.name == "copy" and sc.arms == load_scenario("paper").arms


# ---- bad files --------------------------------------------------------------------------------
BAD = {
    # id: (substitutions, key named in the error)
    "malformed_toml": ([('name = "paper"', 'name = "paper')], ""),
    "unknown_top_level": ([("gravity = 9.81", "gravity = 9.81\ncolour = 1")], "colour"),
    "unknown_in_arms": ([("base = [0.4, 0.8]", "base = [0.4, 0.8]\nwrist = 1.0")], "arms[0].wrist"),
    "unknown_in_plant": (
        [("object_mass_scale = 1.0", "object_mass_scale = 1.0\nmass_scale = 1.0")],
        "plant.mass_scale",
    ),
    "missing_arm_key": ([("link_masses = [3.0, 1.5, 0.6]", "")], "arms[0].link_masses"),
    "missing_top_key": ([("gravity = 9.81", "")], "gravity"),
    "missing_section_key": ([("elite_count = 5", "")], "optimizer.elite_count"),
    "string_for_number": ([("mass = 2.5", 'mass = "2.5"')], "object.mass"),
    "bool_for_number": ([("gravity = 9.81", "gravity = true")], "gravity"),
    "bool_for_number_in_section": ([("dt = 0.001", "dt = false")], "simulation.dt"),
    "bool_in_vector": ([("base = [1.4, 0.8]", "base = [true, 0.8]")], "arms[1].base"),
    "float_for_int": (
        [("population_size = 30", "population_size = 30.0")],
        "optimizer.population_size",
    ),
    "int_for_bool": (
        [("object_mass_scale = 1.0", "object_mass_scale = 1.0\ntorque_saturation = 1")],
        "plant.torque_saturation",
    ),
    "number_for_string": ([('crossover = "scattered"', "crossover = 1")], "optimizer.crossover"),
    "bad_choice": ([('crossover = "scattered"', 'crossover = "uniform"')], "optimizer.crossover"),
    "scalar_for_vector": (
        [("link_lengths = [1.0, 0.5, 0.2]", "link_lengths = 1.0")],
        "arms[0].link_lengths",
    ),
    "short_vector": (
        [("link_lengths = [1.0, 0.5, 0.2]", "link_lengths = [1.0, 0.5]")],
        "arms[0].link_lengths",
    ),
    "long_vector": ([("Ks = [200.0, 200.0,", "Ks = [200.0, 200.0, 200.0,")], "controller.Ks"),
    "zero_mass": ([("mass = 2.5", "mass = 0.0")], "object.mass"),
    "negative_link_mass": (
        [("link_masses = [3.0, 1.5, 0.6]", "link_masses = [3.0, -1.5, 0.6]")],
        "arms[0].link_masses",
    ),
    "nonfinite": ([("gravity = 9.81", "gravity = inf")], "gravity"),
    "joint_min_above_max": (
        [("joint_min = [0.3, -1.5, -1.5]", "joint_min = [3.5, -1.5, -1.5]")],
        "arms[0].joint_min",
    ),
    "negative_torque_max": (
        [("torque_max = [30.0, 30.0, 30.0]", "torque_max = [30.0, -30.0, 30.0]")],
        "arms[0].torque_max",
    ),
    "elbow_2": ([("elbow = -1", "elbow = 2")], "arms[0].elbow"),
    "elbow_2_arm_2": ([("elbow = 1\n", "elbow = 2\n")], "arms[1].elbow"),
    "com_beyond_link": (
        [("link_com = [0.5, 0.25, 0.1]", "link_com = [0.5, 0.75, 0.1]")],
        "arms[0].link_com",
    ),
    "duration_bounds_reversed": (
        [("duration_bounds = [0.5, 10.0]", "duration_bounds = [10.0, 0.5]")],
        "optimizer.duration_bounds",
    ),
    "elite_count_equal_population": (
        [("elite_count = 5", "elite_count = 30")],
        "optimizer.elite_count",
    ),
    "elite_count_above_population": (
        [("elite_count = 5", "elite_count = 31")],
        "optimizer.elite_count",
    ),
    "empty_name": ([('name = "paper"', 'name = ""')], "name"),
}


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_file_raises_with_path_and_key(tmp_path, case):
    subs, key = BAD[case]
    path = _variant(tmp_path, *subs)
    with pytest.raises(dualarm.ScenarioError) as info:
        load_scenario(path)
    err = info.value
    assert str(path) in str(err)
    assert err.source == str(path)
    assert err.key == key
    if key:
        assert key in str(err)
    assert err.reason and err.reason in str(err)
    assert err.exit_code == 2


def test_malformed_toml_says_so(tmp_path):
    path = _variant(tmp_path, ('name = "paper"', 'name = "paper'))
    with pytest.raises(dualarm.ScenarioError, match="invalid TOML"):
        load_scenario(path)


def test_only_one_arm(tmp_path):
    path = tmp_path / "one_arm.toml"
    path.write_text(_without_second_arm(), encoding="utf-8")
    with pytest.raises(dualarm.ScenarioError, match=r"exactly 2 \[\[arms\]\]") as info:
        load_scenario(path)
    assert str(path) in str(info.value) and info.value.key == "arms"
    assert "arms" in str(info.value)


def test_nonexistent_path(tmp_path):
    path = tmp_path / "does_not_exist.toml"
    with pytest.raises(dualarm.ScenarioError, match="no such file") as info:
        load_scenario(path)
    assert str(path) in str(info.value)


def test_replace_revalidates():
    sc = load_scenario("paper")
    bad = dataclasses.replace(sc.optimizer, elite_count=sc.optimizer.population_size)
    with pytest.raises(dualarm.ScenarioError, match=r"optimizer\.elite_count"):
        sc.replace(optimizer=bad)
