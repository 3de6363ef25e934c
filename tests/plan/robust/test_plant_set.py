"""PlantSet.evaluate: one batch of every (reference, plant) pair, each plant with its own noise
seed, equals one ClosedLoop.run per plant bit for bit."""

from __future__ import annotations

import numpy as np

import dualarm
from dualarm.plan.robust.plants import PlantSet
from dualarm.trajectory import task_trajectory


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
