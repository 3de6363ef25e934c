"""Searches for the shortest feasible duration T_f of a polynomial reference: the problem
(:mod:`~dualarm.plan.search.duration_problem`, durations to margins), its closed-form open loop
(:mod:`~dualarm.plan.search.path_profile`), bisection and the exact optimum
(:mod:`~dualarm.plan.search.duration_search`), the GA (:mod:`~dualarm.plan.search.ga`) and the
checks made before a search (:mod:`~dualarm.plan.search.search_preflight`)."""
