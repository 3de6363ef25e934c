"""The free-path OCP at a fixed duration with a trade-off objective as its cost (ocp_fixed).

A small honest version on ``paper``: N = 20 intervals, two constraint points inside each
interval, T = 1.2 T* of the same NLP. For every objective the answer is feasible on the NLP's own rows (the fine re-check of the minimum-time
planner), keeps T, and costs less than the stretched time-optimal motion it starts from; the
cost is the measure of :mod:`dualarm.sim.measures` on the model's open loop (Simpson against a
fine trapezoid). Measured (N = 20, 1.2 T*): energy 57 -> 44 J (smoothed), losses 2.4 -> 1.9 s,
jerk down by an order of magnitude.
"""

from __future__ import annotations

import numpy as np
import pytest

from dualarm.plan.kinds.free.ocp import fine_check
from dualarm.plan.kinds.free.ocp_fixed import FixedDurationOCP
from dualarm.plan.kinds.free.ocp_problem import FreePathProblem
from dualarm.plan.path.toppra_bound import TORQUE_TOLERANCE
from dualarm.sim import ClosedLoop
from dualarm.trajectory.timelaw import time_scaled

N_TEST = 20


@pytest.fixture(scope="module")
def setup(paper):
    loop = ClosedLoop(paper)
    problem = FreePathProblem(loop, N_TEST, subpoints=2)
    first = problem.solve(loop.model.limits.tau_max)
    assert first.success
    return loop, problem, first.trajectory("free")


@pytest.mark.slow
@pytest.mark.parametrize("objective", ["energy", "losses", "jerk"])
def test_cost_falls_below_the_stretched_motion_and_stays_feasible(setup, objective):
    loop, problem, fastest = setup
    tmax = loop.model.limits.tau_max
    ocp = FixedDurationOCP(problem, objective)
    T = 1.2 * fastest.duration
    x0 = ocp.initial_guess(fastest, T)
    sol, c0 = ocp.solve(T, tmax, x0)
    assert sol.success, sol.status
    assert sol.duration == pytest.approx(T, rel=0, abs=1e-12)
    assert ocp.cost(sol.x) < 0.95 * c0
    chk = fine_check(loop, sol.trajectory("free"), 4001)
    # between the constraint points of a coarse grid the torque may overshoot a little
    assert np.max(chk["torque"] / tmax) <= 1.0 + 20 * TORQUE_TOLERANCE
    assert chk["velocity"] <= 1.0 + TORQUE_TOLERANCE
    assert chk["joint_margin"] >= 0.0


@pytest.mark.medium
def test_initial_guess_is_the_stretched_motion(setup):
    _, problem, fastest = setup
    ocp = FixedDurationOCP(problem, "losses")
    T = 1.3 * fastest.duration
    sol = problem.wrap(
        {"x": ocp.initial_guess(fastest, T), "lam_g": np.zeros(0), "lam_x": np.zeros(0)},
        {"success": True},
        0.0,
    )
    t = np.linspace(0.0, T, 57)
    np.testing.assert_allclose(
        sol.trajectory("free")(t), time_scaled(fastest, T)(t), rtol=0, atol=1e-10
    )


def test_losses_cost_is_the_measure_on_the_model(setup):
    loop, problem, fastest = setup
    ocp = FixedDurationOCP(problem, "losses")
    T = 1.1 * fastest.duration
    x0 = ocp.initial_guess(fastest, T)
    tr = time_scaled(fastest, T)
    t = np.linspace(0.0, T, 20001)
    _, _, tau = loop.inverse_dynamics(*tr.evaluate(t))
    ref = np.trapezoid(np.sum((tau / loop.model.limits.tau_max) ** 2, axis=1), t)
    assert ocp.cost(x0) == pytest.approx(ref, rel=1e-3)
