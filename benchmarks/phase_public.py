"""Phase 2c: every public path against the kernel it wraps, as ratios measured in the same run.

On ``paper``, one thread, paired round-robin: a batch of quintics (durations spread over 1-3 s)
through ``ClosedLoop.run(record=False)`` (the kernel, the baseline), ``run(record=True)``,
``simulate_batch`` with and without a prebuilt loop; one 2-s quintic through the same and
``simulate``; and the cost of building a ``ClosedLoop``. A ratio is the median over rounds of
that round's public call over its kernel call (:func:`timing.paired_ratio`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from config import Config
from timing import measure_interleaved, paired_ratio

Labelled = list[tuple[str, Callable[[], object]]]


def _ratios(
    variants: Labelled, repeats: int, steps: int, budget_s: float = float("inf")
) -> list[dict[str, Any]]:
    """Each variant timed on one thread, with its paired ratio to the first (the kernel)."""
    stats = measure_interleaved([(1, fn) for _, fn in variants], repeats, budget_s=budget_s)
    for (label, _), m in zip(variants, stats, strict=True):
        m.update(
            label=label,
            us_per_step=m["median_s"] / steps * 1e6,
            ratio_to_kernel=paired_ratio(m, stats[0]),
        )
    return stats


def phase_public(cfg: Config) -> dict[str, Any]:
    """The public batch and single-rollout calls against ``ClosedLoop.run(record=False)``."""
    from dualarm.scenario import load_scenario
    from dualarm.sim import ClosedLoop, simulate, simulate_batch
    from dualarm.trajectory import task_trajectory

    sc = load_scenario("paper")
    loop = ClosedLoop(sc)
    size = 8 if cfg.quick else 300
    durations = np.linspace(0.2, 0.4, size) if cfg.quick else np.linspace(1.0, 3.0, size)
    trajs = [task_trajectory(sc, "quintic", float(d)) for d in durations]
    batch_steps = sum(loop.n_samples(tr.t0, tr.breaks[-1]) for tr in trajs)
    batch = _ratios(
        [
            ("ClosedLoop.run record=False", lambda: loop.run(trajs, record=False)),
            ("ClosedLoop.run record=True", lambda: loop.run(trajs, record=True)),
            (
                "simulate_batch(closed_loop=loop)",
                lambda: simulate_batch(sc, trajs, closed_loop=loop),
            ),
            ("simulate_batch(scenario)", lambda: simulate_batch(sc, trajs)),
        ],
        cfg.repeats,
        batch_steps,
        cfg.cell_budget_s * 3,
    )
    tr = task_trajectory(sc, "quintic", cfg.rollout_horizon)
    one_steps = loop.n_samples(tr.t0, tr.breaks[-1])
    single = _ratios(
        [
            ("ClosedLoop.run record=False", lambda: loop.run([tr], record=False)),
            ("ClosedLoop.run record=True", lambda: loop.run([tr], record=True)),
            ("simulate(closed_loop=loop)", lambda: simulate(sc, tr, closed_loop=loop)),
            ("simulate(scenario)", lambda: simulate(sc, tr)),
            ("ClosedLoop(scenario) (build)", lambda: ClosedLoop(sc)),
        ],
        cfg.single_repeats,
        one_steps,
    )
    return {
        "scenario": "paper",
        "threads": 1,
        "batch": {"size": size, "durations_s": [float(durations[0]), float(durations[-1])]},
        "batch_rows": batch,
        "single_duration_s": cfg.rollout_horizon,
        "single_rows": single,
        "simulate_batch_ratio": batch[3]["ratio_to_kernel"],
        "simulate_s": single[3]["median_s"],
    }


def markdown_public(pu: dict[str, Any]) -> list[str]:
    """Section 2c of ``latest.md``: each public call, its time and its ratio to the kernel."""
    if "batch_rows" not in pu:
        return []
    header = ["call", "median [ms]", "min [ms]", "µs / step", "ratio to run(record=False)", "n"]
    lines = []
    for title, rows in (
        (
            f"batch of {pu['batch']['size']} quintics of {pu['batch']['durations_s'][0]:g}-"
            f"{pu['batch']['durations_s'][1]:g} s",
            pu["batch_rows"],
        ),
        (f"one {pu['single_duration_s']:g}-s quintic", pu["single_rows"]),
    ):
        lines += [f"{title} ({pu['scenario']}, one thread, paired round-robin):", ""]
        lines += ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
        for r in rows:
            cells = [
                r["label"],
                f"{r['median_s'] * 1e3:.3f}",
                f"{r['min_s'] * 1e3:.3f}",
                f"{r['us_per_step']:.3f}",
                f"{r['ratio_to_kernel']:.3f}",
                str(r["n"]),
            ]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return ["## 2c. Public paths against the kernel", "", *lines]
