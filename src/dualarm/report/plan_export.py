"""The exported plan (``--export FILE.csv``): one header line of column names, then one row per
sample, SI units. Data in, file out: the rows are computed by the simulation layer
(:func:`dualarm.sim.robot_plan`); this module only names the columns and writes them.

Columns: ``t`` [s] (time since the start; the first row is 0, the last T_f); ``x, y`` [m],
``theta`` [rad] the object reference; ``dx, dy`` [m/s], ``dtheta`` [rad/s]; ``ddx, ddy``
[m/s²], ``ddtheta`` [rad/s²]; then for arm i and joint j (1-based, arm 1 joints 1-3 first)
``q_i_j`` [rad], ``dq_i_j`` [rad/s], ``ddq_i_j`` [rad/s²] the joint reference and ``tau_i_j``
[N m] the feed-forward torque (the controller model's inverse dynamics of the reference).
With ``load_distribution = "optimal"`` ``tau_i_j`` is the distributed feed-forward torque and
the columns ``fint_i_fx, fint_i_fy`` [N], ``fint_i_m`` [N m] follow: arm i's planned internal
wrench in the base frame (DESIGN §10, §13).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from dualarm.report.export import PathLike, write_csv_atomic

if TYPE_CHECKING:
    from pathlib import Path

    from dualarm.sim import RobotPlan

OBJECT_COLUMNS = ("t", "x", "y", "theta", "dx", "dy", "dtheta", "ddx", "ddy", "ddtheta")
"""The first ten columns: time and the object reference with its derivatives."""


def _joints(prefix: str) -> list[str]:
    return [f"{prefix}_{arm}_{joint}" for arm in (1, 2) for joint in (1, 2, 3)]


INTERNAL_COLUMNS = tuple(f"fint_{arm}_{c}" for arm in (1, 2) for c in ("fx", "fy", "m"))
"""The six internal wrench columns of a plan with the optimal load distribution."""


def plan_columns(internal: bool = False) -> list[str]:
    """The 34 column names, in order (40 with the internal wrench)."""
    cols = [*OBJECT_COLUMNS, *_joints("q"), *_joints("dq"), *_joints("ddq"), *_joints("tau")]
    return cols + list(INTERNAL_COLUMNS) if internal else cols


def plan_table(plan: RobotPlan) -> tuple[list[str], np.ndarray]:
    """(header, rows (N, 34 or 40)) of a plan."""
    cols = [plan.t, plan.z, plan.zd, plan.zdd, plan.q, plan.qd, plan.qdd, plan.tau]
    internal = plan.internal_wrench is not None
    if plan.internal_wrench is not None:
        cols.append(plan.internal_wrench)
    rows = np.column_stack(cols)
    return plan_columns(internal), rows + 0.0  # + 0.0: no "-0" in the file


def write_plan_csv(path: PathLike, plan: RobotPlan) -> Path:
    """Write ``plan`` as CSV (atomically; 12 significant digits)."""
    header, rows = plan_table(plan)
    return write_csv_atomic(path, header, rows, fmt="%.12g")
