"""The free-path planner's checks of limits and of an answer, on the compiled torque map.

:func:`check_torque_max` validates the limits asked for, :func:`static_check` refuses limits that
cannot even hold the object at rest, :func:`fine_check` re-checks an answer on uniform samples
with the loop's load distribution (:func:`distributed_torque`). Units: s, rad, rad/s, N m.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.scenario import as_array
from dualarm.sim import ClosedLoop
from dualarm.trajectory.polynomial import Trajectory


def check_torque_max(closed_loop: ClosedLoop, torque_max: np.ndarray | None) -> np.ndarray:
    """(6,) torque limits [N m]: ``torque_max`` when given (validated), else the model's."""
    if torque_max is None:
        return closed_loop.model.limits.tau_max.copy()
    try:
        tm = np.asarray(torque_max, dtype=float)
    except (TypeError, ValueError):
        raise DualArmError(f"torque_max must be 6 numbers [N m], got {torque_max!r}") from None
    if tm.shape != (6,):
        raise DualArmError(f"torque_max must have shape (6,) [N m], got shape {tm.shape}")
    if not np.all(np.isfinite(tm)) or np.any(tm <= 0):
        raise DualArmError(f"torque_max must be finite and > 0 [N m], got {tm.tolist()}")
    return tm


def distributed_torque(
    closed_loop: ClosedLoop, z: np.ndarray, zd: np.ndarray, zdd: np.ndarray, tmax: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, τ) (n, 6) along (z, ż, z̈) (n, 3): the minimum-norm inverse dynamics (eq. 4, 8,
    compiled), plus with the optimal load distribution the internal-wrench torque M λ whose λ
    minimises max_j |τ_j| / tmax_j per sample (:func:`~dualarm.control.distribution.
    minimax_internal`, exact): the torque the OCP's rows bound, so its ratio to ``tmax`` is
    <= 1 wherever some λ keeps every joint inside ``tmax``."""
    q, qd, tau = closed_loop.inverse_dynamics(z, zd, zdd)
    if closed_loop.distribution == "min_norm":
        return q, qd, tau
    from dualarm.control.distribution import internal_torque_map, minimax_internal

    M = internal_torque_map(closed_loop.model, q, z[:, 2])
    lam, _ = minimax_internal(tau, M, tmax)
    return q, qd, tau + (M @ lam[:, :, None])[:, :, 0]


def static_check(closed_loop: ClosedLoop, tmax: np.ndarray) -> None:
    """InfeasibleError when holding the object at rest at the start or goal needs more than
    ``tmax`` [N m] at some joint (no motion can then meet the limits), with the loop's load
    distribution (:func:`distributed_torque`)."""
    sc = closed_loop.scenario
    z = np.stack([as_array(sc.task.start), as_array(sc.task.goal)])
    _, _, tau = distributed_torque(closed_loop, z, np.zeros((2, 3)), np.zeros((2, 3)), tmax)
    over = np.abs(tau) > tmax
    if np.any(over):
        k, j = (int(v) for v in np.argwhere(over)[0])
        arm, jj = divmod(j, 3)
        raise InfeasibleError(
            f"holding the object at the {('start', 'goal')[k]} needs |τ_{arm + 1}{jj + 1}| = "
            f"{abs(tau[k, j]):.4g} N m > torque_max {tmax[j]:.4g} N m"
        )


def fine_check(
    closed_loop: ClosedLoop,
    trajectory: Trajectory,
    points: int,
    torque_max: np.ndarray | None = None,
) -> dict[str, Any]:
    """Of ``trajectory`` on ``points`` uniform samples (the compiled open loop): "torque" the
    max |τ| per joint (6,) [N m], "velocity" max |q̇|/v_max, "joint_margin" the smallest
    distance to a joint limit [rad], "sin_elbow" the smallest |sin q_i2|. τ is that of the
    loop's load distribution, with the optimal one the best internal wrench against
    ``torque_max`` (default the model's limits) at each sample (:func:`distributed_torque`)."""
    lim = closed_loop.model.limits
    tmax = lim.tau_max if torque_max is None else np.asarray(torque_max, float)
    t = np.linspace(trajectory.t0, trajectory.breaks[-1], int(points))
    q, qd, tau = distributed_torque(closed_loop, *trajectory.evaluate(t), tmax)
    return {
        "torque": np.max(np.abs(tau), axis=0),
        "velocity": float(np.max(np.abs(qd) / lim.qd_max)),
        "joint_margin": float(np.min(np.minimum(q - lim.q_min, lim.q_max - q))),
        "sin_elbow": float(np.min(np.abs(np.sin(q[:, [1, 4]])))),
    }
