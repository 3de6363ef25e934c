"""The report as markdown: a header, then one section per phase (``latest.md``)."""

from __future__ import annotations

from typing import Any

from phase_kernel import markdown_kernel
from phase_public import markdown_public


def _table(header: list[str], rows: list[list[Any]]) -> list[str]:
    """A markdown table (None cells empty), followed by a blank line."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join("" if c is None else str(c) for c in r) + " |" for r in rows]
    return [*lines, ""]


def _f(v: Any, fmt: str) -> str:
    """``v`` formatted, or "n/a" for None."""
    return "n/a" if v is None else format(v, fmt)


def _header(report: dict[str, Any]) -> list[str]:
    """Title, machine line, how to read the numbers, and the errors if any."""
    m, c = report["machine"], report["config"]
    lines = [
        f"# dualarm benchmarks{' (quick)' if c['quick'] else ''}",
        "",
        f"{m['date']} · Python {m['python']} · numpy {m['numpy']} · numba {m['numba']} · "
        f"scipy {m['scipy']} · {m['cpu_count']} CPUs ({m['cpu_model']}), numba threads "
        f"{m['numba_threads']} · load average at start "
        f"{', '.join(f'{x:.2f}' for x in m['load_average'] or [])} · total {report['wall_s']:.1f} s",
        "",
        "Medians over repeats after a warm-up; the machine is noisy, so ratios measured in the "
        "same run matter more than absolute times.",
        "",
    ]
    if report["errors"]:
        lines += ["**Errors:** " + "; ".join(f"{k}: {v}" for k, v in report["errors"].items()), ""]
    return lines


def _kernel_row(k: dict[str, Any]) -> list[Any]:
    return [
        k["label"],
        k["threads"],
        _f(k["median_s"] * 1e3, ".3f"),
        _f(k["min_s"] * 1e3, ".3f"),
        _f(k["us_per_step"], ".2f"),
        _f(k["cpu_median_s"] * 1e3, ".3f"),
        _f(k["cores_busy"], ".2f"),
        k["n"],
    ]


def _rollout(ro: dict[str, Any]) -> list[str]:
    """Section 1: the kernel's single-rollout table, then the scipy reference."""
    if "kernel" not in ro:
        return []
    lines = [
        f"## 1. Single rollout: {ro['scenario']}, {ro['duration_s']:g}-s {ro['trajectory']}, "
        f"{ro['horizon_s']:g} s simulated ({ro['steps']} RK4 steps of {ro['dt_s'] * 1e3:g} ms)",
        "",
    ]
    lines += _table(
        ["what", "threads", "median [ms]", "min [ms]", "µs / step", "CPU [ms]", "cores busy", "n"],
        [_kernel_row(k) for k in ro["kernel"]],
    )
    extra = ""
    if "all_threads_vs_one_core_ratio" in ro:
        extra = (
            f"; a batch of 1 on {ro['kernel'][-1]['threads']} threads takes "
            f"{ro['all_threads_vs_one_core_ratio']:.2f}x the one-core time"
        )
    lines += [
        f"First call (kernel load/compile): {ro['first_call_s']:.2f} s; "
        f"record=True / record=False (one core, paired): {ro['record_overhead_ratio']:.3f}"
        f'{extra}. Rows are measured round-robin; "cores busy" = process CPU time / wall '
        "(idle OpenMP workers spinning count as busy).",
        "",
    ]
    return lines + _scipy_reference(ro["reference"])


def _scipy_reference(ref: dict[str, Any]) -> list[str]:
    """Section 1, second table: the scipy reference's wall time and the kernel's speed-ups."""
    if not ref["available"]:
        return [f"Reference: {ref['note']}.", ""]
    lines = _table(
        [
            "scipy reference (DOP853)",
            "wall [s]",
            "× vs run(record=False), 1 core",
            "× vs run(record=True), 1 core",
            "× vs simulate()",
            "max |Δz| vs kernel",
        ],
        [
            [
                f"rtol {r['rtol']:g}, atol {r['atol']:g}",
                _f(r["wall_s"], ".2f"),
                _f(r["speedup_vs_one_core_record_false"], ".0f"),
                _f(r["speedup_vs_one_core_record_true"], ".0f"),
                _f(r["speedup_vs_simulate"], ".0f"),
                _f(r["max_abs_z_diff"], ".2e"),
            ]
            for r in ref["runs"]
        ],
    )
    if ref["note"]:
        lines += [f"Reference: {ref['note']}.", ""]
    return lines


