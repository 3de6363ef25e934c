"""Robust planning by the scenario approach: sampled plants (:mod:`~dualarm.plan.robust.plants`),
the robust search and its certificate (:mod:`~dualarm.plan.robust.scenario_approach`), the Monte
Carlo validation (:mod:`~dualarm.plan.robust.montecarlo`). It knows no trajectory kind: the
kinds' robust planners (:mod:`dualarm.plan.kinds`) call it."""
