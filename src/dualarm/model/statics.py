"""Can the robot hold the object still? The static torque against the torque limits.

At rest (ż = z̈ = 0) the minimum-norm inverse dynamics of eq. 2 and 4 is the arms' gravity
torque G(q) plus the object's weight shared by the arms, J_Bᵀ E⁺ g_z: what the controller
commands to hold the object still. Where it exceeds ``torque_max`` no motion can start (at
task.start) or end (at task.goal), whatever its duration; along the straight path, no motion
along it can pass (a rest-to-rest time law slows down to rest only at its ends, but as T_f
grows every time law tends to the static torque, so a straight-path motion whose static torque
exceeds a limit somewhere is infeasible for every T_f: DESIGN.md, the exact optimum's
τ = G̃(u) + D(u)/T²).

This uses the controller's model (the numpy model of the scenario); a heavier plant needs
more. Units: N m, m, rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualarm.errors import UnreachableError, distinct
from dualarm.model.system import DualArmSystem

PATH_SAMPLES = 201
"""Poses sampled along the straight path, ends included (the exact optimum's grid is finer;
this check is for the gross case of a robot too weak to carry its load)."""


@dataclass(frozen=True)
class StaticOverload:
    """The pose where holding the object still needs the most torque relative to its limit.

    arm, joint : 1-based; torque : the static torque [N m]; limit : its torque_max [N m];
    where : "task.start", "task.goal" or "s = 0.43 along the straight path"
    """

    arm: int
    joint: int
    torque: float
    limit: float
    where: str

    def describe(self) -> str:
        """One line, with enough digits that the torque never reads as equal to the limit."""
        torque, limit = distinct(abs(self.torque), self.limit, digits=4)
        return (
            f"the robot cannot hold the object still at {self.where}: arm {self.arm} joint "
            f"{self.joint} needs {torque} N m there (gravity and the object's weight shared "
            f"by E⁺, at rest), beyond its limit {limit} N m, so no duration is feasible: raise "
            "its torque_max or lighten the load"
        )


def static_torque(system: DualArmSystem, z: np.ndarray) -> np.ndarray:
    """(..., 6) the torque [N m] that holds the object still at poses z (..., 3)."""
    z = np.asarray(z, dtype=float)
    zero = np.zeros_like(z)
    tau = system.inverse_dynamics(z, zero, zero)
    assert isinstance(tau, np.ndarray)
    return tau


def static_overload(
    system: DualArmSystem,
    start: np.ndarray,
    goal: np.ndarray,
    *,
    straight_path: bool = True,
) -> StaticOverload | None:
    """The worst pose where the static torque reaches a torque limit, or None.

    The start and the goal are checked first (every motion holds the object there); with
    ``straight_path`` also PATH_SAMPLES poses of the straight path between them (a pose the
    arms cannot reach there is left to the reachability check).
    """
    tmax = np.asarray(system.limits.tau_max, dtype=float)
    ends = np.stack([np.asarray(start, dtype=float), np.asarray(goal, dtype=float)])
    names = ["task.start", "task.goal"]
    taus = static_torque(system, ends)
    ratio = np.abs(taus) / tmax
    if not np.any(ratio >= 1.0) and straight_path:
        s = np.linspace(0.0, 1.0, PATH_SAMPLES)
        path = ends[0] + s[:, None] * (ends[1] - ends[0])
        try:
            taus = static_torque(system, path)
        except UnreachableError:
            return None
        ratio = np.abs(taus) / tmax
        names = [f"s = {v:.3g} along the straight path" for v in s]
        names[0], names[-1] = "task.start", "task.goal"
    if not np.any(ratio >= 1.0):
        return None
    k, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    return StaticOverload(
        int(j // 3 + 1), int(j % 3 + 1), float(taus[k, j]), float(tmax[j]), names[int(k)]
    )
