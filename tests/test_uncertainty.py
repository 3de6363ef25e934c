"""The [uncertainty] section (docs/architecture.md, "Robust planning"): schema, validation naming the key, and sampling.

No simulation here: the draws are checked against their distributions (seeded, so the
statistical tolerances below are deterministic checks, sized at >= 5 standard errors so that
a correct sampler passes for any seed).
"""

from __future__ import annotations

import dataclasses
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.scenario import dumps_scenario, load_scenario
from dualarm.uncertainty import TRAINING, VALIDATION

UNCERTAIN = resources.files("dualarm").joinpath("scenarios/uncertain.toml").read_text()
PAPER = resources.files("dualarm").joinpath("scenarios/paper.toml").read_text()


def _with_section(tmp_path: Path, body: str, base: str = PAPER) -> Path:
    path = tmp_path / "u.toml"
    path.write_text(base + "\n[uncertainty]\n" + body + "\n", encoding="utf-8")
    return path


# ---- schema ------------------------------------------------------------------------------------
def test_uncertain_has_the_documented_set():
    sc = load_scenario("uncertain")
    u = sc.uncertainty
    assert (u.samples, u.validation, u.confidence, u.seed) == (300, 1000, 0.999, 0)
    assert u.keys == ("object_mass_scale", "link_mass_scale", "initial_error", "viscous_friction")
    d = {x.key: x for x in u.distributions}
    assert d["object_mass_scale"].kind == "uniform" and d["object_mass_scale"].lo == (0.8,)
    assert d["link_mass_scale"].kind == "normal" and d["link_mass_scale"].std == (0.03,)
    assert d["viscous_friction"].lo == (0.3,) * 6  # two numbers: the range of every joint
    # the realistic robot, its plant nominal
    real = load_scenario("realistic")
    assert sc.arms == real.arms and sc.controller == real.controller
    assert sc.plant.object_mass_scale == 1.0 and sc.plant.has_noise
    assert "uncertain" in dualarm.scenario.BUILTIN_SCENARIOS


def test_round_trip_through_toml(tmp_path):
    sc = load_scenario("uncertain")
    text = dumps_scenario(sc)
    assert "[uncertainty]" in text
    path = tmp_path / "rt.toml"
    path.write_text(text)
    assert load_scenario(str(path)) == sc
    # and a replace (which re-validates through to_dict) keeps it
    assert (
        sc.replace(plant=dataclasses.replace(sc.plant, noise_seed=3)).uncertainty == sc.uncertainty
    )


def test_old_files_without_the_section_stay_valid():
    for name in ("paper", "realistic"):
        sc = load_scenario(name)
        assert sc.uncertainty is None
        assert "[uncertainty]" not in dumps_scenario(sc) and "uncertainty" not in sc.to_dict()


def test_defaults_and_optional_mean(tmp_path):
    sc = load_scenario(
        str(_with_section(tmp_path, "initial_error = { normal = { std = [0.001, 0.001, 0.0] } }"))
    )
    u = sc.uncertainty
    assert (u.samples, u.validation, u.confidence, u.seed) == (200, 1000, 0.999, 0)
    assert u.distributions[0].mean == ()  # the [plant] value


@pytest.mark.parametrize(
    ("body", "key", "reason"),
    [
        (
            "link_mass_scale = { normal = { mean = 1.0, std = -0.1 } }",
            "link_mass_scale.normal.std",
            ">= 0",
        ),
        ("object_mass_scale = { uniform = [1.2, 0.8] }", "object_mass_scale.uniform", "above"),
        (
            "gripper_slip = { uniform = [0.0, 1.0] }",
            "uncertainty.gripper_slip",
            "unknown parameter",
        ),
        ("noise_seed = { uniform = [0, 10] }", "uncertainty.noise_seed", "own noise seed"),
        ("torque_saturation = { uniform = [0, 1] }", "uncertainty.torque_saturation", "switch"),
        (
            "initial_error = { uniform = [[0.0, 0.0], [0.001, 0.001]] }",
            "initial_error.uniform[0]",
            "expected 3 values",
        ),
        (
            "viscous_friction = { normal = { mean = 0.5, std = [0.1, 0.1] } }",
            "viscous_friction.normal.std",
            "expected 6",
        ),
        ("samples = 0", "uncertainty.samples", "> 0"),
        ("samples = -3", "uncertainty.samples", "> 0"),
        ("samples = true", "uncertainty.samples", "integer"),
        ("samples = 2.5", "uncertainty.samples", "integer"),
        ("validation = -1", "uncertainty.validation", ">= 0"),
        ("confidence = 1.0", "uncertainty.confidence", "(0, 1)"),
        ("confidence = 0", "uncertainty.confidence", "(0, 1)"),
        ("confidence = 1.5", "uncertainty.confidence", "(0, 1)"),
        ("object_mass_scale = { uniform = [0.0, 1.2] }", "object_mass_scale.uniform[0]", "> 0"),
        ("viscous_friction = { uniform = [-0.1, 0.5] }", "viscous_friction.uniform[0]", ">= 0"),
        (
            "object_mass_scale = { normal = { mean = -1.0, std = 0.1 } }",
            "object_mass_scale.normal.mean",
            "> 0",
        ),
        (
            "object_mass_scale = { uniform = [0.8, 1.2], normal = { std = 0.1 } }",
            "uncertainty.object_mass_scale",
            "expected",
        ),
        (
            "object_mass_scale = { triangular = [0.8, 1.2] }",
            "uncertainty.object_mass_scale",
            "expected",
        ),
        (
            "object_mass_scale = { normal = { sigma = 0.1 } }",
            "object_mass_scale.normal",
            "mean optional",
        ),
        ("object_mass_scale = { uniform = 0.8 }", "object_mass_scale.uniform", "[lo, hi]"),
        ("object_mass_scale = 1.1", "uncertainty.object_mass_scale", "expected"),
        ("control_period = { uniform = [0.001, inf] }", "control_period.uniform[1]", "finite"),
    ],
)
def test_bad_specs_name_the_key(tmp_path, body, key, reason):
    path = _with_section(tmp_path, body)
    with pytest.raises(dualarm.ScenarioError) as info:
        load_scenario(str(path))
    msg = str(info.value)
    assert str(path) in msg and key in msg and reason in msg, msg


