"""The ``free`` kind: the free-path minimum-time optimal control (CasADi + IPOPT) and its
planner in the registry. :mod:`~dualarm.plan.kinds.free.free_kind` (the planner, made
executable on the closed loop), :mod:`~dualarm.plan.kinds.free.ocp` (the solve),
:mod:`~dualarm.plan.kinds.free.ocp_problem` (the NLP), :mod:`~dualarm.plan.kinds.free.ocp_model`
(the model as CasADi functions), :mod:`~dualarm.plan.kinds.free.ocp_layout` (the decision
vector's layout)."""
