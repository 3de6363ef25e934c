"""The task's straight path: its checks (:mod:`~dualarm.plan.path.path_checks`), its
coefficients and toppra's constraints (:mod:`~dualarm.plan.path.straight_path`) and the
time-optimal bound along it (:mod:`~dualarm.plan.path.toppra_bound`) and the path LPs with
the internal wrench free (:mod:`~dualarm.plan.path.distributed_path`)."""
