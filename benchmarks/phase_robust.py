"""Phase 6: robust minimum time on ``uncertain`` (N sampled plants) and its validation on M fresh
plants, for the quintic (robust bisection) and the fastest kind, topp (a shape learned on the
hardest plants of an independent draw, stretched in time over the N): wall times, rollouts,
T_f, ε and the validation rate."""

from __future__ import annotations

import dataclasses
import time
from typing import Any

from config import Config

ROBUST_SAMPLES = 300  # the goal's N (full run)
ROBUST_VALIDATION = 1000  # the goal's M (full run)
FASTEST = "topp"
QUICK_OPTIONS = {"shaping": 1, "intervals": 40, "grid": 1001}  # the code path, in seconds


def kernel_baseline(sc: Any, reference: Any, count: int, stream: int) -> float:
    """Seconds of the bare kernel for one reference on ``count`` plants of ``stream``: one
    ``ClosedLoop.run(record=False)`` of the packed plants (their packing not timed), the
    baseline the robust calls are compared with in the same run."""
    from dualarm.plan.robust.plants import PlantSet

    pset = PlantSet(sc, count, stream=stream)
    loop, batch = pset.closed_loops[0], pset._batch()
    t = time.perf_counter()
    loop.run([reference], record=False, plants=batch)
    return time.perf_counter() - t


def robust_run(sc: Any, kind: str, m: int, options: dict[str, Any] | None = None) -> dict:
    """One robust plan of ``kind`` on ``sc`` (its validation switched off) timed once, then its
    validation on ``m`` fresh plants timed once."""
    from dualarm.plan import optimize
    from dualarm.plan.kinds.registry import get_kind
    from dualarm.plan.robust.montecarlo import monte_carlo
    from dualarm.uncertainty import TRAINING, VALIDATION

    method = "bisect" if get_kind(kind).polynomial else None
    t = time.perf_counter()
    res = optimize(sc, kind, method, robust=True, options=options)
    search_s = time.perf_counter() - t
    r = res.robust
    t = time.perf_counter()
    mc = monte_carlo(sc, res.reference, m)
    validation_s = time.perf_counter() - t
    kernel_n = kernel_baseline(sc, res.reference, r.samples, TRAINING)
    kernel_m = kernel_baseline(sc, res.reference, m, VALIDATION)
    return {
        "scenario": sc.name,
        "kind": kind,
        "method": res.method,
        "samples": r.samples,
        "search_wall_s": search_s,
        "rollouts": r.rollouts,
        "candidates": r.candidates,
        "rounds": r.rounds,
        "evaluations": res.evaluations,  # rollouts: nominal, shaping and training plants
        "ms_per_rollout": search_s / res.evaluations * 1e3,
        "duration_s": res.duration,
        "nominal_duration_s": r.nominal_duration,
        "epsilon": r.epsilon,
        "confidence": r.confidence,
        "monotone": r.monotone,
        "validation": mc.validation_dict(r.epsilon),
        "validation_wall_s": validation_s,
        # the same run's kernel: N (M) plants of the answer as one packed batch
        "kernel_s": kernel_n,
        "search_ratio_to_kernel": search_s / (res.evaluations * kernel_n / r.samples),
        "validation_kernel_s": kernel_m,
        "validation_ratio_to_kernel": validation_s / kernel_m,
    }


def phase_robust(cfg: Config) -> dict[str, Any]:
    """The quintic's robust bisection on ``uncertain`` and its validation (the search is ~20
    batches of N rollouts: one call is a long enough sample); then the same for topp, in
    ``fastest``."""
    from dualarm.plan import optimize
    from dualarm.scenario import load_scenario

    n, m = (5, 10) if cfg.quick else (ROBUST_SAMPLES, ROBUST_VALIDATION)
    sc = load_scenario("uncertain")
    sc = sc.replace(uncertainty=dataclasses.replace(sc.uncertainty, samples=n, validation=0))
    # warm-up: the same code path on 2 plants (the kernels are compiled by earlier phases)
    small = sc.replace(uncertainty=dataclasses.replace(sc.uncertainty, samples=2))
    optimize(small, "quintic", "bisect", robust=True, tol=1e-3)
    out = robust_run(sc, "quintic", m)
    out["fastest"] = robust_run(sc, FASTEST, m, QUICK_OPTIONS if cfg.quick else None)
    return out
