"""Compiled hot loop: the closed loop (controller eq. 5-12 driving the reduced closed-chain plant)
integrated by fixed-step RK4, one rollout or a batch in parallel, and the open-loop inverse
dynamics along a path.

The written-out twin of :mod:`dualarm.model` + :mod:`dualarm.control.hybrid`: the same equations
with the 3x3 algebra unrolled and no allocation inside the time loop, tested against the numpy
model integrated by scipy (:mod:`dualarm.sim.scipy_twin`). Modules by concept:

- :mod:`~.layout`: the packed arrays (named offsets, status codes, packing functions);
- :mod:`~.zref`: the reference z_d(t) (piecewise polynomial lookup);
- :mod:`~.arm_kinematics`: one arm's closed-chain kinematics (eq. 1), pure functions shared by
  the scalar and the lane kernel (as are the pure functions of the modules below);
- :mod:`~.kinematics`: closed-chain kinematics (eq. 1) and joint angles;
- :mod:`~.dynamics`: arm H, C, G products and the grasp solve (eq. 2-4, 8);
- :mod:`~.controller`: eq. 5-12 (and V of eq. 13);
- :mod:`~.plant`: forward dynamics, contact wrench, state estimate from measured joints;
- :mod:`~.rollout`: the time loop (RK4, limits of eq. 19, recording), one and batched;
- :mod:`~.recorded`: what a recorded batch carries besides the state (times, reference, contact
  frame), for the public results;
- :mod:`~.inverse`: open-loop inverse dynamics along a path;
- :mod:`~.stiffness`: the closed loop's fastest mode and the RK4 sub-steps it needs;
- :mod:`~.lanes` (with ``lanes_*``): the batch kernel, LANES rollouts at a time with the lanes
  innermost (structure of arrays), bit for bit the rollout loop's results.

The numba cache is keyed on a hash of all these sources (:mod:`~.cachedir`): an edit of any of
them recompiles. Units: m, rad, s, kg, N, N m.
"""

from __future__ import annotations

from dualarm.sim.kernels.cachedir import kernel_cache

with kernel_cache():
    from dualarm.sim.kernels.inverse import inverse_dynamics_path
    from dualarm.sim.kernels.lanes import rollout_lanes
    from dualarm.sim.kernels.lanes_rows import KMAX, LANES
    from dualarm.sim.kernels.layout import (
        DIVERGED,
        DIVERGENCE_SPEED,
        OK,
        SINGULAR,
        STATUS_TEXT,
        VIOLATION,
        WORKSPACE,
    )
    from dualarm.sim.kernels.recorded import recorded_extras
    from dualarm.sim.kernels.rollout import rollout_batch, rollout_one
    from dualarm.sim.kernels.stiffness import integration_substeps

__all__ = [
    "DIVERGED",
    "DIVERGENCE_SPEED",
    "KMAX",
    "LANES",
    "OK",
    "SINGULAR",
    "STATUS_TEXT",
    "VIOLATION",
    "WORKSPACE",
    "integration_substeps",
    "inverse_dynamics_path",
    "recorded_extras",
    "rollout_batch",
    "rollout_lanes",
    "rollout_one",
]
