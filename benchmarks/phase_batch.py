"""Phase 2: batch throughput of ``ClosedLoop.run(record=False)``, all threads against one."""

from __future__ import annotations

from typing import Any

import numpy as np

from config import Config
from timing import measure_interleaved, paired_ratio


def interleave(a: np.ndarray) -> np.ndarray:
    """Shortest, longest, second shortest, ... (a shuffled-like order, deterministic)."""
    lo, hi = 0, len(a) - 1
    out = []
    while lo <= hi:
        out.append(a[lo])
        if lo != hi:
            out.append(a[hi])
        lo, hi = lo + 1, hi - 1
    return np.array(out)


def _time_batch(
    cfg: Config, loop: Any, trajs: list[Any], thread_set: list[int]
) -> list[dict[str, Any]]:
    """One batch at each thread count of ``thread_set``, round-robin."""
    return measure_interleaved(
        [(n, lambda: loop.run(trajs, record=False)) for n in thread_set],
        cfg.repeats,
        budget_s=cfg.cell_budget_s,
    )


def _identical_batches(
    cfg: Config, sc: Any, loop: Any, thread_set: list[int]
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """(rows, speed-ups): batches of B identical quintics for each size and horizon."""
    from dualarm.trajectory import task_trajectory

    dt = sc.simulation.dt
    rows, speedup = [], []
    for horizon in cfg.horizons:
        tr = task_trajectory(sc, "quintic", horizon)
        steps = round(horizon / dt)
        for b in cfg.batch_sizes:
            stats = _time_batch(cfg, loop, [tr] * b, thread_set)
            for m in stats:
                m.update(
                    batch=b,
                    horizon_s=horizon,
                    steps=steps,
                    rollouts_per_s=b / m["median_s"],
                    us_per_step=m["median_s"] / (b * steps) * 1e6,
                    cpu_us_per_step=m["cpu_median_s"] / (b * steps) * 1e6,
                )
                rows.append(m)
            speedup.append(
                {
                    "batch": b,
                    "horizon_s": horizon,
                    "threads": thread_set[0],
                    "parallel_speedup": paired_ratio(stats[-1], stats[0]),
                    "cores_busy": stats[0]["cores_busy"],
                }
            )
    return rows, speedup


def _spread_batches(cfg: Config, sc: Any, loop: Any, thread_set: list[int]) -> list[dict[str, Any]]:
    """A GA-like batch: durations spread over the bounds, in ascending or interleaved order."""
    from dualarm.trajectory import task_trajectory

    dt = sc.simulation.dt
    lo, hi = sc.optimizer.duration_bounds
    durations = np.linspace(lo, hi, cfg.spread_batch)
    spread = []
    for order, ds in (("ascending", durations), ("interleaved", interleave(durations))):
        trajs = [task_trajectory(sc, "quintic", float(d)) for d in ds]
        stats = _time_batch(cfg, loop, trajs, thread_set)
        spread.append(
            {
                "order": order,
                "batch": len(ds),
                "durations_s": [float(lo), float(hi)],
                "total_steps": int(sum(round(float(d) / dt) for d in ds)),
                "wall_s": {str(m["threads"]): m["median_s"] for m in stats},
                "parallel_speedup": paired_ratio(stats[-1], stats[0]),
                "cores_busy": stats[0]["cores_busy"],
            }
        )
    return spread


def phase_batch(cfg: Config) -> dict[str, Any]:
    """Batches of identical quintics (record=False, the optimizer's path) at all threads and 1,
    interleaved so that both thread counts see the same background load."""
    import numba

    from dualarm.scenario import load_scenario
    from dualarm.sim.simulate import ClosedLoop
    from dualarm.trajectory import task_trajectory

    sc = load_scenario("paper")
    loop = ClosedLoop(sc)
    loop.run([task_trajectory(sc, "quintic", 0.1)] * 2, record=False)
    thread_set = list(dict.fromkeys((numba.get_num_threads(), 1)))
    rows, speedup = _identical_batches(cfg, sc, loop, thread_set)
    return {
        "scenario": "paper",
        "trajectory": "quintic",
        "dt_s": sc.simulation.dt,
        "threads": thread_set,
        "rows": rows,
        "speedup": speedup,
        "spread": _spread_batches(cfg, sc, loop, thread_set),
    }
