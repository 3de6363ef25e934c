"""Phase 3: ``optimize()`` for every scenario, kind and method: wall time, evaluations, T_f."""

from __future__ import annotations

import dataclasses
import statistics
import time
from typing import Any

from config import Config

METHODS = (("ga", "closed"), ("bisect", "closed"), ("exact", "open"))  # (method, loop)


def _small_ga(sc: Any) -> Any:
    """``sc`` with a 6 x 2 GA (the warm-up call, and every GA of a quick run)."""
    return sc.replace(
        optimizer=dataclasses.replace(
            sc.optimizer, population_size=6, max_generations=2, elite_count=1
        )
    )


def _timed_row(
    row: dict[str, Any], sc: Any, warm_sc: Any, kind: str, method: str, loop: str, repeats: int
) -> dict[str, Any]:
    """Fill ``row``: one untimed warm-up call on ``warm_sc``, then ``repeats`` timed calls."""
    from dualarm.errors import InfeasibleError
    from dualarm.plan import optimize
    from dualarm.sim.simulate import ClosedLoop

    try:
        # warm-up: the same code path (the GA with a small population)
        t = time.perf_counter()
        optimize(warm_sc, kind, method, loop)
        row["first_call_s"] = time.perf_counter() - t
        # untimed: a first-use cost of building this scenario's loop stays out of the timings
        # (each optimize() call builds its own ClosedLoop, and that is timed)
        ClosedLoop(sc)
        walls, own, results = [], [], []
        for _ in range(repeats):
            t = time.perf_counter()
            res = optimize(sc, kind, method, loop)
            walls.append(time.perf_counter() - t)
            own.append(res.wall_time)
            results.append(res)
    except InfeasibleError as exc:
        row.update(error=None, infeasible=str(exc))
        return row
    res = results[-1]
    wall = statistics.median(walls)
    row.update(
        wall_s=wall,
        wall_min_s=min(walls),
        wall_max_s=max(walls),
        wall_time_reported_s=statistics.median(own),
        n=len(walls),
        evaluations=res.evaluations,
        ms_per_evaluation=wall / res.evaluations * 1e3,
        duration_s=res.duration,
        durations_s=sorted({r.duration for r in results}),
        feasible=res.feasible,
    )
    return row


def phase_optimize(cfg: Config) -> dict[str, Any]:
    """``optimize`` for every scenario, kind and method: wall time, evaluations, T_f."""
    from dualarm.scenario import load_scenario

    repeats = {"ga": cfg.ga_repeats, "bisect": cfg.bisect_repeats, "exact": cfg.exact_repeats}
    rows = []
    for name in cfg.scenarios:
        sc = load_scenario(name)
        small = _small_ga(sc)
        if cfg.quick:
            sc = small
        o = sc.optimizer
        for kind in cfg.kinds:
            for method, loop in METHODS:
                row: dict[str, Any] = {
                    "scenario": name,
                    "kind": kind,
                    "method": method,
                    "loop": loop,
                    "ga": f"{o.population_size}x{o.max_generations}" if method == "ga" else None,
                }
                warm_sc = small if method == "ga" else sc
                rows.append(_timed_row(row, sc, warm_sc, kind, method, loop, repeats[method]))
    return {"rows": rows}
