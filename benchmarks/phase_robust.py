"""Phase 5: robust minimum time on ``uncertain`` (the quintic, N sampled plants) and its
validation on M fresh plants: wall times, rollouts, T_f, ε and the validation rate."""

from __future__ import annotations

import dataclasses
import time
from typing import Any

from config import Config

ROBUST_SAMPLES = 300  # the goal's N (full run)
ROBUST_VALIDATION = 1000  # the goal's M (full run)


def phase_robust(cfg: Config) -> dict[str, Any]:
    """The quintic's robust bisection on ``uncertain``, then its validation, each timed once
    (the search is ~20 batches of N rollouts: one call is a long enough sample)."""
    from dualarm.plan import optimize
    from dualarm.plan.montecarlo import monte_carlo
    from dualarm.scenario import load_scenario

    n, m = (5, 10) if cfg.quick else (ROBUST_SAMPLES, ROBUST_VALIDATION)
    sc = load_scenario("uncertain")
    sc = sc.replace(uncertainty=dataclasses.replace(sc.uncertainty, samples=n, validation=0))
    # warm-up: the same code path on 2 plants (the kernels are compiled by earlier phases)
    small = sc.replace(uncertainty=dataclasses.replace(sc.uncertainty, samples=2))
    optimize(small, "quintic", "bisect", robust=True, tol=1e-3)
    t = time.perf_counter()
    res = optimize(sc, "quintic", "bisect", robust=True)
    search_s = time.perf_counter() - t
    r = res.robust
    t = time.perf_counter()
    mc = monte_carlo(sc, res.reference, m)
    validation_s = time.perf_counter() - t
    v = mc.validation_dict(r.epsilon)
    return {
        "scenario": "uncertain",
        "kind": "quintic",
        "samples": n,
        "search_wall_s": search_s,
        "rollouts": r.rollouts,
        "candidates": r.candidates,
        "rounds": r.rounds,
        "evaluations": res.evaluations,  # rollouts: the nominal bisection's and the plants'
        "ms_per_rollout": search_s / res.evaluations * 1e3,
        "duration_s": res.duration,
        "nominal_duration_s": r.nominal_duration,
        "epsilon": r.epsilon,
        "confidence": r.confidence,
        "monotone": r.monotone,
        "validation": v,
        "validation_wall_s": validation_s,
    }
