"""Phase 5: the closed-loop-verified kinds (topp, spline, free) on every scenario: wall time,
T_f and its ratio to the straight-path bound (the goals of the fastest kinds)."""

from __future__ import annotations

import statistics
import time
from typing import Any

from config import Config, error_text

KINDS = ("topp", "spline", "free")
QUICK_SPLINE_BUDGET = 40  # candidates of the CMA-ES in a --quick run (the default is 3000)


def _row(cfg: Config, sc: Any, kind: str) -> dict[str, Any]:
    """One scenario and kind: a first call, then ``cfg.kind_repeats`` timed calls for topp; the
    long single runs of spline and free are timed by their first call (the kernel is compiled
    and toppra imported by the earlier phases)."""
    from dualarm.plan import optimize
    from dualarm.sim import ClosedLoop

    options = {"budget": QUICK_SPLINE_BUDGET} if (cfg.quick and kind == "spline") else None
    row: dict[str, Any] = {"scenario": sc.name, "kind": kind, "options": options}
    try:
        t = time.perf_counter()
        res = optimize(sc, kind, options=options, closed_loop=ClosedLoop(sc))
        row["first_call_s"] = time.perf_counter() - t
        walls = []
        for _ in range(cfg.kind_repeats if kind == "topp" else 0):
            t = time.perf_counter()
            res = optimize(sc, kind, options=options)  # builds its own ClosedLoop, timed
            walls.append(time.perf_counter() - t)
    except Exception as exc:  # an infeasible scenario or a planner that is missing: reported
        row["error"] = error_text(exc)
        return row
    d = res.details
    row.update(
        method=res.method,
        wall_s=statistics.median(walls) if walls else row["first_call_s"],
        n=len(walls),
        duration_s=res.duration,
        feasible=res.feasible,
        evaluations=res.evaluations,
        bound_s=d.get("bound_duration"),
        ratio_to_bound=d.get("ratio_to_bound"),
        free_path_bound_s=d.get("free_path_bound"),
        stretch=d.get("stretch"),
    )
    return row


def phase_kinds(cfg: Config) -> dict[str, Any]:
    """``optimize(trajectory=K)`` with each kind's default method (always the closed loop)."""
    from dualarm.scenario import load_scenario

    rows = []
    for name in cfg.scenarios:
        sc = load_scenario(name)
        for kind in KINDS:
            if cfg.quick and kind == "free":
                rows.append({"scenario": name, "kind": kind, "error": "skipped in --quick"})
                continue
            rows.append(_row(cfg, sc, kind))
    return {"rows": rows}
