"""The limits the straight-path planners keep, one module per kind of limit, each building its
rows of the path LPs (eq. 19, DESIGN §13).

At each grid point of the path the LPs' variables are v = (u, x) (u = s̈, x = ṡ²) or, with
the internal wrench free (``distribution = "optimal"``), (u, x, λ). A limit that is linear in
them gives a :class:`~dualarm.plan.path.constraints.row_block.RowBlock` (rows G v <= h per point,
each normalised by its own scale): :mod:`~dualarm.plan.path.constraints.torque_limit` (lower_j <=
τ_j <= upper_j) and :mod:`~dualarm.plan.path.constraints.grasp_limit` (the contact wrenches inside
the ``[grasp]`` limits, rows from :mod:`dualarm.control.grasp_rows`). The joint speed limit is
a bound on x alone, :mod:`~dualarm.plan.path.constraints.velocity_limit`. The joint range is no row:
the straight path either stays inside it or is unreachable
(:meth:`~dualarm.model.system.DualArmSystem.check_joint_limits`, through
``path_coefficients(..., check_limits=True)``). ``_build_rows``
(:mod:`dualarm.plan.path.path_rows`) stacks the blocks, torque then grasp (docs/architecture.md,
*How to add a constraint*).
"""

from dualarm.plan.path.constraints.grasp_limit import GraspLimits, grasp_block, grasp_limits_of
from dualarm.plan.path.constraints.row_block import RowBlock
from dualarm.plan.path.constraints.torque_limit import limit_arrays, torque_block
from dualarm.plan.path.constraints.velocity_limit import X_CAP, velocity_x_max

__all__ = [
    "X_CAP",
    "GraspLimits",
    "RowBlock",
    "grasp_block",
    "grasp_limits_of",
    "limit_arrays",
    "torque_block",
    "velocity_x_max",
]
