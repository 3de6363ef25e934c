"""The trade-off front (plan/tradeoff): a small honest version of DESIGN §14 on ``paper``.

Three durations on a short span, few closed-loop runs per point: every point feasible on the
closed loop, never worse than the stretched time-optimal motion, none dominated."""

from __future__ import annotations

import numpy as np
import pytest

from dualarm.errors import DualArmError
from dualarm.plan.tradeoff import tradeoff_front
from dualarm.plan.tradeoff.pareto import hypervolume, nondominated


@pytest.fixture(scope="module")
def jerk_front(paper):
    return tradeoff_front(paper, "spline", "jerk", span=(1.0, 1.2, 3), budget=20, plan_budget=150)


@pytest.mark.medium
def test_small_jerk_front_is_feasible_and_beats_the_stretch(jerk_front):
    f = jerk_front
    assert len(f.points) == 3
    assert f.points[0].duration == pytest.approx(f.t_star)
    assert f.points[-1].duration == pytest.approx(1.2 * f.t_star)
    for p in f.points:
        assert p.feasible and p.min_margin >= 0.0
        assert p.saving_vs_stretched >= 0.0
        assert p.value <= p.naive.jerk * (1 + 1e-12)
        assert p.value == pytest.approx(p.measures.jerk)
        assert not p.dominated
    # longer is smoother: the jerk falls along the front
    assert np.all(np.diff([p.value for p in f.points]) < 0)
    rows = f.rows()
    for c in ("duration", "objective", "value", "energy", "losses", "jerk", "feasible",
              "saving_vs_stretched", "method"):  # fmt: skip
        assert c in rows[0]
    assert f.rollouts == f.plan_rollouts + sum(p.rollouts for p in f.points)


def test_bad_inputs_are_refused_before_any_work(paper):
    with pytest.raises(DualArmError, match="objective"):
        tradeoff_front(paper, "spline", "speed")
    with pytest.raises(DualArmError, match="no trade-off front"):
        tradeoff_front(paper, "bogus", "energy")
    with pytest.raises(DualArmError, match="below T"):
        tradeoff_front(paper, "spline", "energy", span=(0.9, 1.2, 3))


def test_durations_below_t_star_are_refused(paper):
    with pytest.raises(DualArmError, match="below the kind's minimum"):
        tradeoff_front(paper, "quintic", "energy", durations=[0.5, 2.0], budget=0)


def test_dominance_and_hypervolume():
    F = np.array([[1.0, 5.0], [2.0, 3.0], [3.0, 4.0], [4.0, np.nan]])
    np.testing.assert_array_equal(nondominated(F), [True, True, False, False])
    # two points in the unit square of ideal (0, 0) and reference (4, 6)
    hv = hypervolume(F[:2], np.zeros(2), np.array([4.0, 6.0]))
    assert hv == pytest.approx((3 * 1 + 2 * 2) / 24)
    assert hypervolume(np.array([[5.0, 1.0]]), np.zeros(2), np.array([4.0, 6.0])) == 0.0


@pytest.mark.slow
def test_pareto_search_reports_both_hypervolumes(paper, jerk_front):
    from dualarm.plan.tradeoff.pareto_search import compare_with_pareto_search

    c = compare_with_pareto_search(paper, jerk_front, budget=40).extra["pareto_search"]
    assert c["rollouts"] <= 40 and c["budget"] == 40
    assert 0.0 <= c["hypervolume_epsilon"] <= 1.0 and 0.0 <= c["hypervolume_search"] <= 1.0
    assert len(c["search_at_durations"]) == len(jerk_front.points)


@pytest.mark.slow
def test_free_front_beats_the_stretched_motion(paper):
    """The free kind (fixed-T OCP, N = 20 to stay fast): two durations, each feasible on the
    closed loop, never worse than the stretched time-optimal free motion, and at 1.3 T* the
    OCP's answer wins (N = 40, 11 durations to 1.5 T*: energy 7-32 % below the stretch)."""
    from dualarm.plan.tradeoff.free_front import free_front
    from dualarm.sim import ClosedLoop

    f = free_front(paper, "energy", durations=None, span=(1.0, 1.3, 2), seed=0,
                   closed_loop=ClosedLoop(paper), intervals=20)  # fmt: skip
    assert f.kind == "free" and len(f.points) == 2
    for p in f.points:
        assert p.feasible and p.min_margin >= 0.0
        assert 0.0 <= p.saving_vs_stretched < 1.0
        assert p.value <= p.naive.energy
    assert f.points[1].method == "ocp" and f.points[1].saving_vs_stretched > 0.05