def _batch(ba: dict[str, Any]) -> list[str]:
    """Section 2: identical batches (all threads against one), then the GA-like batches."""
    if "rows" not in ba:
        return []
    threads = max(ba["threads"])
    by = {(r["threads"], r["batch"], r["horizon_s"]): r for r in ba["rows"]}
    body = []
    for s in ba["speedup"]:
        b, h = s["batch"], s["horizon_s"]
        many, one = by[(threads, b, h)], by[(1, b, h)]
        body.append(
            [
                b,
                f"{h:g}",
                many["steps"],
                _f(many["median_s"] * 1e3, ".2f"),
                _f(one["median_s"] * 1e3, ".2f"),
                _f(many["rollouts_per_s"], ".0f"),
                _f(many["us_per_step"], ".2f"),
                _f(one["us_per_step"], ".2f"),
                _f(s["parallel_speedup"], ".2f"),
                _f(s["cores_busy"], ".2f"),
            ]
        )
    header = [
        "batch",
        "horizon [s]",
        "steps",
        f"wall, {threads} threads [ms]",
        "wall, 1 thread [ms]",
        f"rollouts / s ({threads} thr.)",
        f"µs / step ({threads} thr.)",
        "µs / step (1 thr.)",
        "parallel speed-up (paired)",
        f"cores busy ({threads} thr.)",
    ]
    return [
        f"## 2. Batch throughput: {ba['scenario']}, identical {ba['trajectory']}s, "
        "record=False (the optimizer's path)",
        "",
        *_table(header, body),
        *_spread(ba["spread"]),
    ]


def _spread(spread: list[dict[str, Any]]) -> list[str]:
    """Section 2, second table: GA-like batches, durations spread in two orders."""
    return _table(
        [
            "GA-like batch (durations spread)",
            "batch",
            "steps",
            "wall by threads [ms]",
            "speed-up (paired)",
            "cores busy",
        ],
        [
            [
                f"{s['order']} {s['durations_s'][0]:g}-{s['durations_s'][1]:g} s",
                s["batch"],
                s["total_steps"],
                ", ".join(f"{k}: {v * 1e3:.1f}" for k, v in s["wall_s"].items()),
                _f(s["parallel_speedup"], ".2f"),
                _f(s["cores_busy"], ".2f"),
            ]
            for s in spread
        ],
    )


def _optimize_row(r: dict[str, Any]) -> list[Any]:
    if "wall_s" not in r:
        why = r.get("infeasible") or r.get("error") or "?"
        return [r["scenario"], r["kind"], r["method"], r["loop"], why, *[""] * 6]
    return [
        r["scenario"],
        r["kind"],
        r["method"] + (f" {r['ga']}" if r["ga"] else ""),
        r["loop"],
        _f(r["wall_s"], ".3f"),
        _f(r["wall_min_s"], ".3f"),
        r["n"],
        r["evaluations"],
        _f(r["ms_per_evaluation"], ".2f"),
        _f(r["duration_s"], ".6f"),
        _f(r["first_call_s"], ".3f"),
    ]


def _optimize(op: dict[str, Any]) -> list[str]:
    """Section 3: one row per scenario, kind and method."""
    if "rows" not in op:
        return []
    header = [
        "scenario",
        "kind",
        "method",
        "loop",
        "wall median [s]",
        "min [s]",
        "n",
        "evaluations",
        "ms / evaluation",
        "T_f [s]",
        "warm-up call [s]",
    ]
    return ["## 3. optimize()", "", *_table(header, [_optimize_row(r) for r in op["rows"]])]


def _bound_row(r: dict[str, Any]) -> list[Any]:
    if "wall_s" not in r:
        return [r["scenario"], r.get("error", ""), "", "", "", ""]
    return [
        r["scenario"],
        _f(r["wall_s"], ".3f"),
        _f(r["first_call_s"], ".3f"),
        _f(r["duration_s"], ".6f"),
        r["grid_points"],
        _f(r["max_torque_ratio"], ".5f"),
    ]


def _bound(bo: dict[str, Any]) -> list[str]:
    """Section 4: the time-optimal bound per scenario, or why it is unavailable."""
    if "rows" not in bo:
        return []
    lines = ["## 4. Time-optimal bound (toppra)", ""]
    if not bo["available"]:
        return [*lines, f"{bo['note']}.", ""]
    header = ["scenario", "wall [s]", "first call [s]", "T_f bound [s]", "grid", "max τ ratio"]
    return lines + _table(header, [_bound_row(r) for r in bo["rows"]])


