"""Robust topp and spline (docs/architecture.md, "Robust planning"): a shape learned on the nominal
plant and the hardest plants of an independent shaping draw, stretched in time until it holds
on every training plant.

On the ``uncertain`` set with N = 12 training plants (M = 20 fresh ones) the answer is checked
against independent re-simulations of every training plant, its tightness against the binding
plant just below it, the certificate against its definition, the validation against a Monte
Carlo of the same fresh plants, and the shape's independence of the training plants by
planning on another training draw.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.errors import DualArmError
from dualarm.plan.kinds.registry import get_kind
from dualarm.plan.kinds.robust_kinds import hardest_plants
from dualarm.plan.optimize import optimize
from dualarm.plan.robust.montecarlo import monte_carlo
from dualarm.plan.robust.plants import SHAPING, TRAINING, PlantSet, plant_variants
from dualarm.report.export import jsonable
from dualarm.scenario import dumps_scenario
from dualarm.sim import rollout_margins, simulate
from dualarm.trajectory.timelaw import time_scaled
from dualarm.uncertainty import VALIDATION

runner = CliRunner()
N, M = 12, 20
CHEAP = {"shaping": 1, "intervals": 40, "grid": 1001}  # a coarse LP, one shaping plant: seconds


def _small(n=N, validation=M, seed=0):
    sc = dualarm.load_scenario("uncertain")
    u = dataclasses.replace(sc.uncertainty, samples=n, validation=validation, seed=seed)
    return sc.replace(uncertainty=u)


@pytest.fixture(scope="module")
def topp12():
    sc = _small()
    return sc, optimize(sc, "topp", robust=True)  # the defaults: 8 shaping plants of 12


def _feasible(sc, tr):
    return rollout_margins(simulate(sc, tr)).feasible


@pytest.mark.slow
def test_robust_topp_holds_on_every_training_plant_and_is_tight(topp12):
    sc, res = topp12
    r = res.robust
    assert res.feasible and r.samples == N and r.monotone
    _, variants = plant_variants(sc)
    for variant in variants:  # an independent re-simulation of each training plant
        assert _feasible(variant, res.reference)
    assert _feasible(sc, res.reference)  # and the nominal plant
    # 1e-5 s faster (10 x the bisection's tolerance) breaks a limit on the binding plant, or
    # on the nominal plant when the shape's own nominal minimum is what binds
    faster = time_scaled(res.reference, res.duration - 1e-5)
    nominal_binds = res.duration == res.details["shape_nominal_duration"]
    assert not _feasible(sc if nominal_binds else variants[r.binding_index], faster)


@pytest.mark.slow
def test_robust_topp_is_no_faster_than_the_nominal_topp(topp12):
    sc, res = topp12
    nominal = optimize(sc, "topp", options=dict(get_kind("topp").robust_options))
    assert res.robust.nominal_duration == nominal.duration
    # not a theorem: the nominal topp rides the torque limits on the model, and every sampled
    # plant adds feedback torque on top (a heavier object, another friction, the grasp error)
    assert res.duration >= nominal.duration
    assert res.duration == pytest.approx(
        res.details["robust_stretch"] * res.details["shape_duration"], rel=1e-6
    )
    assert res.details["ratio_to_bound"] == res.duration / res.details["bound_duration"]


@pytest.mark.medium
def test_robust_topp_json_certificate_and_validation(topp12):
    sc, res = topp12
    d = json.loads(json.dumps(jsonable(res.to_dict())))
    assert d["coefficients"] is None and d["trajectory"] == "topp"
    r = d["robust"]
    for key in ("samples", "confidence", "epsilon", "binding_sample", "validation"):
        assert key in r
    # the scalar scenario bound: the decision is the shape's time stretch
    assert r["epsilon"] == pytest.approx(1 - (1 - 0.999) ** (1 / N), rel=1e-12)
    assert "1 - (1 - confidence)^(1/N)" in r["epsilon_formula"]
    assert "shaping stream" in r["epsilon_formula"]
    v = r["validation"]
    assert v["samples"] == M and v["rate"] == v["violations"] / M
    mc = monte_carlo(sc, res.reference, M, stream=VALIDATION)
    assert mc.violations == v["violations"]
    sh = d["details"]["shaping"]
    assert sh["pool"] == N and len(sh["plants"]) == 8 and sh["stream"] == "shaping"
    assert sh["nominal_margins"] == sorted(sh["nominal_margins"])  # the hardest first


@pytest.mark.slow
def test_the_shape_does_not_depend_on_the_training_plants():
    sc = _small(6, validation=0)
    a = optimize(sc, "topp", robust=True, options=CHEAP)
    other = PlantSet(sc, 6, start=6)  # another 6 training plants, the same shaping draw
    b = optimize(sc, "topp", robust=True, options=CHEAP, plants=other)
    assert a.details["shaping"] == b.details["shaping"]
    assert a.details["shape_duration"] == b.details["shape_duration"]
    # the shaping plants are not training plants: the streams are independent
    shaping, _ = plant_variants(sc, 6, stream=SHAPING)
    training, _ = plant_variants(sc, 12, stream=TRAINING)
    assert not any(s == t for s in shaping for t in training)
    for res, plants in ((a, PlantSet(sc)), (b, other)):
        assert res.robust.validation is None  # validation = 0: not validated
        assert np.all(plants.evaluate([res.reference]).feasible)


@pytest.mark.slow
def test_cli_robust_topp_same_seed_same_answer_and_export(topp12, tmp_path):
    sc, res = topp12
    path = tmp_path / "u.toml"
    path.write_text(dumps_scenario(sc))
    out, csv = tmp_path / "o.json", tmp_path / "plan.csv"
    args = ["optimize", "-s", str(path), "-t", "topp", "--robust", "--json", str(out)]
    r = runner.invoke(app, [*args, "--export", str(csv)])
    assert r.exit_code == 0, r.output
    assert "certified epsilon" in r.stdout and f"validation on {M} fresh plants" in r.stdout
    d = json.loads(out.read_text())
    assert d["robust"]["samples"] == N and d["robust"]["validation"]["samples"] == M
    lines = csv.read_text().splitlines()
    assert lines[0].startswith("t,x,y,theta") and len(lines) > 100
    assert d["duration"] == res.duration  # the same scenario and seed: the same answer
    assert d["robust"]["binding_sample"] == jsonable(res.robust.binding_sample)


@pytest.mark.slow
def test_robust_spline_holds_on_every_training_plant():
    sc = _small(validation=0)
    res = optimize(sc, "spline", robust=True, seed=3, options={"shaping": 1, "budget": 60})
    assert res.robust.monotone and res.duration >= res.robust.nominal_duration
    _, variants = plant_variants(sc)
    assert all(_feasible(v, res.reference) for v in variants)


def test_what_cannot_be_robust_is_bad_input():
    sc = _small(3, 0)
    with pytest.raises(DualArmError, match="no robust planner"):
        optimize(sc, "free", robust=True)
    with pytest.raises(DualArmError, match="shaping"):
        optimize(sc, "topp", robust=True, options={"shaping": -1})
    with pytest.raises(DualArmError, match="PlantSet"):
        optimize(sc, "topp", robust=True, plants=[])


def test_hardest_plants_are_the_smallest_margins_first():
    assert hardest_plants(np.array([0.3, -0.1, 0.2, -0.1, -0.5]), 3) == [4, 1, 3]
    assert hardest_plants(np.array([0.1, 0.2]), 5) == [0, 1]
    assert hardest_plants(np.array([0.1]), 0) == []
