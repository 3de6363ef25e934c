"""Robust T_f against the number of sampled plants N, per trajectory kind, on ``uncertain``.

Usage::

    python benchmarks/robust_curve.py [--quick] [--out DIR] [--samples 10 30 100 300 1000]
                                      [--kinds cubic quintic topp] [--validation M]

For each kind and N: the robust plan on the first N training plants of the scenario's
[uncertainty] set (the samples are nested: the first 10 of 300 are the 10 of N = 10; cubic and
quintic by bisection, topp by its shape learned on the hardest of N shaping plants), the
certified ε at the set's confidence, and the violation rate of the answer on the same M fresh
validation plants for every N (with its Clopper-Pearson interval). Writes
``DIR/robust_curve.json`` and ``DIR/robust_curve.png`` atomically. Minutes, not seconds: it is
not run by the tests (``--quick`` is, by hand, in seconds).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Any

from dualarm.plan import optimize
from dualarm.plan.kinds.registry import get_kind
from dualarm.plan.robust.montecarlo import monte_carlo
from dualarm.plan.robust.plants import VALIDATION, PlantSet
from dualarm.report.export import jsonable, write_text_atomic
from dualarm.report.robust_figures import duration_vs_samples_figure
from dualarm.scenario import load_scenario
from dualarm.sim import warm_up


def curve(kind: str, samples: list[int], validation: int, scenario: str) -> dict[str, Any]:
    """One kind: the nominal T_f and, per N, the robust T_f, ε and the validation (the same M
    fresh plants for every N)."""
    sc = load_scenario(scenario)
    fresh = PlantSet(sc, validation, stream=VALIDATION) if validation else None
    points = []
    nominal = None
    for n in samples:
        scn = sc.replace(uncertainty=dataclasses.replace(sc.uncertainty, samples=n, validation=0))
        t = time.perf_counter()
        res = optimize(scn, kind, "bisect" if get_kind(kind).polynomial else None, robust=True)
        wall = time.perf_counter() - t
        r = res.robust
        nominal = r.nominal_duration
        point: dict[str, Any] = {
            "samples": n,
            "duration": res.duration,
            "epsilon": r.epsilon,
            "binding_index": r.binding_index,
            "monotone": r.monotone,
            "rounds": r.rounds,
            "rollouts": res.evaluations,
            "search_wall_time": wall,
        }
        if fresh is not None:
            mc = monte_carlo(scn, res.reference, plants=fresh)
            point["validation"] = mc.validation_dict(r.epsilon)
        points.append(point)
        print(
            f"[robust curve] {kind} N = {n}: T_f = {res.duration:.6f} s, eps = {r.epsilon:.4f}, "
            f"{wall:.1f} s"
            + (
                f", validation {point['validation']['violations']} / {validation}"
                if fresh is not None
                else ""
            ),
            file=sys.stderr,
            flush=True,
        )
    return {"kind": kind, "nominal_duration": nominal, "points": points}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="N = 3, 6 and M = 20 (seconds)")
    ap.add_argument("--out", default="benchmarks/results", help="output folder")
    ap.add_argument("--scenario", default="uncertain", help="a scenario with [uncertainty]")
    ap.add_argument("--samples", type=int, nargs="+", default=[10, 30, 100, 300, 1000])
    ap.add_argument("--kinds", nargs="+", default=["cubic", "quintic", "topp"])
    ap.add_argument("--validation", type=int, default=1000, help="M fresh plants (0: none)")
    args = ap.parse_args(argv)
    samples, validation = ([3, 6], 20) if args.quick else (sorted(args.samples), args.validation)
    sc = load_scenario(args.scenario)
    warm_up(sc)
    t0 = time.perf_counter()
    curves = [curve(k, samples, validation, args.scenario) for k in args.kinds]
    doc = {
        "scenario": sc.name,
        "confidence": sc.uncertainty.confidence if sc.uncertainty else None,
        "validation_samples": validation,
        "curves": curves,
        "wall_time": time.perf_counter() - t0,
    }
    out = Path(args.out)
    write_text_atomic(
        out / "robust_curve.json", json.dumps(jsonable(doc), indent=2, allow_nan=False) + "\n"
    )
    duration_vs_samples_figure(
        {
            c["kind"]: [(p["samples"], p["duration"], p["epsilon"]) for p in c["points"]]
            for c in curves
        },
        out / "robust_curve.png",
        nominal={c["kind"]: c["nominal_duration"] for c in curves if c["nominal_duration"]},
        confidence=doc["confidence"],
        title=f"{sc.name}: robust minimum time against the number of sampled plants N",
    )
    print(f"[robust curve] wrote {out / 'robust_curve.json'} and .png", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
