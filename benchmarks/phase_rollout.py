"""Phase 1: one quintic on ``paper`` through the compiled kernel (and the scipy reference)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from config import Config
from phase_scipy_reference import reference_runs
from timing import measure_interleaved, paired_ratio

# (label, numba threads, callable, whether a per-step figure is meaningful)
Labelled = tuple[str, int, Callable[[], object], bool]


def _variants(loop: Any, sc: Any, tr: Any, t_end: float, threads: int) -> list[Labelled]:
    """The calls that are timed: one core first (in the report's order), then all threads."""
    from dualarm.sim.simulate import simulate

    one_step = tr.t0 + sc.simulation.dt
    variants: list[Labelled] = [
        ("ClosedLoop.run record=False", 1, lambda: loop.run([tr], t_end, record=False), True),
        ("ClosedLoop.run record=True", 1, lambda: loop.run([tr], t_end, record=True), True),
        ("simulate() (record + Rollout)", 1, lambda: simulate(sc, tr, t_end=t_end), True),
        (
            "ClosedLoop.run, one step (call overhead)",
            1,
            lambda: loop.run([tr], one_step, record=False),
            False,
        ),
    ]
    if threads > 1:
        variants += [
            (
                "ClosedLoop.run record=False",
                threads,
                lambda: loop.run([tr], t_end, record=False),
                True,
            ),
            (
                "ClosedLoop.run record=True",
                threads,
                lambda: loop.run([tr], t_end, record=True),
                True,
            ),
        ]
    return variants


def _kernel_rows(
    variants: list[Labelled], stats: list[dict[str, Any]], steps: int
) -> list[dict[str, Any]]:
    """The timings of each variant, labelled, with µs per simulated step where meaningful."""
    for (label, _, _, per_step), m in zip(variants, stats, strict=True):
        m.update(
            label=label,
            us_per_step=m["median_s"] / steps * 1e6 if per_step else None,
            cpu_us_per_step=m["cpu_median_s"] / steps * 1e6 if per_step else None,
        )
    return stats


def phase_rollout(cfg: Config) -> dict[str, Any]:
    """One 2-s quintic on ``paper`` through the compiled kernel, and the scipy reference."""
    import numba

    from dualarm.scenario import load_scenario
    from dualarm.sim.simulate import ClosedLoop
    from dualarm.trajectory import task_trajectory

    sc = load_scenario("paper")
    dt = sc.simulation.dt
    tr = task_trajectory(sc, "quintic", cfg.rollout_duration)
    t_end = tr.t0 + cfg.rollout_horizon
    steps = round(cfg.rollout_horizon / dt)
    t = time.perf_counter()
    loop = ClosedLoop(sc)
    construct_s = time.perf_counter() - t
    t = time.perf_counter()
    loop.run([tr], t_end, record=False)  # loads (or compiles) the kernel
    first_s = time.perf_counter() - t
    threads = numba.get_num_threads()
    variants = _variants(loop, sc, tr, t_end, threads)
    stats = measure_interleaved([(n, fn) for _, n, fn, _ in variants], cfg.single_repeats)
    k1, k1_rec, sim, overhead = stats[:4]
    out: dict[str, Any] = {
        "scenario": "paper",
        "trajectory": "quintic",
        "duration_s": cfg.rollout_duration,
        "horizon_s": cfg.rollout_horizon,
        "dt_s": dt,
        "steps": steps,
        "closed_loop_construct_s": construct_s,
        "first_call_s": first_s,
        "kernel": _kernel_rows(variants, stats, steps),
        "one_core_record_false_s": k1["median_s"],
        "one_core_record_false_cpu_s": k1["cpu_median_s"],
        "one_core_record_true_s": k1_rec["median_s"],
        "record_overhead_ratio": paired_ratio(k1_rec, k1),
        "simulate_s": sim["median_s"],
        "call_overhead_s": overhead["median_s"],
    }
    if threads > 1:
        out["all_threads_vs_one_core_ratio"] = paired_ratio(stats[4], k1)
    out["reference"] = reference_runs(
        cfg, sc, tr, t_end, k1["median_s"], k1_rec["median_s"], sim["median_s"]
    )
    return out
