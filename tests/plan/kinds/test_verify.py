"""The shared closed-loop verification machinery (dualarm.plan.kinds.verify).

The planner used here is the smooth LP of the straight path with per-joint limits (the
interface the free-path OCP plugs into: torque limits (6,) in, an open-loop time-optimal
reference out). Every verdict is re-checked by an independent ``simulate`` + eq. 19 margins.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from dualarm import DualArmError, InfeasibleError
from dualarm.plan.kinds.topp.phase_lp import PathLP
from dualarm.plan.kinds.verify import (
    StretchProblem,
    as_closed_loops,
    make_executable,
    tighten,
    worst_margins,
)
from dualarm.scenario import as_array, load_scenario
from dualarm.sim import ClosedLoop, Margins, rollout_margins, simulate
from dualarm.trajectory import task_trajectory
from dualarm.trajectory.timelaw import time_scaled


@pytest.fixture(scope="module")
def realistic():
    return load_scenario("realistic")


def _lp_planner(sc, loop):
    lp = PathLP(loop)
    z0, zf = as_array(sc.task.start), as_array(sc.task.goal)
    return lambda tm: lp.solve(tm, -tm).reference(z0, zf)


def test_worst_margins_takes_the_smallest_entry():
    lim = np.ones((4, 6))
    a = Margins(np.full((3, 6), 0.5), np.zeros((3, 6)), np.zeros((3, 6)), lim)
    m = np.full((3, 6), 0.7)
    m[2, 4] = -0.1
    b = Margins(m, np.ones((3, 6)), np.full((3, 6), 2.0), lim, status=1, reason="violation")
    w = worst_margins([a, b])
    assert w.margin[2, 4] == -0.1 and w.time[2, 4] == 1.0 and w.value[2, 4] == 2.0
    assert w.margin[0, 0] == 0.5 and w.time[0, 0] == 0.0
    assert w.status == 1 and not w.feasible


def test_stretch_problem_agrees_with_simulate(paper):
    loop = ClosedLoop(paper)
    base = task_trajectory(paper, "quintic", 1.7)
    (ev,) = StretchProblem(base, [loop], "quintic").evaluate([1.9])
    ref = rollout_margins(simulate(paper, time_scaled(base, 1.9), closed_loop=loop))
    np.testing.assert_allclose(ev.margins.margin, ref.margin, atol=1e-12)
    assert ev.feasible == ref.feasible


def test_tighten_finds_the_closed_loop_optimum_of_a_polynomial(paper):
    """A quintic stretched in time is the quintic of another duration: tighten must land on
    the closed-loop bisection's 1.621004 s (tests/plan/test_bound.py), to its tolerance."""
    loop = ClosedLoop(paper)
    t = tighten(task_trajectory(paper, "quintic", 2.0), [loop], "quintic")
    assert t.evaluation.duration == pytest.approx(1.621004, abs=2e-5)
    assert t.evaluation.feasible and t.monotone


def test_make_executable_learns_margins_on_a_mismatched_plant(realistic):
    """On ``realistic`` (heavier object, initial error, noise) the open-loop optimum exceeds
    the torque limit on the closed loop by ~16 %; the learned margins and the final stretch
    give a reference that is feasible, and 1 % faster is not."""
    loop = ClosedLoop(realistic)
    ex = make_executable(_lp_planner(realistic, loop), loop, kind="lp")
    assert max(ex.history[0]["peak_torque_ratio"]) > 1.1  # the nominal plan is not executable
    assert min(ex.history[-1]["torque_limits"]) < 30.0  # limits were shrunk
    T = ex.evaluation.duration
    assert ex.evaluation.feasible and T > ex.open_duration
    ro = simulate(realistic, ex.trajectory, closed_loop=loop)
    assert rollout_margins(ro).feasible
    faster = simulate(realistic, time_scaled(ex.trajectory, 0.99 * T), closed_loop=loop)
    assert not rollout_margins(faster).feasible
    assert ex.to_dict()["plans"] and ex.plants == 1


def test_limits_the_planner_refuses_are_moved_back_towards_the_last_that_planned(realistic):
    """A planner that finds no motion below 27 N m (as the free-path OCP does below a heavier
    plant's static torque): the learned shrink is halved back until it plans, and the answer
    is still the closed loop's (feasible, 1 % faster not)."""
    loop = ClosedLoop(realistic)
    lp = _lp_planner(realistic, loop)
    asked = []

    def planner(tm):
        asked.append(tm.copy())
        if np.any(tm < 27.0):
            raise InfeasibleError("no motion under these limits")
        return lp(tm)

    ex = make_executable(planner, loop, kind="lp")
    refused = [h for h in ex.history if h["duration"] is None]
    assert refused and all(min(h["torque_limits"]) < 27.0 for h in refused)
    k = next(i for i, a in enumerate(asked) if np.any(a < 27.0))  # the first refusal
    planned = asked[k - 1]  # the limits of the plan before it
    np.testing.assert_allclose(asked[k + 1], 0.5 * (asked[k] + planned), rtol=1e-12)
    assert ex.evaluation.feasible
    ro = simulate(realistic, ex.trajectory, closed_loop=loop)
    assert rollout_margins(ro).feasible
    faster = simulate(
        realistic, time_scaled(ex.trajectory, 0.99 * ex.evaluation.duration), closed_loop=loop
    )
    assert not rollout_margins(faster).feasible


def test_the_first_plan_failing_is_the_answer(paper):
    def planner(tm):
        raise InfeasibleError("gravity alone exceeds a limit")

    with pytest.raises(InfeasibleError, match="gravity"):
        make_executable(planner, ClosedLoop(paper), kind="lp")


@pytest.mark.medium
def test_several_plants_take_the_worst(paper):
    """Two plants (the model itself and a 30 % heavier object): the answer holds on both and
    is no faster than on the harder plant alone."""
    heavy = dataclasses.replace(
        paper, plant=dataclasses.replace(paper.plant, object_mass_scale=1.3)
    )
    loops = [ClosedLoop(paper), ClosedLoop(heavy)]
    base = task_trajectory(paper, "quintic", 2.0)
    both = tighten(base, loops, "quintic")
    alone = tighten(base, loops[1:], "quintic")
    assert both.evaluation.duration >= alone.evaluation.duration * (1 - 1e-5)
    for cl in loops:
        assert rollout_margins(simulate(cl.scenario, both.trajectory, closed_loop=cl)).feasible


def test_plants_must_share_the_task(paper):
    other = dataclasses.replace(paper, task=dataclasses.replace(paper.task, goal=(1.2, 1.8, 0.4)))
    with pytest.raises(DualArmError, match="another task"):
        as_closed_loops([ClosedLoop(paper), ClosedLoop(other)])
    with pytest.raises(DualArmError, match="no plant"):
        as_closed_loops([])


def test_tighten_reports_an_infeasible_reference(paper):
    weak = dataclasses.replace(paper, plant=dataclasses.replace(paper.plant, object_mass_scale=8.0))
    with pytest.raises(InfeasibleError, match="stretched"):
        tighten(task_trajectory(weak, "quintic", 2.0), [ClosedLoop(weak)], "quintic")
