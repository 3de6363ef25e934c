"""The smooth phase-plane LP (dualarm.plan.kinds.topp.phase_lp) against toppra and a fine re-check.

Measured on ``paper`` (2-core machine): LP at nominal limits 1.16311 s; toppra 1.16377 s at
1000 grid points, 1.16299 s at 4000 (the converged optimum lies just below). The reference
built from the LP's profile stays within 1 + 7e-6 of the torque limits on 20001 uniform
samples (the spline between the LP's grid points); the tolerances below are drawn from these.
"""

from __future__ import annotations

import numpy as np
import pytest

from dualarm import InfeasibleError
from dualarm.plan.kinds.topp.phase_lp import PathLP
from dualarm.plan.path.toppra_bound import time_optimal_bound
from dualarm.scenario import as_array
from dualarm.sim import ClosedLoop


@pytest.fixture(scope="module")
def lp(paper):
    return PathLP(ClosedLoop(paper))


def _fine_check(loop, tr, n=20001):
    t = np.linspace(tr.t0, tr.breaks[-1], n)
    _, qd, tau = loop.inverse_dynamics(*tr.evaluate(t))
    lim = loop.model.limits
    return float(np.max(np.abs(tau) / lim.tau_max)), float(np.max(np.abs(qd) / lim.qd_max))


def test_lp_profile_is_near_time_optimal_and_within_limits(paper, lp):
    loop = ClosedLoop(paper)
    tmax = loop.model.limits.tau_max
    prof = lp.solve(tmax, -tmax)
    tr = prof.reference(as_array(paper.task.start), as_array(paper.task.goal))
    assert tr.duration == pytest.approx(prof.duration, rel=1e-12)
    fine = time_optimal_bound(paper, grid_points=4000, closed_loop=loop).duration
    # no time law beats the time-optimal one (2e-4: the bound's own grid error at 4000
    # points); 40 knot intervals cost < 0.1 %
    assert fine * (1 - 2e-4) <= prof.duration <= fine * 1.001
    tau_ratio, vel_ratio = _fine_check(loop, tr)
    assert tau_ratio <= 1 + 1e-4 and vel_ratio < 1.0
    assert tau_ratio > 0.999  # it does ride the limit
    # rest to rest, continuous path acceleration
    _, zd, _ = tr.evaluate(np.array([0.0, tr.duration]))
    assert np.abs(zd).max() < 1e-12
    assert np.all(prof.sd[1:-1] > 0)


def test_tighter_limits_are_slower_and_infeasible_ones_raise(paper, lp):
    tmax = ClosedLoop(paper).model.limits.tau_max
    d = [lp.solve(f * tmax, -f * tmax).duration for f in (1.0, 0.95, 0.9)]
    assert d[0] < d[1] < d[2]
    with pytest.raises(InfeasibleError, match="smooth"):
        lp.solve(0.5 * tmax, -0.5 * tmax)  # gravity alone needs ~68 % of joint 1's limit


def test_bounds_along_s_are_honoured(paper, lp):
    """A bound that varies along s (a dip of the upper limit of arm 2 joint 1 in the middle)
    holds at every grid point."""
    loop = ClosedLoop(paper)
    tmax = loop.model.limits.tau_max
    up = np.tile(tmax, (len(lp.s), 1))
    up[(lp.s > 0.4) & (lp.s < 0.6), 3] = 25.0
    prof = lp.solve(up, -np.tile(tmax, (len(lp.s), 1)))
    tr = prof.reference(as_array(paper.task.start), as_array(paper.task.goal))
    t = np.concatenate([[0.0], np.cumsum(prof.segment_durations)])
    _, _, tau = loop.inverse_dynamics(*tr.evaluate(t))
    assert np.all(tau <= up + 1e-6)
