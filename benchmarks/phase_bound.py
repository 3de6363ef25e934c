"""Phase 4: the time-optimal bound (toppra) when :mod:`dualarm.plan.path.toppra_bound` exists."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from config import Config, error_text
from timing import measure


def _bound_row(cfg: Config, time_optimal_bound: Callable[[Any], Any], name: str) -> dict[str, Any]:
    """One scenario: the first call, then ``cfg.bound_repeats`` timed calls."""
    from dualarm.scenario import load_scenario

    sc = load_scenario(name)
    row: dict[str, Any] = {"scenario": name}
    try:
        t = time.perf_counter()
        b = time_optimal_bound(sc)
        row["first_call_s"] = time.perf_counter() - t
        m = measure(lambda: time_optimal_bound(sc), cfg.bound_repeats, warmup=0)
    except Exception as exc:  # a scenario the bound does not handle: reported, not fatal
        row["error"] = error_text(exc)
        return row
    row.update(
        wall_s=m["median_s"],
        n=m["n"],
        duration_s=b.duration,
        grid_points=getattr(b, "grid_points", None),
        max_torque_ratio=getattr(b, "max_torque_ratio", None),
        max_velocity_ratio=getattr(b, "max_velocity_ratio", None),
    )
    return row


def phase_bound(cfg: Config) -> dict[str, Any]:
    """``time_optimal_bound`` (toppra) when :mod:`dualarm.plan.path.toppra_bound` exists."""
    try:
        from dualarm.plan.path.toppra_bound import time_optimal_bound
    except ImportError as exc:
        return {"available": False, "note": f"bound unavailable ({error_text(exc)})", "rows": []}
    return {
        "available": True,
        "note": "",
        "rows": [_bound_row(cfg, time_optimal_bound, n) for n in cfg.scenarios],
    }
