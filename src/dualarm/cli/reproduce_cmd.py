"""``dualarm reproduce``: the paper's study end to end."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from dualarm.cli.common import (
    DebugOpt,
    app,
    guarded,
)


@app.command()
@guarded
def reproduce(
    out: Annotated[Path, typer.Option("--out", "-o", help="Output directory.")] = Path("out"),
    seed: Annotated[int, typer.Option("--seed", help="GA seed.")] = 0,
    scenario: Annotated[
        list[str] | None,
        typer.Option("--scenario", "-s", help="Scenario(s) to run (default: paper and realistic)."),
    ] = None,
    robust: Annotated[
        bool,
        typer.Option(
            "--robust/--no-robust",
            help="Add the robust row: the quintic's robust bisection on 'uncertain' (N = 300 "
            "plants, validated on 1000; about half a minute), or on each --scenario that has "
            "an uncertainty section.",
        ),
    ] = True,
    debug: DebugOpt = False,
) -> None:
    """The paper's study end to end: cubic and quintic, GA (closed loop, the paper's settings),
    bisection (closed loop) and the exact open-loop optimum, on paper and realistic; one table,
    a summary JSON, the polynomials, the figures of the paper's Fig. 4-21 and GA convergence.
    The robust row (--no-robust leaves it out): the quintic's shortest T_f feasible on every
    plant sampled from the uncertainty set of 'uncertain', its certified epsilon and its
    validation on fresh plants, with the torque envelope and margin histograms."""
    import time

    from rich.console import Console

    from dualarm.report.export import ensure_dir
    from dualarm.scenario import load_scenario
    from dualarm.sim import ClosedLoop, warm_up
    from dualarm.study import bound_summary, robust_table, run_case, study_table, write_study
    from dualarm.version import __version__

    names = scenario or ["paper", "realistic"]
    loaded = [load_scenario(s) for s in names]  # every scenario checked before any work
    uncertain = []
    if robust:  # the robust row: 'uncertain', or the given scenarios with [uncertainty]
        pool = loaded if scenario else [load_scenario("uncertain")]
        uncertain = [sc for sc in pool if sc.uncertainty is not None]
    ensure_dir(out)
    console = Console(stderr=True)
    t0 = time.perf_counter()
    with console.status("compiling the simulator (once per installation) ..."):
        compile_s = warm_up(loaded[0])
    cases = []
    for sc in loaded:
        closed_loop = ClosedLoop(sc)
        with console.status(f"{sc.name}: time-optimal bound ..."):
            bound = bound_summary(sc, closed_loop)
        for kind in ("cubic", "quintic"):
            with console.status(f"{sc.name} {kind}: GA, bisection, exact ..."):
                cases.append(run_case(sc, kind, seed, closed_loop=closed_loop, bound=bound))
    robust_cases = _robust_cases(uncertain, console)
    meta = {
        "compile_wall_time": compile_s,
        "seed": seed,
        "version": __version__,
        "scenarios": names,
        "wall_time": time.perf_counter() - t0,
    }
    files = write_study(cases, out, meta, robust_cases)
    Console(width=200).print(study_table(cases))
    if robust_cases:
        Console(width=200).print(robust_table(robust_cases))
    typer.echo(
        f"wrote {len(files)} files into {out}/ (summary.json, summary.md, polynomials.txt, "
        "figures) in "
        f"{meta['wall_time']:.1f} s"
    )


def _robust_cases(scenarios: list[Any], console: Any) -> list[Any]:
    """The robust row of each scenario (which has an [uncertainty] section) and robust kind."""
    from dualarm.study import ROBUST_KINDS, run_robust_case

    cases = []
    for sc in scenarios:
        for kind in ROBUST_KINDS:
            n = sc.uncertainty.samples
            with console.status(f"{sc.name} {kind}: robust bisection on {n} plants ..."):
                cases.append(run_robust_case(sc, kind))
    return cases
