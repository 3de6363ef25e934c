"""PlantSet.evaluate: one batch of every (reference, plant) pair, each plant with its own noise
seed, equals one ClosedLoop.run per plant bit for bit."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dualarm
from dualarm.errors import ScenarioError
from dualarm.plan.robust.plants import PlantSet, plant_variants
from dualarm.scenario import parse_scenario
from dualarm.sim import ClosedLoop
from dualarm.trajectory import task_trajectory


@pytest.mark.medium
def test_batched_evaluation_equals_one_run_per_plant():
    sc = dualarm.load_scenario("uncertain")
    ps = PlantSet(sc, 9)
    assert ps._batch() is not None  # the noisy plants go into one batch
    refs = [task_trajectory(sc, "quintic", d) for d in (1.5, 1.9)]
    for kw in ({}, {"stop_on_violation": True}, {"envelope": True}, {"plants": [4, 1, 4]}):
        got = ps.evaluate(refs, **kw)
        idx = np.arange(len(ps)) if "plants" not in kw else np.asarray(kw["plants"])
        want = ps._evaluate_each(
            refs, idx, kw.get("stop_on_violation", False), kw.get("envelope", False)
        )
        for f in ("plants", "margin", "value", "times", "status", "tau_lo", "tau_hi"):
            a, b = getattr(got, f), getattr(want, f)
            assert (a is None) == (b is None), f
            if a is not None:
                np.testing.assert_array_equal(a, b, f)
        assert got.reasons == want.reasons


def test_variants_and_their_batch_equal_the_validated_replacements():
    sc = dualarm.load_scenario("uncertain")
    values, variants = plant_variants(sc, 6)
    for v, got in zip(values, variants, strict=True):
        want = sc.replace(plant=dataclasses.replace(sc.plant, **v))
        assert got == want and got.plant == want.plant
    ps = PlantSet(sc, 6)
    packed = ClosedLoop(ps.scenarios[0]).plant_batch(variants)
    for f in ("dynamics", "friction", "z_start", "zd_start", "substeps", "noise_seeds"):
        np.testing.assert_array_equal(getattr(ps._batch(), f), getattr(packed, f), f)


def test_per_plant_loops_are_built_only_when_asked_for():
    sc = dualarm.load_scenario("uncertain")
    ps = PlantSet(sc, 5)
    assert ps.closed_loops.built() == 1  # the first plant's: it runs the batches
    ps.evaluate([task_trajectory(sc, "quintic", 1.9)])
    assert ps.closed_loops.built() == 1
    loop = ps.closed_loops[3]
    assert ps.closed_loops[3] is loop and ps.closed_loops.built() == 2
    own = ClosedLoop(ps.scenarios[3])
    assert loop.substeps == own.substeps and np.array_equal(loop.dyn_p, own.dyn_p)
    assert len(ps.closed_loops[1:]) == 4 and ps.closed_loops[-1] is ps.closed_loops[4]
    with pytest.raises(IndexError):
        ps.closed_loops[5]


def _unreachable_set(seed: int) -> dualarm.Scenario:
    data = dualarm.load_scenario("uncertain").to_dict()
    data["uncertainty"]["initial_error"] = {"uniform": [[0.0, 0.0, 0.0], [2.5, 0.0, 0.0]]}
    data["uncertainty"]["seed"] = seed
    return parse_scenario(data)


def test_an_unreachable_plant_start_raises_as_its_own_loop_does():
    for seed in range(20):  # a set whose first plant is reachable and a later one is not
        sc = _unreachable_set(seed)
        _, variants = plant_variants(sc, 8)
        try:
            ClosedLoop(variants[0])
        except ScenarioError:
            continue
        try:
            for v in variants[1:]:
                ClosedLoop(v)
        except ScenarioError as exc:
            want = str(exc)
            break
    else:
        pytest.skip("no such draw")
    with pytest.raises(ScenarioError) as got:
        PlantSet(sc, 8)
    assert str(got.value) == want and "plant.initial_error" in want
