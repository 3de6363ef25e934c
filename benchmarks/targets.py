"""The team's targets, judged against a full run (a quick run measures other sizes)."""

from __future__ import annotations

from typing import Any

from config import Config

TARGET_ROLLOUT_MS = 5.0  # 2-s quintic, dt = 1 ms, one core, warm, record=False
TARGET_REFERENCE_SPEEDUP = 300.0  # vs simulate_reference in the same run
TARGET_PARALLEL_FRACTION = 0.75  # batch of 30 "uses both cores": speed-up >= 0.75 x threads
TARGET_GA_S = 1.0  # the paper's GA (30 x 20, 530 individuals)
TARGET_PUBLIC_BATCH_RATIO = 1.25  # simulate_batch over ClosedLoop.run(record=False), same batch
TARGET_SIMULATE_MS = 4.0  # one simulate() of a 2-s quintic, no loop passed, one core
TARGET_BISECT_S = 0.3
TARGET_EXACT_S = 0.05
TARGET_ROBUST_S = 4.0  # N = 300 robust bisection of the quintic on uncertain
TARGET_VALIDATION_S = 3.0  # its validation on M = 1000 fresh plants
TARGET_ROBUST_GAIN = 0.20  # the robust fastest kind at least 20 % below the robust quintic
TARGET_KIND_S = {"topp": 3.0, "spline": 60.0, "free": 20.0}  # wall time of one optimize()
TARGET_RATIO = {"paper": 1.02, "realistic": 1.15}  # topp or spline vs the straight-path bound

PLANNER_TARGETS = (("ga", TARGET_GA_S), ("bisect", TARGET_BISECT_S), ("exact", TARGET_EXACT_S))
PLANNER_LABELS = {"ga": "GA (30x20, closed loop)", "bisect": "bisection (closed loop)"}


def _target(what: str, goal: str, measured: str, met: bool | None) -> dict[str, Any]:
    """One row of the report's ``targets`` (``met`` None: not judged)."""
    return {"target": what, "goal": goal, "measured": measured, "met": met}


def _rollout_targets(ro: dict[str, Any], cfg: Config) -> list[dict[str, Any]]:
    """The one-core rollout time, and the speed-up over the scipy reference."""
    if "one_core_record_false_s" not in ro:
        return []
    ms = ro["one_core_record_false_s"] * 1e3
    out = [
        _target(
            f"{ro['horizon_s']:g}-s quintic rollout, dt = 1 ms, one core, warm, record=False",
            f"<= {TARGET_ROLLOUT_MS:g} ms (2-s horizon)",
            f"{ms:.2f} ms",
            ms <= TARGET_ROLLOUT_MS if not cfg.quick else None,
        )
    ]
    runs = ro.get("reference", {}).get("runs", [])
    if not runs:
        out.append(
            _target(
                "speed-up over simulate_reference", f">= {TARGET_REFERENCE_SPEEDUP:g}x", "n/a", None
            )
        )
        return out
    worst = min(runs, key=lambda r: r["speedup_vs_one_core_record_true"])
    out.append(
        _target(
            "speed-up over simulate_reference (same run, kernel record=True, one core)",
            f">= {TARGET_REFERENCE_SPEEDUP:g}x",
            ", ".join(
                f"{r['speedup_vs_one_core_record_true']:.0f}x (rtol {r['rtol']:g})" for r in runs
            ),
            worst["speedup_vs_one_core_record_true"] >= TARGET_REFERENCE_SPEEDUP,
        )
    )
    return out


def _batch_targets(ba: dict[str, Any]) -> list[dict[str, Any]]:
    """A batch of 30 uses every core: its paired parallel speed-up, the worst horizon."""
    threads = max(ba.get("threads", [1]))
    b30 = [s for s in ba.get("speedup", []) if s["batch"] == 30]
    if not b30:
        return []
    worst = min(s["parallel_speedup"] for s in b30)
    goal = TARGET_PARALLEL_FRACTION * threads
    return [
        _target(
            f"a batch of 30 uses all {threads} cores (parallel speed-up, horizons 1-4 s)",
            f">= {goal:.2g}x",
            ", ".join(f"{s['parallel_speedup']:.2f}x ({s['horizon_s']:g} s)" for s in b30),
            worst >= goal if threads > 1 else None,
        )
    ]


def _public_targets(pu: dict[str, Any], cfg: Config) -> list[dict[str, Any]]:
    """The public batch call against the kernel on the same batch, and one simulate()."""
    if "simulate_batch_ratio" not in pu:
        return []
    ratio, ms = pu["simulate_batch_ratio"], pu["simulate_s"] * 1e3
    return [
        _target(
            f"simulate_batch of {pu['batch']['size']} quintics against ClosedLoop.run"
            "(record=False), one thread, same run",
            f"<= {TARGET_PUBLIC_BATCH_RATIO:g}x",
            f"{ratio:.3f}x",
            ratio <= TARGET_PUBLIC_BATCH_RATIO if not cfg.quick else None,
        ),
        _target(
            f"simulate() of a {pu['single_duration_s']:g}-s quintic, no loop passed, one thread",
            f"<= {TARGET_SIMULATE_MS:g} ms",
            f"{ms:.2f} ms ({pu['single_rows'][3]['ratio_to_kernel']:.3f}x run(record=False))",
            ms <= TARGET_SIMULATE_MS if not cfg.quick else None,
        ),
    ]


