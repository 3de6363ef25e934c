"""Benchmark of the Dask sweep engine: 2 workers against 1, and the scheduling overhead.

Usage::

    python benchmarks/sweep_bench.py [--quick] [--out DIR] [--repeats N]

A 40-case sweep of the paper's task (object mass x torque limit, quintic, closed-loop
bisection to 1e-6 s) runs on a LocalCluster of 1 worker and on one of 2 workers (one thread
each), both started and warmed before any timing, alternately (1 2 1 2 ...) so that both see the
same background load. Per run:

- ``sweep_s``: first submission to last result (cluster start and warm-up excluded; they are
  reported apart as ``startup_s``);
- ``work_s``: the sum of the chunks' compute times inside the workers, and ``rows_s`` the sum
  of the rows' own wall times (one ``optimize`` call each);
- the speed-up of 2 workers over 1 is the median of the paired ratios of ``sweep_s``;
- the scheduling overhead is ``workers x sweep_s / rows_s - 1`` (on 1 worker: pure Dask,
  transfer and gathering cost; on 2 workers it also holds the imbalance of the last chunks);
- ``per_case_slowdown_on_2_workers``: ``rows_s`` on 2 workers over ``rows_s`` on 1, how much
  slower each case ran when two ran at once (1.0 on idle cores; more when other processes
  share them), and ``engine_efficiency_2_workers`` = speed-up x slowdown / 2, the share of
  what the cores allowed that the engine reached;
- ``work_cpu_s``: the CPU time of the tasks' threads, and ``cores_obtained`` = ``work_cpu_s /
  sweep_s``: how many cores the workers actually got (2 workers on 2 idle cores: about 2).

Writes ``DIR/sweep.json`` and ``DIR/sweep.md`` atomically. A separate script rather than a phase
of ``run.py``: its clusters take seconds to start, which ``run.py --quick`` (run by the test
suite) must not pay. The cores here are shared: see the load averages recorded with each run.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from dualarm.report.export import jsonable, write_text_atomic
from machine import machine_facts
from timing import load_average_1min

TARGET_SPEEDUP = 1.7
TARGET_OVERHEAD = 0.05


def bench_spec(quick: bool) -> Any:
    """The 40-case (quick: 8-case) closed-loop bisection sweep."""
    from dualarm.study.sweep.spec import parse_sweep_spec

    masses = [1.0, 2.5] if quick else [1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5]
    torques = [28.0, 30.0, 35.0, 40.0] if quick else [28.0, 30.0, 33.0, 36.0, 40.0]
    return parse_sweep_spec(
        {
            "scenario": "paper",
            "plan": {"trajectories": ["quintic"], "method": "bisect", "loop": "closed"},
            "axes": [
                {"key": "object.mass", "values": masses},
                {"key": "arms.torque_max", "values": torques},
            ],
        }
    )


def one_run(spec: Any, client: Any, workers: int) -> dict[str, Any]:
    """One timed sweep on a warm cluster."""
    from dualarm.study.sweep.run import sweep

    load = load_average_1min()
    res = sweep(spec, client)
    rows_s = sum(r["wall_time"] for r in res.rows)
    return {
        "workers": workers,
        "sweep_s": res.sweep_time,
        "work_s": res.work_time,
        "work_cpu_s": res.work_cpu_time,
        "cores_obtained": res.work_cpu_time / res.sweep_time,
        "rows_s": rows_s,
        "startup_s": res.startup_time,
        "chunk_size": res.chunk_size,
        "overhead": workers * res.sweep_time / rows_s - 1.0,
        "overhead_vs_chunks": workers * res.sweep_time / res.work_time - 1.0,
        "counts": res.counts,
        "durations": [r["duration"] for r in res.rows],
        "load_average_1min_before": load,
    }


def run(quick: bool, repeats: int) -> dict[str, Any]:
    """Both clusters started and warmed, then ``repeats`` rounds of (1 worker, 2 workers)."""
    from distributed import Client, LocalCluster

    from dualarm.sim import warm_up

    spec = bench_spec(quick)
    warm_up(spec.scenario)  # the parent fills numba's cache before any worker starts
    report: dict[str, Any] = {"machine": machine_facts(), "cases": spec.n_cases, "runs": []}
    clusters = {}
    t0 = time.perf_counter()
    for n in (1, 2):
        cluster = LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0"
        )
        clusters[n] = (cluster, Client(cluster))
    report["cluster_start_s"] = time.perf_counter() - t0
    try:
        for n, (_, client) in clusters.items():
            report[f"warm_run_{n}"] = one_run(spec, client, n)  # untimed: warms the workers
        for _ in range(repeats):
            for n, (_, client) in clusters.items():
                report["runs"].append(one_run(spec, client, n))
                print(f"[sweep-bench] {report['runs'][-1]['workers']} workers: "
                      f"{report['runs'][-1]['sweep_s']:.2f} s", file=sys.stderr)  # fmt: skip
    finally:
        for cluster, client in clusters.values():
            client.close()
            cluster.close()
    return summarise(report)


def summarise(report: dict[str, Any]) -> dict[str, Any]:
    """Paired speed-up, overheads, agreement of the answers; the targets judged."""
    one = [r for r in report["runs"] if r["workers"] == 1]
    two = [r for r in report["runs"] if r["workers"] == 2]
    ratios = [a["sweep_s"] / b["sweep_s"] for a, b in zip(one, two, strict=True)]
    speedup = statistics.median(ratios)
    over1 = statistics.median(r["overhead"] for r in one)
    over2 = statistics.median(r["overhead"] for r in two)
    same = all(r["durations"] == report["runs"][0]["durations"] for r in report["runs"])
    # cores shared with other processes: how much slower each case ran when two ran at once
    slowdown = statistics.median(b["rows_s"] / a["rows_s"] for a, b in zip(one, two, strict=True))
    cores1 = statistics.median(r["cores_obtained"] for r in one)
    cores2 = statistics.median(r["cores_obtained"] for r in two)
    cpu_ratio = statistics.median(
        b["work_cpu_s"] / a["work_cpu_s"] for a, b in zip(one, two, strict=True)
    )
    report["summary"] = {
        "cores_obtained_1_worker": cores1,
        "cores_obtained_2_workers": cores2,
        "cpu_2_vs_1": cpu_ratio,
        "speedup_2_vs_1": speedup,
        "speedup_rounds": ratios,
        "sweep_s_1_worker": statistics.median(r["sweep_s"] for r in one),
        "sweep_s_2_workers": statistics.median(r["sweep_s"] for r in two),
        "overhead_1_worker": over1,
        "overhead_2_workers": over2,
        "same_answers_on_1_and_2_workers": same,
        "per_case_slowdown_on_2_workers": slowdown,
        "engine_efficiency_2_workers": speedup * slowdown / 2.0,
    }
    report["targets"] = [
        {
            "target": f"2 workers vs 1 on a {report['cases']}-case closed-loop bisect sweep",
            "goal": f">= {TARGET_SPEEDUP}x",
            "measured": f"{speedup:.2f}x",
            "met": speedup >= TARGET_SPEEDUP,
        },
        {
            "target": "scheduling overhead (workers x sweep time / sum of row wall times - 1)",
            "goal": f"<= {TARGET_OVERHEAD:.0%}",
            "measured": f"{over1:.1%} on 1 worker, {over2:.1%} on 2 (imbalance included)",
            "met": over1 <= TARGET_OVERHEAD,
        },
    ]
    return report


def markdown(report: dict[str, Any]) -> str:
    """The report as markdown tables."""
    s = report["summary"]
    lines = [
        "# Sweep engine benchmark",
        "",
        f"{report['cases']} cases, cluster start {report['cluster_start_s']:.1f} s (both "
        f"clusters), CPUs {report['machine'].get('cpu_usable')}.",
        "",
        "| target | goal | measured | met |",
        "|---|---|---|---|",
    ]
    for t in report["targets"]:
        lines.append(f"| {t['target']} | {t['goal']} | {t['measured']} | {t['met']} |")
    lines += [
        "",
        "| workers | sweep [s] | sum of rows [s] | sum of chunks [s] | CPU of chunks [s] | cores obtained | overhead | load before |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in report["runs"]:
        load = r["load_average_1min_before"]
        lines.append(
            f"| {r['workers']} | {r['sweep_s']:.2f} | {r['rows_s']:.2f} | {r['work_s']:.2f} | "
            f"{r['work_cpu_s']:.2f} | {r['cores_obtained']:.2f} | "
            f"{r['overhead']:+.1%} | {load if load is None else f'{load:.2f}'} |"
        )
    lines += [
        "",
        f"Paired speed-up per round: {', '.join(f'{x:.2f}' for x in s['speedup_rounds'])}; "
        f"same answers on 1 and 2 workers: {s['same_answers_on_1_and_2_workers']}.",
        "",
        f"Each case ran {s['per_case_slowdown_on_2_workers']:.2f}x slower when two ran at once "
        "(the cores are shared with other processes; 1.0 on idle cores), so the cores allowed "
        f"at most {2 / s['per_case_slowdown_on_2_workers']:.2f}x; the engine reached "
        f"{s['engine_efficiency_2_workers']:.0%} of that. CPU time of the work on 2 workers over "
        f"1: {s['cpu_2_vs_1']:.2f} (1.0: no extra work in parallel); cores the workers obtained "
        f"(CPU / wall): {s['cores_obtained_1_worker']:.2f} with 1 worker, "
        f"{s['cores_obtained_2_workers']:.2f} with 2.",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="8 cases, one round")
    ap.add_argument("--out", default="benchmarks/results", help="output folder")
    ap.add_argument("--repeats", type=int, default=None, help="rounds (default 3, quick 1)")
    args = ap.parse_args(argv)
    repeats = args.repeats or (1 if args.quick else 3)
    report = run(args.quick, repeats)
    out = Path(args.out)
    write_text_atomic(out / "sweep.json", json.dumps(jsonable(report), indent=2) + "\n")
    write_text_atomic(out / "sweep.md", markdown(report) + "\n")
    print(markdown(report))
    return 0


if __name__ == "__main__":  # the workers are spawned processes: they import this file
    sys.exit(main())
