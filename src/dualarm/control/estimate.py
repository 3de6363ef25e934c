"""The controller's estimate of the object state from measured joint angles and velocities
(used when the plant's sensors are noisy: the object pose is then not measured but computed by
forward kinematics of both arms). Units: m, rad, s.
"""

from __future__ import annotations

import numpy as np

from dualarm.model.system import DualArmSystem


def _wrap(a: float) -> float:
    """a wrapped into [-π, π)."""
    return a - 2.0 * np.pi * np.floor((a + np.pi) / (2.0 * np.pi))


def _turns(system: DualArmSystem) -> np.ndarray:
    """(2,) the 2π multiples between arm i's ``object_pose`` θ (a sum of unwrapped joint angles)
    and the object's θ, fixed by the start configuration (q may sum to θ + 2π there)."""
    q0 = system.start_configuration
    th0 = float(system.scenario.task.start[2])
    th = np.array([system.object_pose(q0, i)[2] for i in range(2)])
    return 2.0 * np.pi * np.round((th - th0) / (2.0 * np.pi))


def estimate_object_state(
    system: DualArmSystem, q: np.ndarray, qd: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Object state (z, ż) (3,), (3,) estimated from (measured) joint angles and velocities.

    Each arm's forward kinematics gives an object pose (:meth:`DualArmSystem.object_pose`) and,
    through its Jacobian, the end-effector twist v_i = J_i q̇_i = (v_x, v_y, ω); the object's
    velocity follows from the rigid grasp, ż = (v_x + ω r_y, v_y - ω r_x, ω) with r_i the contact
    offset R(θ_i) p_i. The two arms' estimates are averaged, arm 2's θ unwrapped next to arm 1's.
    θ is continuous like the joint angles it is summed from (never re-wrapped), less
    the whole turns the start configuration carries. With consistent measurements both arms
    agree and the estimate is exact.

    Parameters
    ----------
    q : (6,) joint angles [rad], unwrapped by continuity from the start configuration
    qd : (6,) joint velocities [rad/s]
    """
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    J = system.jacobians(q)  # (2, 3, 3)
    turns = _turns(system)
    poses: list[np.ndarray] = []
    rates: list[np.ndarray] = []
    for i in range(2):
        pose = system.object_pose(q, i)
        pose[2] -= turns[i]
        if i == 1:
            pose[2] = poses[0][2] + _wrap(pose[2] - poses[0][2])
        v = J[i] @ qd[3 * i : 3 * i + 3]
        r = system.grasp.offsets(pose)[i]
        rates.append(np.array([v[0] + v[2] * r[1], v[1] - v[2] * r[0], v[2]]))
        poses.append(pose)
    return 0.5 * (poses[0] + poses[1]), 0.5 * (rates[0] + rates[1])
