"""What a robot controller loads: a reference motion sampled at a fixed rate, with the joint
reference of both arms and the feed-forward torque of the controller's model.

From any :class:`~dualarm.trajectory.polynomial.Trajectory` z_d(t): the object reference z, ż,
z̈; the joint reference q (inverse kinematics, unwrapped by continuity from the start
configuration), q̇ = A ż and q̈ = A z̈ + B ż (eq. 1); and τ, the minimum-norm inverse dynamics
of the reference on the controller's model (eq. 4, 8: the torque the controller of eq. 12
commands when the plant follows the reference exactly; with ``load_distribution = "optimal"``
plus J_Bᵀ F_int, the controller's planned internal wrench, which the plan also carries in the
base frame, interpolated from the controller's table as the controller does). Rows at
t0 + k / rate, the last one at
the reference's end; ``t`` counts from the start of the motion (the first row is t = 0).

Units: s, m, rad, m/s, rad/s, m/s², rad/s², N m, Hz.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dualarm.control.distribution import internal_joint_torque
from dualarm.errors import SimulationError
from dualarm.model.grasp import to_base_frame
from dualarm.sim.preflight import MAX_RECORD_BYTES

if TYPE_CHECKING:
    from dualarm.sim.simulate import ClosedLoop
    from dualarm.trajectory.trajectory import Trajectory

PLAN_FLOATS = 52
"""Floats per row of a plan at most: t, z, ż, z̈ (3 each), q, q̇, q̈, τ, F_int (6 each)."""


@dataclass(frozen=True, eq=False)
class RobotPlan:
    """A reference sampled for a robot controller (arrays with one row per sample).

    t (N,) time since the start [s]; z, zd, zdd (N, 3) object pose [m, m, rad], velocity and
    acceleration; q, qd, qdd (N, 6) joint reference [rad, rad/s, rad/s²], arm 1 joints 1-3
    then arm 2; tau (N, 6) feed-forward torque [N m]; rate [Hz].
    """

    t: np.ndarray
    z: np.ndarray
    zd: np.ndarray
    zdd: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    rate: float
    internal_wrench: np.ndarray | None = None
    """(N, 6) each arm's planned internal wrench (f_x, f_y, m) in the base frame [N, N, N m]
    with the optimal load distribution; None with the paper's E⁺."""

    def __len__(self) -> int:
        return len(self.t)


def plan_times(t0: float, t_end: float, rate: float) -> np.ndarray:
    """(N,) t0 + k / rate [s] up to ``t_end``, which is always the last sample."""
    n = int(np.floor((t_end - t0) * rate + 1e-9))
    t = t0 + np.arange(n + 1, dtype=float) / rate
    if t_end - t[-1] > 1e-9 / rate:
        t = np.append(t, t_end)
    t[-1] = t_end
    return t


def robot_plan(loop: ClosedLoop, trajectory: Trajectory, rate: float | None = None) -> RobotPlan:
    """The plan of ``trajectory`` on the model of ``loop`` at ``rate`` [Hz] (default 1/dt).

    Raises SimulationError (bad input) for a rate that is not a finite number > 0 or a plan
    too large to hold (:data:`dualarm.sim.preflight.MAX_RECORD_BYTES`); UnreachableError
    where the reference leaves an arm's workspace.
    """
    rate = 1.0 / loop.dt if rate is None else float(rate)
    if not (np.isfinite(rate) and rate > 0):
        raise SimulationError(f"the plan's rate must be a finite number > 0 Hz, got {rate}")
    t0, t_end = trajectory.t0, float(trajectory.breaks[-1])
    rows = int((t_end - t0) * rate) + 2
    if 8 * PLAN_FLOATS * rows > MAX_RECORD_BYTES:
        raise SimulationError(
            f"a plan of {t_end - t0:g} s at {rate:g} Hz has {rows:,} rows, more than "
            f"{MAX_RECORD_BYTES / 1024**3:g} GiB: lower the rate"
        )
    t = plan_times(t0, t_end, rate)
    z, zd, zdd = trajectory.evaluate(t)
    q, qd, tau = loop.inverse_dynamics(z, zd, zdd)
    A, B = loop.model.velocity_maps(z, zd, q)
    qdd = (A @ zdd[:, :, None] + B @ zd[:, :, None])[:, :, 0]
    fint = None
    if loop.distribution != "min_norm":
        table = loop.internal_wrench(trajectory)  # rows at t0 + k dt, object frame
        grid = t0 + loop.dt * np.arange(len(table))
        obj = np.column_stack([np.interp(t, grid, table[:, j]) for j in range(6)])
        fint = to_base_frame(obj, z[:, 2])
        tau = tau + internal_joint_torque(loop.model, q, fint)
    return RobotPlan(t - t0, z, zd, zdd, q, qd, qdd, tau, rate, fint)
