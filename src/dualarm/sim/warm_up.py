"""Compile (or load from the disk cache) the kernels before timing anything."""

from __future__ import annotations

import time

from dualarm.scenario import Scenario
from dualarm.sim.simulate import ClosedLoop
from dualarm.trajectory.polynomial import task_trajectory


def warm_up(scenario: Scenario) -> float:
    """Compile (or load from the disk cache) every kernel the planner uses; returns seconds.

    Timings taken afterwards measure the work, not the compiler.
    """
    t0 = time.perf_counter()
    loop = ClosedLoop(scenario)
    tr = task_trajectory(scenario, "quintic", 10 * loop.dt)
    loop.run([tr], record=True)
    loop.run([tr, tr], record=False)
    loop.inverse_dynamics(*tr.evaluate(loop.times(tr.t0, tr.breaks[-1])))
    return time.perf_counter() - t0
