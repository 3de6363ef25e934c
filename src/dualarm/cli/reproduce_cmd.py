"""``dualarm reproduce``: the paper's study end to end."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from dualarm.cli.common import (
    EXIT_CODES,
    DebugOpt,
    app,
    guarded,
)
from dualarm.cli.output import print_table, say


@app.command(epilog=EXIT_CODES)
@guarded
def reproduce(
    out: Annotated[
        Path,
        typer.Option(
            "--out",
            "-o",
            help="Output directory: new, empty, or one an earlier reproduce wrote (its files "
            "are replaced); two runs into one directory at once are refused.",
        ),
    ] = Path("out"),
    seed: Annotated[int, typer.Option("--seed", min=0, help="GA seed (an integer >= 0).")] = 0,
    scenario: Annotated[
        list[str] | None,
        typer.Option("--scenario", "-s", help="Scenario(s) to run (default: paper and realistic)."),
    ] = None,
    debug: DebugOpt = False,
) -> None:
    """The paper's study end to end: cubic and quintic, GA (closed loop, the paper's settings),
    bisection (closed loop) and the exact open-loop optimum, on paper and realistic; one table,
    a summary JSON, the polynomials, the figures of the paper's Fig. 4-21 and GA convergence.
    The paper's own T_f is shown beside the scenarios that model the paper's robot and task."""
    import time

    from dualarm.cli.progress import spinner
    from dualarm.report.outdir import claim_output_dir
    from dualarm.scenario import load_scenario
    from dualarm.sim import ClosedLoop, warm_up
    from dualarm.study import bound_summary, run_case, study_table, write_study
    from dualarm.version import __version__

    names = scenario or ["paper", "realistic"]
    loaded = [load_scenario(s) for s in names]  # every scenario checked before any work
    closed_loops = [ClosedLoop(sc) for sc in loaded]  # and its closed loop (start pose, ...)
    with claim_output_dir(out) as target:
        t0 = time.perf_counter()
        with spinner("compiling the simulator (once per installation) ..."):
            compile_s = warm_up(loaded[0])
        cases = []
        total = 2 * len(loaded)
        for sc, closed_loop in zip(loaded, closed_loops, strict=True):
            with spinner(f"{sc.name}: time-optimal bound ..."):
                bound = bound_summary(sc, closed_loop)
            for kind in ("cubic", "quintic"):
                step = f"({len(cases) + 1}/{total})"
                with spinner(f"{sc.name} {kind} {step}: GA, bisection, exact ..."):
                    cases.append(run_case(sc, kind, seed, closed_loop=closed_loop, bound=bound))
        meta = {
            "compile_wall_time": compile_s,
            "seed": seed,
            "version": __version__,
            "scenarios": names,
            "wall_time": time.perf_counter() - t0,
        }
        files = write_study(cases, target.path, meta)
        target.finish(files, {"command": "reproduce", "seed": seed, "scenarios": names})
    print_table(study_table(cases))
    say(
        f"wrote {len(files)} files into {out}/ (summary.json, summary.md, polynomials.txt, "
        f"figures) in {meta['wall_time']:.1f} s"
    )