def test_bad_spec_exits_2_on_the_command_line(tmp_path):
    path = _with_section(tmp_path, "link_mass_scale = { normal = { mean = 1.0, std = -0.03 } }")
    r = CliRunner().invoke(app, ["scenario", "check", str(path)])
    assert r.exit_code == 2
    assert "uncertainty.link_mass_scale.normal.std" in r.stderr and "Traceback" not in r.output


# ---- sampling ----------------------------------------------------------------------------------
def _draw(sc, n, stream=TRAINING, start=0):
    u = sc.uncertainty
    return u.sample_values(dataclasses.asdict(sc.plant), sc.simulation.dt, n, stream, start)


def test_same_seed_same_samples_and_prefixes_agree():
    sc = load_scenario("uncertain")
    a, b = _draw(sc, 30), _draw(sc, 30)
    assert a == b
    assert _draw(sc, 10) == a[:10]  # sample i does not depend on N
    assert _draw(sc, 5, start=10) == a[10:15]
    other = sc.replace(uncertainty=dataclasses.replace(sc.uncertainty, seed=1))
    assert _draw(other, 30) != a
    val = _draw(sc, 30, VALIDATION)
    assert all(v != t for v, t in zip(val, a, strict=True))  # an independent stream


@pytest.mark.medium
def test_draws_follow_their_distributions():
    sc = load_scenario("uncertain")
    vals = _draw(sc, 4000)
    m = np.array([v["object_mass_scale"] for v in vals])
    assert m.min() >= 0.8 and m.max() <= 1.2
    # uniform on [0.8, 1.2]: mean 1.0, std 0.4 / sqrt(12); standard error of the mean 0.0018
    assert abs(m.mean() - 1.0) < 0.01 and abs(m.std() - 0.4 / np.sqrt(12)) < 0.01
    link = np.array([v["link_mass_scale"] for v in vals])
    assert abs(link.mean() - 1.0) < 5 * 0.03 / np.sqrt(4000) and abs(link.std() - 0.03) < 0.003
    e = np.array([v["initial_error"] for v in vals])
    assert e.shape == (4000, 3)
    assert np.all(np.abs(e) <= [0.002, 0.002, 0.001])
    assert np.all(e.max(axis=0) > 0.9 * np.array([0.002, 0.002, 0.001]))  # the range is used
    f = np.array([v["viscous_friction"] for v in vals])
    assert f.shape == (4000, 6) and f.min() >= 0.3 and f.max() <= 0.7
    assert abs(np.corrcoef(f[:, 0], f[:, 1])[0, 1]) < 0.1  # components drawn independently
    seeds = [v["noise_seed"] for v in vals]  # the plant is noisy: each sample its own seed
    assert len(set(seeds)) == len(seeds)


def test_clipping_rounding_and_default_mean(tmp_path):
    body = (
        "seed = 3\n"
        "object_mass_scale = { normal = { mean = 0.1, std = 1.0 } }\n"
        "viscous_friction = { normal = { std = 1.0 } }\n"
        "control_period = { uniform = [0.0012, 0.0041] }\n"
    )
    sc = load_scenario(str(_with_section(tmp_path, body)))
    vals = _draw(sc, 2000)
    m = np.array([v["object_mass_scale"] for v in vals])
    assert m.min() > 0 and np.mean(m <= 1e-8) > 0.3  # clipped to > 0, not redrawn
    f = np.array([v["viscous_friction"] for v in vals])
    assert f.min() == 0.0 and np.mean(f == 0.0) > 0.3  # mean 0 (the [plant] value), clipped
    cp = np.array([v["control_period"] for v in vals])
    steps = cp / sc.simulation.dt
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
    assert set(np.round(steps).astype(int)) <= {1, 2, 3, 4}
    assert "noise_seed" not in vals[0]  # paper's plant is noise free
    # every drawn plant is a valid scenario
    for v in vals[:20]:
        sc.replace(plant=dataclasses.replace(sc.plant, **v))
