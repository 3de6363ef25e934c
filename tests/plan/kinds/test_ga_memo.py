"""The polynomial GA simulates each distinct duration once (a crossover child in one dimension
repeats a parent's duration); its answer, history and evaluation count are those of the GA that
simulates every individual."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dualarm
from dualarm.plan.kinds.cubic_quintic import _run_ga, ga_options
from dualarm.plan.search.duration_problem import DurationProblem
from dualarm.plan.search.ga import ga_minimize


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper", "realistic"])
def test_memoised_ga_equals_the_ga_that_runs_every_individual(name):
    sc = dualarm.load_scenario(name)
    sc = sc.replace(optimizer=dataclasses.replace(sc.optimizer, max_generations=6))
    lo, hi = sc.optimizer.duration_bounds
    memo = DurationProblem(sc, "quintic", "closed")
    ev, evaluations, history, _ = _run_ga(memo, lo, hi, 0, None)
    plain = DurationProblem(sc, "quintic", "closed", closed_loop=memo.closed_loop)

    def every(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        evs = plain.evaluate(X[:, 0])
        return X[:, 0].copy(), np.array([e.violation for e in evs])

    want = ga_minimize(every, np.array([lo]), np.array([hi]), ga_options(sc), seed=0)
    assert ev.duration == float(want.x[0]) and evaluations == want.evaluations
    assert len(history) == len(want.history)
    for a, b in zip(history, want.history, strict=True):
        for f in dataclasses.fields(a):
            np.testing.assert_array_equal(getattr(a, f.name), getattr(b, f.name), f.name)
    assert memo.evaluations < plain.evaluations == want.evaluations  # repeats not simulated
    np.testing.assert_array_equal(
        ev.margins.margin, plain.evaluate([ev.duration])[0].margins.margin
    )
