"""Phase 2b: the kernels themselves. The lane kernel (blocks of LANES rollouts, lanes innermost)
against the scalar batch kernel (one rollout per thread at a time) on identical quintics, at
several batch sizes on 1 and on all threads, paired round-robin; and a calibration loop that
measures the machine's scalar floating-point rate, to read the kernels' rates against."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from config import Config
from timing import measure_interleaved, paired_ratio

FLOPS_PER_STEP = 6360
"""Floating-point operations of one RK4 step of one rollout (counted by hand, continuous control:
kinematics, reference, controller and plant at four stages, the joint angles and the checks)."""


def _calibration_kernel():
    from numba import njit

    @njit(cache=False)
    def chains(n):
        # eight independent chains, two shapes (no two alike, so the SLP vectoriser cannot pack
        # them): 16 scalar flops per iteration, no FMA (no fastmath)
        a0 = a1 = a2 = a3 = 1.0
        b0 = b1 = b2 = b3 = 0.5
        c, d = 0.999999, 1e-7
        for _ in range(n):
            a0 = a0 * c + d
            b0 = (b0 + d) * c
            a1 = a1 * c - d
            b1 = (b1 - d) * c
            a2 = d + a2 * c
            b2 = c * (b2 + d)
            a3 = a3 * c + 2.0 * d - d
            b3 = (b3 + 2.0 * d) * c
        return a0 + a1 + a2 + a3 + b0 + b1 + b2 + b3

    return chains


def scalar_flop_rate(repeats: int) -> dict[str, Any]:
    """GFLOP/s of the calibration loop (scalar adds and multiplies, best of ``repeats``)."""
    chains = _calibration_kernel()
    n = 20_000_000
    chains(1000)
    best = np.inf
    for _ in range(max(3, repeats)):
        t = time.perf_counter()
        chains(n)
        best = min(best, time.perf_counter() - t)
    flops = 17 * n  # 16 per iteration plus the extra add of chain a3
    return {"iterations": n, "best_s": best, "gflops": flops / best / 1e9}


def phase_kernel(cfg: Config) -> dict[str, Any]:
    """Lane kernel against the scalar batch kernel (``ClosedLoop.run(kernel=...)``,
    record off): wall per batch, µs per step per rollout, the paired speed-up."""
    import numba

    import dualarm
    from dualarm.sim import ClosedLoop
    from dualarm.sim.kernels import LANES
    from dualarm.trajectory import task_trajectory

    sc = dualarm.load_scenario("paper")
    loop = ClosedLoop(sc)
    threads = sorted({1, numba.config.NUMBA_NUM_THREADS})
    sizes = ((1, 0.25), (8, 0.25)) if cfg.quick else ((1, 2.0), (8, 2.0), (32, 2.0), (300, 2.0))
    if not cfg.quick:
        sizes += ((3000, 0.25),)
    rows = []
    for batch, horizon in sizes:
        tr = task_trajectory(sc, "quintic", 2.0)
        trajs = [tr] * batch
        steps = round(horizon / loop.dt)
        for n in threads:
            stats = measure_interleaved(
                [
                    (n, lambda t=trajs, h=horizon: loop.run(t, h, record=False, kernel="lanes")),
                    (n, lambda t=trajs, h=horizon: loop.run(t, h, record=False, kernel="scalar")),
                ],
                cfg.repeats,
                budget_s=cfg.cell_budget_s,
            )
            lanes, scalar = stats
            per = batch * steps
            rows.append(
                {
                    "batch": batch,
                    "horizon_s": horizon,
                    "steps": steps,
                    "threads": n,
                    "lanes_us_per_step": lanes["median_s"] / per * 1e6,
                    "scalar_us_per_step": scalar["median_s"] / per * 1e6,
                    "lanes_min_us_per_step": lanes["min_s"] / per * 1e6,
                    "scalar_min_us_per_step": scalar["min_s"] / per * 1e6,
                    "speedup": paired_ratio(scalar, lanes),
                    "lanes_gflops": FLOPS_PER_STEP * per / lanes["median_s"] / 1e9,
                    "scalar_gflops": FLOPS_PER_STEP * per / scalar["median_s"] / 1e9,
                    "lanes": lanes,
                    "scalar": scalar,
                }
            )
    return {
        "scenario": sc.name,
        "lanes": LANES,
        "flops_per_step": FLOPS_PER_STEP,
        "calibration": scalar_flop_rate(cfg.repeats),
        "rows": rows,
    }


def markdown_kernel(ke: dict[str, Any]) -> list[str]:
    """Section 2b of ``latest.md``: lane kernel against scalar kernel, then the calibration."""
    if "rows" not in ke:
        return []
    header = [
        "batch",
        "horizon [s]",
        "threads",
        "lanes µs / step / rollout",
        "scalar µs / step / rollout",
        "speed-up (paired)",
        "lanes GFLOP/s",
        "scalar GFLOP/s",
    ]
    body = [
        [
            r["batch"],
            f"{r['horizon_s']:g}",
            r["threads"],
            f"{r['lanes_us_per_step']:.3f} (min {r['lanes_min_us_per_step']:.3f})",
            f"{r['scalar_us_per_step']:.3f} (min {r['scalar_min_us_per_step']:.3f})",
            f"{r['speedup']:.2f}",
            f"{r['lanes_gflops']:.2f}",
            f"{r['scalar_gflops']:.2f}",
        ]
        for r in ke["rows"]
    ]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in body]
    cal = ke["calibration"]
    return [
        f"## 2b. Kernels: lanes ({ke['lanes']} rollouts per block) against the scalar batch "
        f"kernel, {ke['scenario']}, identical 2-s quintics, record=False",
        "",
        *lines,
        "",
        f"GFLOP/s count {ke['flops_per_step']} flops per RK4 step. Calibration: a loop of "
        f"independent scalar adds and multiplies runs at {cal['gflops']:.2f} GFLOP/s "
        f"(best of the repeats) on this machine.",
        "",
    ]
