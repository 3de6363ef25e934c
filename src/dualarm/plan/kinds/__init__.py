"""The trajectory kinds: the registry (:mod:`~dualarm.plan.kinds.registry`), each kind's planner
(cubic and quintic in :mod:`~dualarm.plan.kinds.cubic_quintic`, :mod:`~dualarm.plan.kinds.topp`,
:mod:`~dualarm.plan.kinds.spline`, :mod:`~dualarm.plan.kinds.free`), the closed-loop
verification of the open-loop kinds (:mod:`~dualarm.plan.kinds.verify`) and their robust
planner (:mod:`~dualarm.plan.kinds.robust_kinds`)."""
