"""Phase: the free-path minimum-time OCP (CasADi + IPOPT, :mod:`dualarm.plan.kinds.free.ocp`).

Per interval count N (full run 100 and 200, quick 20) on ``paper``: the NLP's build time, the
planner's answer (duration, ratio to the straight-path bound, IPOPT iterations and seconds of
every solve, back-offs) and a warm re-solve at 97 % of the torque limits (what a closed-loop
margin loop does). At the first N also the overshoot between constraint points on the fine
re-check (20001 samples) with the constraints at the nodes only and with the default
sub-points, both without back-off. One call each (IPOPT is deterministic; the machine is
noisy: read wall times as rough).

Runs inside ``benchmarks/run.py`` when listed in its ``PHASES`` (``("free", phase_free)``), or
alone: ``python benchmarks/phase_free.py [--quick] [--out DIR]`` writes ``DIR/free_path.json``
and ``DIR/free_path.md``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from config import Config, error_text

SCENARIO = "paper"


def _solve_row(loop: Any, bound: Any, N: int, study: bool) -> dict[str, Any]:
    from dualarm.plan.kinds.free.ocp import DEFAULT_SUBPOINTS, FreePathProblem, free_path_trajectory

    row: dict[str, Any] = {"scenario": SCENARIO, "intervals": N}
    t = time.perf_counter()
    prob = FreePathProblem(loop, N, bound=bound)
    row["build_s"] = time.perf_counter() - t
    _, info = free_path_trajectory(loop, intervals=N, problem=prob)
    row["plan"] = info.to_dict()
    tmax = 0.97 * loop.model.limits[3]
    _, warm = free_path_trajectory(loop, tmax, intervals=N, problem=prob, warm_start=info)
    row["warm_resolve_97pct"] = warm.to_dict()
    if study:
        over = {}
        for m in (0, DEFAULT_SUBPOINTS):
            p = (
                prob
                if m == DEFAULT_SUBPOINTS
                else FreePathProblem(loop, N, subpoints=m, bound=bound)
            )
            _, i = free_path_trajectory(loop, intervals=N, subpoints=m, problem=p, backoffs=0)
            over[f"subpoints_{m}"] = {
                "max_torque_ratio": i.max_torque_ratio,
                "duration": i.duration,
                "solve_wall_time": i.solve_wall_time,
                "total_iterations": i.total_iterations,
            }
        row["overshoot_without_backoff"] = over
    return row


def phase_free(cfg: Config) -> dict[str, Any]:
    """The free-path planner on ``paper`` at each interval count of the run."""
    try:
        from dualarm.plan.path.toppra_bound import time_optimal_bound
        from dualarm.scenario import load_scenario
        from dualarm.sim import ClosedLoop
    except ImportError as exc:
        return {"available": False, "note": f"free path unavailable ({error_text(exc)})"}
    sc = load_scenario(SCENARIO)
    loop = ClosedLoop(sc)
    bound = time_optimal_bound(sc, closed_loop=loop)
    sizes = (20,) if cfg.quick else (100, 200)
    rows = []
    for n, N in enumerate(sizes):
        try:
            rows.append(_solve_row(loop, bound, N, study=n == 0))
        except Exception as exc:  # reported, not fatal
            rows.append({"scenario": SCENARIO, "intervals": N, "error": error_text(exc)})
    return {"available": True, "bound_duration_s": bound.duration, "rows": rows}


def markdown_free(fr: dict[str, Any]) -> list[str]:
    """The phase as a markdown section."""
    lines = ["## Free-path minimum time (CasADi + IPOPT)", ""]
    if not fr.get("available"):
        return [*lines, f"{fr.get('note', 'not run')}.", ""]
    lines += [f"Straight-path bound on {SCENARIO}: {fr['bound_duration_s']:.5f} s.", ""]
    head = "| N | build [s] | T [s] | T* [s] | T / bound | solves [s] | iterations | back-offs |"
    head += " max τ ratio | warm re-solve at 0.97 τmax [s] |"
    lines += [head, "|" + "---|" * 10]
    for r in fr["rows"]:
        if "error" in r:
            lines.append(f"| {r['intervals']} | {r['error']} |" + " |" * 8)
            continue
        p, w = r["plan"], r["warm_resolve_97pct"]
        lines.append(
            f"| {r['intervals']} | {r['build_s']:.2f} | {p['duration']:.5f} | "
            f"{p['optimum']:.5f} | {p['ratio_to_bound']:.4f} | {p['solve_wall_time']:.2f} | "
            f"{p['total_iterations']} | {p['backoffs']} | {p['max_torque_ratio']:.5f} | "
            f"{w['solve_wall_time']:.2f} ({w['total_iterations']} it.) |"
        )
    for r in fr["rows"]:
        for name, v in r.get("overshoot_without_backoff", {}).items():
            lines.append(
                f"\nN = {r['intervals']}, {name.replace('_', ' ')}, no back-off: max τ ratio "
                f"{v['max_torque_ratio']:.5f} on the fine re-check (T = {v['duration']:.5f} s)"
            )
    return [*lines, ""]


def main(argv: list[str] | None = None) -> int:
    from dualarm.report.export import jsonable, write_text_atomic

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="N = 20 only")
    ap.add_argument("--out", default="out/bench", help="output folder")
    args = ap.parse_args(argv)
    fr = phase_free(Config.make(args.quick, None))
    out = Path(args.out)
    write_text_atomic(out / "free_path.json", json.dumps(jsonable(fr), indent=2) + "\n")
    write_text_atomic(out / "free_path.md", "\n".join(markdown_free(fr)) + "\n")
    print(f"[bench] wrote {out / 'free_path.json'}", file=sys.stderr)
    return 0 if all("error" not in r for r in fr.get("rows", [])) else 1


if __name__ == "__main__":
    sys.exit(main())
