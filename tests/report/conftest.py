"""Short rollouts shared by the report tests (module-independent, built once per session)."""

from __future__ import annotations

import pytest

import dualarm
from dualarm.sim.simulate import simulate
from dualarm.trajectory import task_trajectory


@pytest.fixture(scope="session")
def short_rollout(paper):
    """0.4 s quintic of the ``paper`` scenario (401 samples; torque limits are exceeded, which
    the figures must show, the simulation still completes)."""
    return simulate(paper, task_trajectory(paper, "quintic", 0.4))


@pytest.fixture(scope="session")
def realistic_rollout():
    """0.5 s quintic of ``realistic``: noise, saturation (applied torque differs), initial error."""
    sc = dualarm.load_scenario("realistic")
    return simulate(sc, task_trajectory(sc, "quintic", 0.5))
