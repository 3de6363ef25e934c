"""Planning along the straight path with the internal contact wrench free (load distribution).

The controller of the paper shares the object wrench by the minimum-norm rule F = E⁺ F_z
(eq. 4, 8; DESIGN.md §3). Any internal wrench F_int ∈ null(E) may be added: it changes no
motion of the rigid chain (E F_int = 0, and by Lemma 1, Aᵀ J_Bᵀ F_int = E F_int = 0) but adds
the joint torques J_Bᵀ F_int (eq. 2; DESIGN.md §13). Along the straight path z(s) = z0 +
s (zf - z0), s ∈ [0, 1], the torques, contact wrenches and limits are linear in (s̈, ṡ², λ)
at each grid point. This module is the import point of the parts:

- :mod:`~dualarm.plan.path.path_samples`: the path's samples, the internal wrench basis
  (λ = arm 1's internal wrench in the object frame) and the frames;
- :mod:`~dualarm.plan.path.path_rows`: :class:`GraspLimits` and the limits as linear rows,
  the block-separable LPs (scipy HiGHS);
- :mod:`~dualarm.plan.path.distributed_topp`: :func:`distributed_time_optimal` (TOPP-RA);
- :mod:`~dualarm.plan.path.distributed_polynomial`: :func:`distributed_polynomial_optimum`
  (the exact optimum of the paper's polynomial time laws, docs/architecture.md).

Units (SI throughout): s [1], t and T [s], x = ṡ² and u = s̈ [1/s²], τ [N m], q̇ [rad/s], forces
[N], moments [N m]; λ mixes N and N m as arm 1's wrench does.
"""

from __future__ import annotations

from dualarm.plan.path.distributed_polynomial import (
    DistributedPolynomialOptimum,
    distributed_polynomial_optimum,
)
from dualarm.plan.path.distributed_topp import (
    INTERVALS,
    DistributedProfile,
    distributed_time_optimal,
)
from dualarm.plan.path.path_rows import (
    BIND_TOL,
    BLOCK_CHUNK,
    DISTRIBUTIONS,
    GraspLimits,
    grasp_limits_of,
)
from dualarm.plan.path.path_samples import (
    X_CAP,
    PathSamples,
    internal_torque_map,
    internal_wrench_basis,
    object_to_base,
    sample_path,
)

__all__ = [
    "BIND_TOL",
    "BLOCK_CHUNK",
    "DISTRIBUTIONS",
    "INTERVALS",
    "X_CAP",
    "DistributedPolynomialOptimum",
    "DistributedProfile",
    "GraspLimits",
    "PathSamples",
    "distributed_polynomial_optimum",
    "distributed_time_optimal",
    "grasp_limits_of",
    "internal_torque_map",
    "internal_wrench_basis",
    "object_to_base",
    "sample_path",
]
