"""Benchmarks of dualarm: compiled rollouts vs the scipy reference, batch throughput, the planners.

Usage::

    python benchmarks/run.py [--quick] [--out DIR] [--repeats N]

Writes ``DIR/latest.json`` (every number, machine facts) and ``DIR/latest.md`` (the same as
markdown tables), each atomically. Timings are medians of several repeats after a warm-up; the
machine is assumed noisy, so compare ratios measured in the same run (speed-up over the reference,
parallel speed-up) rather than absolute times across runs. See ``benchmarks/README.md``.

``--quick`` shrinks everything so that the run (numba compile included) takes well under 30 s;
the test suite runs it so this script cannot rot. Exit code 0 when every phase ran (an optional
module that is missing, the scipy reference or the time-optimal bound, is reported as unavailable
and is not an error), 1 when a phase raised (its error is in the report).

The phases live next to this script (``phase_*.py``) and are imported as top-level modules: run
as a script, Python puts this folder first on ``sys.path``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

from config import Config, error_text
from dualarm.report.export import jsonable, write_text_atomic
from machine import machine_facts, numba_threading_layer, peak_rss_mib
from markdown_report import markdown
from phase_batch import phase_batch
from phase_bound import phase_bound
from phase_kernel import phase_kernel
from phase_kinds import phase_kinds
from phase_optimize import phase_optimize
from phase_public import phase_public
from phase_robust import phase_robust
from phase_rollout import phase_rollout
from targets import targets
from timing import load_average_1min

SCHEMA = 1
PHASES: list[tuple[str, Callable[[Config], dict[str, Any]]]] = [
    ("rollout", phase_rollout),
    ("batch", phase_batch),
    ("kernel", phase_kernel),
    ("public", phase_public),
    ("optimize", phase_optimize),
    ("bound", phase_bound),
    ("kinds", phase_kinds),
    ("robust", phase_robust),
]


def run_phase(
    report: dict[str, Any], name: str, fn: Callable[[Config], dict[str, Any]], cfg: Config
) -> None:
    """Run one phase into ``report[name]`` (its error instead, when it raises) and record its
    wall time, peak memory and the load average after it."""
    rss0, t0 = peak_rss_mib(), time.perf_counter()
    print(f"[bench] {name} ...", file=sys.stderr, flush=True)
    try:
        report[name] = fn(cfg)
    except Exception as exc:
        traceback.print_exc()
        report[name] = {"error": error_text(exc)}
        report["errors"][name] = error_text(exc)
    rss1 = peak_rss_mib()
    report["memory"]["phases"][name] = {
        "wall_s": time.perf_counter() - t0,
        "peak_rss_mib": rss1,
        "growth_mib": rss1 - rss0,
        "load_average_1min_after": load_average_1min(),
    }


def run(cfg: Config) -> dict[str, Any]:
    """Every phase in turn: the whole report, targets judged."""
    t_run = time.perf_counter()
    report: dict[str, Any] = {
        "schema": SCHEMA,
        "machine": machine_facts(),
        "config": dataclasses.asdict(cfg),
        "errors": {},
        "memory": {"phases": {}},
    }
    for name, fn in PHASES:
        run_phase(report, name, fn, cfg)
    report["machine"]["numba_threading_layer"] = numba_threading_layer()
    report["memory"]["peak_rss_mib"] = peak_rss_mib()
    report["memory"]["note"] = (
        "ru_maxrss is a high-water mark: a phase's growth is how far it raised the peak"
    )
    report["wall_s"] = time.perf_counter() - t_run
    report["targets"] = targets(report, cfg)
    return report


def main(argv: list[str] | None = None) -> int:
    """Parse the command line, run, write ``latest.json`` and ``latest.md``; the exit code."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="tiny sizes (< 30 s; the test suite)")
    ap.add_argument("--out", default="benchmarks/results", help="output folder")
    ap.add_argument("--repeats", type=int, default=None, help="timed repeats (default 5, quick 1)")
    args = ap.parse_args(argv)
    cfg = Config.make(args.quick, args.repeats)
    report = run(cfg)
    out = Path(args.out)
    write_text_atomic(
        out / "latest.json", json.dumps(jsonable(report), indent=2, allow_nan=False) + "\n"
    )
    write_text_atomic(out / "latest.md", markdown(report) + "\n")
    print(f"[bench] wrote {out / 'latest.json'} and {out / 'latest.md'}", file=sys.stderr)
    return 1 if report["errors"] else 0


if __name__ == "__main__":
    sys.exit(main())
