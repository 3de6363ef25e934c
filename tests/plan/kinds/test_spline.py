"""The ``spline`` kind (dualarm.plan.kinds.spline): CMA-ES on the closed loop, with small budgets.

Each answer is re-checked independently (``simulate`` + eq. 19 margins), and the same reference
1 % faster (an exact time stretch) must be infeasible. With the default budget (3000 rollouts)
``paper`` reaches 1.2429 s = 1.068 x the toppra bound; the small budgets here only test the
machinery, not the optimum.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dualarm import DualArmError
from dualarm.plan import optimize
from dualarm.plan.kinds.spline import fit_to_bound, spline_plan, spline_reference
from dualarm.plan.path.toppra_bound import time_optimal_bound
from dualarm.scenario import load_scenario
from dualarm.sim import ClosedLoop, rollout_margins, simulate
from dualarm.trajectory.timelaw import time_scaled

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "long_forearm.toml"
SMALL = {"budget": 120, "popsize": 8}


def _feasible(sc, tr, loop):
    return rollout_margins(simulate(sc, tr, closed_loop=loop)).feasible


@pytest.mark.medium
@pytest.mark.parametrize("name", ["paper", str(EXAMPLE)])
def test_feasible_tight_and_above_the_bound(name):
    sc = load_scenario(name)
    loop = ClosedLoop(sc)
    res = optimize(sc, "spline", seed=3, closed_loop=loop, options=SMALL)
    assert res.feasible and res.method == "cmaes" and res.seed == 3
    T = res.duration
    assert _feasible(sc, res.reference, loop)
    assert not _feasible(sc, time_scaled(res.reference, 0.99 * T), loop)
    d = res.details
    assert d["ratio_to_bound"] >= 1.0 - 1e-3
    assert len(d["control_points"]) == 8 + 6 and d["degree"] == 5
    assert res.history and res.history[-1].evaluations <= SMALL["budget"] + 12 + 8
    # the details rebuild the answer: the time law s(t/T) with its control points
    rebuilt = spline_reference(sc, np.array(d["control_points"][3:-3]), T)
    t = np.linspace(0, T, 101)
    np.testing.assert_allclose(rebuilt(t), res.reference(t), atol=1e-12)


@pytest.mark.medium
def test_same_seed_same_result_other_seed_other_search(paper):
    loop = ClosedLoop(paper)
    a = spline_plan(paper, closed_loops=loop, seed=5, budget=60, popsize=6)
    b = spline_plan(paper, closed_loops=loop, seed=5, budget=60, popsize=6)
    c = spline_plan(paper, closed_loops=loop, seed=6, budget=60, popsize=6)
    assert a.tightened.evaluation.duration == b.tightened.evaluation.duration
    np.testing.assert_array_equal(a.free, b.free)
    assert [h.best for h in a.history] == [h.best for h in b.history]
    assert [h.best for h in a.history] != [h.best for h in c.history]


def test_initial_fit_follows_the_bound(paper):
    """The search starts from the spline closest to the bound's s(t/T): within 3 % of s."""
    bound = time_optimal_bound(paper)
    free = fit_to_bound(bound, 8)
    tr = spline_reference(paper, free, bound.duration)
    t = np.linspace(0, bound.duration, 200)
    d = bound.delta
    s_fit = (tr(t) - bound.z0) @ d / (d @ d)
    s_bound = (bound.reference()(t) - bound.z0) @ d / (d @ d)
    assert np.max(np.abs(s_fit - s_bound)) < 0.03


def test_bad_options(paper):
    with pytest.raises(DualArmError, match="unknown option"):
        optimize(paper, "spline", options={"grid": 3})
    with pytest.raises(DualArmError, match="budget"):
        spline_plan(paper, budget=0)
