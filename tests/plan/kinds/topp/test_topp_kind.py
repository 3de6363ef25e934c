"""The ``topp`` kind (dualarm.plan.kinds.topp.topp_kind): feasible on the closed loop, tight,
reproducible.

Every verdict is re-checked independently: the answer is simulated again with ``simulate`` and
judged by ``rollout_margins`` (eq. 19), and the same reference stretched 1 % faster in time
(exact for a piecewise polynomial) must be infeasible. Measured on a 2-core machine: ``paper``
1.16476 s = 1.0008 x the toppra bound (1.16377 s), ``realistic`` 1.27256 s = 1.0935 x; the goals
of the kind are <= 1.02 x and <= 1.15 x.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from dualarm import DualArmError
from dualarm.plan import optimize
from dualarm.plan.kinds.topp.topp_kind import feedback_along_s, topp_plan
from dualarm.scenario import load_scenario
from dualarm.sim import ClosedLoop, rollout_margins, simulate
from dualarm.trajectory.timelaw import time_scaled

EXAMPLE = Path(__file__).resolve().parents[4] / "examples" / "long_forearm.toml"


def _feasible(sc, tr, loop):
    return rollout_margins(simulate(sc, tr, closed_loop=loop)).feasible


@pytest.fixture(scope="module", params=["paper", "realistic", str(EXAMPLE)])
def planned(request):
    sc = load_scenario(request.param)
    loop = ClosedLoop(sc)
    return sc, loop, optimize(sc, "topp", closed_loop=loop)


@pytest.mark.medium
def test_feasible_and_one_percent_faster_is_not(planned):
    sc, loop, res = planned
    assert res.feasible and res.method == "lp" and res.loop == "closed"
    T = res.duration
    assert res.reference.duration == pytest.approx(T, rel=1e-12)
    assert _feasible(sc, res.reference, loop)
    assert not _feasible(sc, time_scaled(res.reference, 0.99 * T), loop)
    assert res.binding is not None and res.margins["torque"] >= 0.0


def test_goals_against_the_straight_path_bound(planned):
    sc, _, res = planned
    d = res.details
    assert d["ratio_to_bound"] == pytest.approx(res.duration / d["bound_duration"])
    assert d["ratio_to_bound"] >= 1.0 - 1e-3  # the bound (open loop) is a lower bound
    goal = {"paper": 1.02, "realistic": 1.15}.get(sc.name, 1.1)
    assert d["ratio_to_bound"] <= goal
    # much faster than the quintic's closed-loop optimum (1.62 s on paper)
    assert res.duration < 0.8 * optimize(sc, "quintic", "exact").duration


@pytest.mark.medium
def test_reproducible(paper):
    a = optimize(paper, "topp")
    b = optimize(paper, "topp")
    assert a.duration == b.duration and a.evaluations == b.evaluations
    np.testing.assert_array_equal(a.reference.coefs, b.reference.coefs)
    assert a.seed is None and a.to_dict()["coefficients"] is None


def test_learned_margins_follow_the_feedback(paper):
    """feedback_along_s bins the feedback torque to the grid: a synthetic run whose feedback is
    +2 N m on joint 1 for s < 0.5 and -1 N m after gives U = 2 / L = 2 there (window aside)."""
    from dualarm.plan.kinds.verify import FeedbackRun

    s = np.linspace(0, 1, 3001)
    z0, zf = np.zeros(3), np.array([1.0, 0.0, 0.0])
    u = np.zeros((len(s), 6))
    u[:, 0] = np.where(s < 0.5, 2.0, -1.0)
    run = FeedbackRun(s, s[:, None] * zf, u, u, 0, True)
    grid = np.linspace(0, 1, 101)
    U, L = feedback_along_s([run], grid, z0, zf, window=3)
    assert np.all(U[:45, 0] == 2.0) and np.all(L[:45, 0] == 2.0)
    assert np.all(U[56:, 0] == -1.0) and np.all(L[56:, 0] == -1.0)
    assert U[50, 0] == 2.0 and L[50, 0] == -1.0  # the window spans the step


@pytest.mark.medium
def test_several_plants(paper):
    heavy = dataclasses.replace(
        paper, plant=dataclasses.replace(paper.plant, object_mass_scale=1.2)
    )
    loops = [ClosedLoop(paper), ClosedLoop(heavy)]
    plan = topp_plan(paper, closed_loops=loops, iterations=2)
    tr = plan.tightened.trajectory
    assert plan.plants == 2
    assert all(_feasible(cl.scenario, tr, cl) for cl in loops)
    faster = time_scaled(tr, 0.99 * tr.duration)
    assert not all(_feasible(cl.scenario, faster, cl) for cl in loops)


def test_bad_inputs(paper):
    moving = dataclasses.replace(
        paper, task=dataclasses.replace(paper.task, goal_velocity=(0.1, 0.0, 0.0))
    )
    with pytest.raises(DualArmError, match="rest-to-rest"):
        optimize(moving, "topp")
    with pytest.raises(DualArmError, match="method 'ga'"):
        optimize(paper, "topp", "ga")
    with pytest.raises(DualArmError, match="loop 'open'"):
        optimize(paper, "topp", loop="open")
    with pytest.raises(DualArmError, match="unknown option"):
        optimize(paper, "topp", options={"budget": 3})
