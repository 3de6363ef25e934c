"""The ``topp`` kind: a smooth ṡ²(s) along the straight path by LP
(:mod:`~dualarm.plan.kinds.topp.phase_lp`), its margins learned from the closed loop
(:mod:`~dualarm.plan.kinds.topp.topp_kind`)."""