def _kind_row(r: dict[str, Any]) -> list[Any]:
    if "wall_s" not in r:
        return [r["scenario"], r["kind"], r.get("error", ""), *[""] * 7]
    return [
        r["scenario"],
        r["kind"],
        r["method"],
        _f(r["wall_s"], ".3f"),
        r["n"],
        _f(r["first_call_s"], ".3f"),
        _f(r["duration_s"], ".6f"),
        _f(r["ratio_to_bound"], ".4f"),
        _f(r["free_path_bound_s"], ".5f"),
        r["evaluations"],
    ]


def _kinds(ki: dict[str, Any]) -> list[str]:
    """Section 5: the closed-loop-verified kinds per scenario."""
    if "rows" not in ki:
        return []
    header = [
        "scenario",
        "kind",
        "method",
        "wall [s]",
        "n",
        "first call [s]",
        "T_f closed loop [s]",
        "x straight-path bound",
        "free-path bound [s]",
        "rollouts",
    ]
    note = (
        "n = 0: the first call is the timing (spline and free run once; the kernel was "
        "compiled and toppra imported by the phases before)."
    )
    return [
        "## 5. Fastest kinds",
        "",
        *_table(header, [_kind_row(r) for r in ki["rows"]]),
        note,
        "",
    ]


def _robust_row(rb: dict[str, Any]) -> list[Any]:
    v = rb["validation"]
    return [
        rb["kind"],
        rb["samples"],
        _f(rb["search_wall_s"], ".2f"),
        rb["evaluations"],
        _f(rb["ms_per_rollout"], ".2f"),
        _f(rb["nominal_duration_s"], ".6f"),
        _f(rb["duration_s"], ".6f"),
        _f(rb["epsilon"], ".4f"),
        f"{v['violations']} / {v['samples']}",
        f"{v['rate']:.4f} [{v['interval'][0]:.4f}, {v['interval'][1]:.4f}]",
        _f(rb["validation_wall_s"], ".2f"),
        _f(rb.get("search_ratio_to_kernel"), ".2f"),
        _f(rb.get("validation_ratio_to_kernel"), ".2f"),
    ]


def _robust(rb: dict[str, Any]) -> list[str]:
    """Section 6: the robust plans on uncertain (quintic, then the fastest kind) and their
    validation."""
    if "search_wall_s" not in rb:
        return []
    header = [
        "kind",
        "N",
        "search wall [s]",
        "rollouts",
        "ms / rollout",
        "nominal T_f [s]",
        "robust T_f [s]",
        "ε",
        "validation k / M",
        "rate [interval]",
        "validation wall [s]",
        "search / kernel",
        "validation / kernel",
    ]
    rows = [_robust_row(rb)]
    if "search_wall_s" in rb.get("fastest", {}):
        rows.append(_robust_row(rb["fastest"]))
    return ["## 6. Robust minimum time (uncertain)", "", *_table(header, rows)]


def _memory(report: dict[str, Any]) -> list[str]:
    """Section 7: peak RSS and load average after each phase, and for the whole run."""
    me = report["memory"]
    rows = [
        [
            k,
            _f(v["wall_s"], ".1f"),
            _f(v["peak_rss_mib"], ".0f"),
            _f(v["growth_mib"], ".0f"),
            _f(v["load_average_1min_after"], ".2f"),
        ]
        for k, v in me["phases"].items()
    ]
    rows.append(["whole run", _f(report["wall_s"], ".1f"), _f(me["peak_rss_mib"], ".0f"), "", ""])
    header = ["phase", "wall [s]", "peak RSS after [MiB]", "peak grew by [MiB]", "load avg after"]
    return ["## 7. Memory (peak RSS, ru_maxrss)", "", *_table(header, rows)]


def _targets(report: dict[str, Any]) -> list[str]:
    """Section 8: each target, its goal, what this run measured and whether it is met."""
    lines = ["## 8. Targets", ""]
    if report["config"]["quick"]:
        lines += ["Quick run: sizes differ from the targets' definitions; not judged.", ""]
    met = {True: "yes", False: "**no**"}
    rows = [
        [t["target"], t["goal"], t["measured"], met.get(t["met"], "–")] for t in report["targets"]
    ]
    return lines + _table(["target", "goal", "measured", "met"], rows)


def markdown(report: dict[str, Any]) -> str:
    """The whole report as markdown (without the final newline)."""
    lines = [
        *_header(report),
        *_rollout(report["rollout"]),
        *_batch(report["batch"]),
        *markdown_kernel(report.get("kernel", {})),
        *markdown_public(report.get("public", {})),
        *_optimize(report["optimize"]),
        *_bound(report["bound"]),
        *_kinds(report.get("kinds", {})),
        *_robust(report.get("robust", {})),
        *_memory(report),
        *_targets(report),
    ]
    return "\n".join(lines)