def _planner_targets(op: dict[str, Any], cfg: Config) -> list[dict[str, Any]]:
    """Each method's wall time, judged on the worst scenario / kind case."""
    rows = [r for r in op.get("rows", []) if "wall_s" in r]
    out = []
    for method, goal in PLANNER_TARGETS:
        mine = [r for r in rows if r["method"] == method]
        if not mine:
            continue
        worst = max(mine, key=lambda r: r["wall_s"])
        paper_q = next(
            (r for r in mine if r["scenario"] == "paper" and r["kind"] == "quintic"), None
        )
        measured = f"worst {worst['wall_s']:.3g} s ({worst['scenario']} {worst['kind']})"
        if paper_q is not None:
            measured += f"; paper quintic {paper_q['wall_s']:.3g} s"
        out.append(
            _target(
                PLANNER_LABELS.get(method, "exact (open loop)"),
                f"<= {goal:g} s",
                measured,
                worst["wall_s"] <= goal if not cfg.quick else None,
            )
        )
    return out


def _ratio(rb: dict[str, Any], key: str) -> str:
    return f"{rb[key]:.2f}x" if key in rb else "n/a x"


def _robust_targets(rb: dict[str, Any], cfg: Config) -> list[dict[str, Any]]:
    """The robust bisection's wall time, each validation against its certified ε, and the
    robust fastest kind against the robust quintic."""
    if "search_wall_s" not in rb:
        return []
    out = [
        _target(
            f"robust bisection, quintic on uncertain, N = {rb['samples']} plants",
            f"<= {TARGET_ROBUST_S:g} s (N = 300)",
            f"{rb['search_wall_s']:.1f} s ({rb['evaluations']} rollouts; "
            f"{_ratio(rb, 'search_ratio_to_kernel')} its rollouts' kernel time, same run)",
            rb["search_wall_s"] <= TARGET_ROBUST_S if not cfg.quick else None,
        ),
        _target(
            f"validation of the robust quintic on M = {rb['validation']['samples']} fresh plants",
            f"<= {TARGET_VALIDATION_S:g} s (M = 1000)",
            f"{rb['validation_wall_s']:.2f} s "
            f"({_ratio(rb, 'validation_ratio_to_kernel')} the kernel's one batch, same run)",
            rb["validation_wall_s"] <= TARGET_VALIDATION_S if not cfg.quick else None,
        ),
    ]
    runs = [rb, *([rb["fastest"]] if "search_wall_s" in rb.get("fastest", {}) else [])]
    for r in runs:
        v = r["validation"]
        lo, hi = v["interval"]
        out.append(
            _target(
                f"{r['kind']}: validation on {v['samples']} fresh plants consistent with "
                f"ε = {r['epsilon']:.4f}",
                "Clopper-Pearson lower end <= ε",
                f"{v['violations']} violations, rate {v['rate']:.4f} [{lo:.4f}, {hi:.4f}]",
                v["consistent_with_epsilon"] if not cfg.quick else None,
            )
        )
    if len(runs) == 2:
        gain = 1.0 - runs[1]["duration_s"] / rb["duration_s"]
        out.append(
            _target(
                f"robust {runs[1]['kind']} against the robust quintic on uncertain",
                f">= {100 * TARGET_ROBUST_GAIN:g} % shorter",
                f"{runs[1]['duration_s']:.4f} s vs {rb['duration_s']:.4f} s: "
                f"{100 * gain:.1f} % shorter ({runs[1]['search_wall_s']:.1f} s)",
                gain >= TARGET_ROBUST_GAIN if not cfg.quick else None,
            )
        )
    return out


def _kind_targets(ki: dict[str, Any], cfg: Config) -> list[dict[str, Any]]:
    """Each fast kind's wall time (worst scenario), and the goal of topp or spline against the
    straight-path bound per scenario (the better of the two counts)."""
    rows = [r for r in ki.get("rows", []) if "wall_s" in r]
    out = []
    for kind, goal in TARGET_KIND_S.items():
        mine = [r for r in rows if r["kind"] == kind]
        if not mine:
            continue
        worst = max(mine, key=lambda r: r["wall_s"])
        out.append(
            _target(
                f"optimize -t {kind} (closed-loop verified), wall time",
                f"<= {goal:g} s",
                ", ".join(f"{r['wall_s']:.3g} s ({r['scenario']})" for r in mine),
                worst["wall_s"] <= goal if not cfg.quick else None,
            )
        )
    for name, goal in TARGET_RATIO.items():
        mine = [r for r in rows if r["scenario"] == name and r["kind"] in ("topp", "spline")]
        if not mine:
            continue
        best = min(mine, key=lambda r: r["ratio_to_bound"])
        out.append(
            _target(
                f"{name}: topp or spline, T_f / straight-path bound (closed loop)",
                f"<= {goal:g}",
                ", ".join(f"{r['kind']} {r['ratio_to_bound']:.4f}" for r in mine),
                best["ratio_to_bound"] <= goal and best["feasible"] if not cfg.quick else None,
            )
        )
    return out


def targets(report: dict[str, Any], cfg: Config) -> list[dict[str, Any]]:
    """The team's targets against this run (only meaningful for the full run)."""
    return [
        *_rollout_targets(report.get("rollout", {}), cfg),
        *_batch_targets(report.get("batch", {})),
        *_public_targets(report.get("public", {}), cfg),
        *_planner_targets(report.get("optimize", {}), cfg),
        *_kind_targets(report.get("kinds", {}), cfg),
        *_robust_targets(report.get("robust", {}), cfg),
    ]
