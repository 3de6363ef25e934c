"""The open loop of a :class:`~dualarm.sim.simulate.ClosedLoop`'s controller model along sampled
references: the minimum-norm inverse dynamics (eq. 4, 8, compiled), the controller's planned
internal wrench (``load_distribution = "optimal"``, DESIGN §13; :mod:`dualarm.control.
distribution`) and the inverse dynamics with it. Units: m, rad, s, N, N m.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from dualarm.control.distribution import (
    GRASP_BACKOFF,
    internal_joint_torque,
    plan_internal_wrench,
)
from dualarm.errors import DualArmError, SimulationError
from dualarm.model.arm import SINGULAR_TOL
from dualarm.model.grasp import to_base_frame
from dualarm.sim import kernels
from dualarm.sim.packed_loop import PackedLoop
from dualarm.trajectory.trajectory import Trajectory


def min_norm_inverse_dynamics(
    loop: PackedLoop, z: np.ndarray, zd: np.ndarray, zdd: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, τ) (N, 6) of the controller model's minimum-norm inverse dynamics (eq. 4, 8)
    along (z, ż, z̈) (N, 3): the open loop, compiled. Joint angles are unwrapped by continuity
    from the start configuration.

    Raises UnreachableError where the path leaves an arm's workspace or is singular.
    """
    n = len(z)
    q = np.empty((n, 6))
    qd = np.empty((n, 6))
    tau = np.empty((n, 6))
    status = np.zeros(2, dtype=np.int64)
    z = np.ascontiguousarray(z, dtype=float)
    kernels.inverse_dynamics_path(
        loop.geo,
        loop.dyn_c,
        z,
        np.ascontiguousarray(zd, float),
        np.ascontiguousarray(zdd, float),
        loop.q_ref,
        SINGULAR_TOL,
        q,
        qd,
        tau,
        status,
    )
    if status[0] != 0:
        loop.model.raw_joint_angles(z[status[1]])  # raises the precise UnreachableError
        raise SimulationError(
            f"inverse dynamics failed at sample {status[1]}: {kernels.STATUS_TEXT[int(status[0])]}"
        )
    return q, qd, tau


def planned_inverse_dynamics(
    loop: PackedLoop, z: np.ndarray, zd: np.ndarray, zdd: np.ndarray, *, ideal: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, τ) (N, 6) along (z, ż, z̈) (N, 3) with the loop's load distribution: the
    minimum-norm inverse dynamics plus, with ``optimal``, J_Bᵀ F_int of the controller's
    planned internal wrench at these samples. ``ideal``: on the grasp limits themselves,
    without the controller's back-off (for bounds)."""
    q, qd, tau = min_norm_inverse_dynamics(loop, z, zd, zdd)
    if loop.distribution == "min_norm":
        return q, qd, tau
    backoff = 0.0 if ideal else GRASP_BACKOFF
    fint = plan_internal_wrench(loop.model, z, zd, zdd, q, tau, loop.grasp, backoff)
    return q, qd, tau + internal_joint_torque(loop.model, q, to_base_frame(fint, z[:, 2]))


def internal_wrench_table(
    loop: PackedLoop, trajectory: Trajectory, t_end: float | None = None
) -> np.ndarray:
    """(M, 6) the planned internal wrench (object frame) the controller adds along
    ``trajectory`` with ``load_distribution = "optimal"``, at t0 + k dt up to ``t_end``
    (default the trajectory's end): the distribution of :mod:`dualarm.control.distribution`
    on the reference's inverse dynamics. Zero rows where the reference leaves the workspace
    (the run reports that itself)."""
    tr = trajectory
    end = tr.breaks[-1] if t_end is None else float(t_end)
    n = int(np.ceil((end - tr.t0) / loop.dt - 1e-9)) + 1
    t = tr.t0 + loop.dt * np.arange(max(n, 2))
    z, zd, zdd = tr.evaluate(t)
    try:
        q, _, tau0 = min_norm_inverse_dynamics(loop, z, zd, zdd)
    except DualArmError:
        return np.zeros((len(t), 6))
    return plan_internal_wrench(loop.model, z, zd, zdd, q, tau0, loop.grasp)


def internal_tables(
    loop: PackedLoop, trajs: Sequence[Trajectory], ends: np.ndarray
) -> np.ndarray | None:
    """(B, M, 6) the internal wrench tables of a batch (padded with their last row), or None
    for the paper's distribution. A trajectory repeated in the batch is planned once."""
    if loop.distribution == "min_norm":
        return None
    tables: dict[tuple[int, float], np.ndarray] = {}
    rows = []
    for tr, e in zip(trajs, ends, strict=True):
        key = (id(tr), float(e))
        if key not in tables:
            tables[key] = internal_wrench_table(loop, tr, float(e))
        rows.append(tables[key])
    m = max(len(r) for r in rows)
    return np.stack([np.concatenate([r, np.repeat(r[-1:], m - len(r), 0)]) for r in rows])
