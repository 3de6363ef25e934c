"""Checks of the task's straight path before any planning: whether the task is rest to rest,
whether it moves at all, and whether the path stays within reach and the joint limits.
"""

from __future__ import annotations

import numpy as np

from dualarm.errors import InfeasibleError, ScenarioError, UnreachableError
from dualarm.model.system import DualArmSystem
from dualarm.scenario import Scenario, as_array


def is_rest_to_rest(scenario: Scenario) -> bool:
    """True when the task starts and ends at rest (zero boundary velocities and accelerations)."""
    t = scenario.task
    return not any(
        np.any(as_array(v))
        for v in (t.start_velocity, t.goal_velocity, t.start_acceleration, t.goal_acceleration)
    )


PATH_CHECK_POINTS = 2001


def check_motion(scenario: Scenario) -> None:
    """ScenarioError when a rest-to-rest task's goal is its start: no motion to time, so no
    shortest duration either (every duration holds the object still)."""
    t = scenario.task
    if is_rest_to_rest(scenario) and np.array_equal(as_array(t.start), as_array(t.goal)):
        raise ScenarioError(
            scenario.source or scenario.name,
            "task.goal",
            f"equals task.start {list(t.start)}: there is no motion to plan (every duration "
            "holds the object still); move the goal",
        )


def check_path(scenario: Scenario, n: int = PATH_CHECK_POINTS) -> None:
    """Check the straight path from start to goal before any search.

    Raises
    ------
    ScenarioError : a rest-to-rest task whose goal is its start (nothing to plan; bad input)
    UnreachableError : the start or goal, or a pose midway, is out of an arm's reach or singular
        (bad input)
    InfeasibleError : the path itself leaves the joint limits, so no duration can be feasible
    """
    check_motion(scenario)
    system = DualArmSystem(scenario)
    z0, zf = as_array(scenario.task.start), as_array(scenario.task.goal)
    _ = system.start_configuration  # raises when the start is outside the joint limits
    path = z0 + np.linspace(0.0, 1.0, n)[:, None] * (zf - z0)
    check_path_limits(system, path, system.joint_angles(path))


def check_path_limits(system: DualArmSystem, path: np.ndarray, q: np.ndarray) -> None:
    """InfeasibleError when the joint angles q along the path leave the limits: a path that
    does so is infeasible whatever the duration."""
    try:
        system.check_joint_limits(path, q)
    except UnreachableError as exc:
        raise InfeasibleError(
            f"no duration can be feasible: the path from start to goal "
            f"leaves the joint limits ({exc})"
        ) from None
