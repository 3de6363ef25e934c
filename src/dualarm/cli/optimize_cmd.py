"""``dualarm optimize``: the shortest feasible T_f by GA, bisection or the exact formula."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from dualarm.cli.common import (
    EXIT_CODES,
    DebugOpt,
    KindOpt,
    ScenarioOpt,
    app,
    check_kind,
    guarded,
)
from dualarm.cli.output import say
from dualarm.errors import DualArmError


@app.command(epilog=EXIT_CODES)
@guarded
def optimize(
    trajectory: KindOpt = "quintic",
    method: Annotated[str, typer.Option("--method", "-m", help="ga, bisect or exact.")] = "ga",
    loop: Annotated[
        str | None,
        typer.Option(
            "--loop",
            help="closed (controller in the loop; default) or open (inverse "
            "dynamics; the only loop of exact).",
        ),
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="GA seed.")] = 0,
    scenario: ScenarioOpt = "paper",
    json_path: Annotated[Path | None, typer.Option("--json", help="Write the result JSON.")] = None,
    plots: Annotated[Path | None, typer.Option("--plots", help="Write figures into DIR.")] = None,
    debug: DebugOpt = False,
) -> None:
    """Find the shortest feasible motion time T_f (eq. 18) under the limits of eq. 19."""
    from dualarm.plan.optimize import METHODS
    from dualarm.plan.optimize import optimize as run_opt
    from dualarm.report.export import write_json_atomic
    from dualarm.scenario import load_scenario

    check_kind(trajectory)
    if method not in METHODS:
        raise DualArmError(f"--method must be one of {', '.join(METHODS)}, got {method!r}")
    if loop is not None and loop not in ("closed", "open"):
        raise DualArmError(f"--loop must be closed or open, got {loop!r}")
    sc = load_scenario(scenario)
    if method == "ga":
        res = _ga_with_progress(sc, trajectory, loop, seed)
    else:
        res = run_opt(sc, trajectory, method, loop, seed)
    # files first: a closed stdout (a pager, `| head`) must not lose them
    if json_path:
        write_json_atomic(json_path, res.to_dict())
    if plots:
        _result_figures(sc, res, plots)
    say(
        f"{sc.name} {trajectory} {method} ({res.loop} loop): T_f = {res.duration:.7g} s  "
        f"[{res.evaluations} evaluations, {res.wall_time:.2f} s]"
    )
    if res.binding:
        say(f"  binding: {res.binding.describe()}")
    for n in res.notes:
        say(f"  note: {n}")
    say("  " + res.polynomial_text().replace("\n", "\n  "))


def _ga_with_progress(sc: Any, trajectory: str, loop: str | None, seed: int) -> Any:
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from dualarm.plan.optimize import optimize as run_opt

    total = sc.optimizer.max_generations + 1
    with Progress(
        TextColumn("GA {task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total} generations"),
        TimeElapsedColumn(),
        transient=True,
        disable=not sys.stderr.isatty(),
    ) as progress:
        task = progress.add_task(f"{sc.name} {trajectory}", total=total)

        def cb(stats: Any) -> None:
            progress.update(
                task,
                completed=stats.generation + 1,
                description=f"{sc.name} {trajectory} best {stats.best:.5g} s",
            )

        return run_opt(sc, trajectory, "ga", loop, seed, callback=cb)


def _result_figures(sc: Any, res: Any, out: Path, prefix: str = "") -> list[str]:
    from dualarm.report.figures import convergence_figure, rollout_figures
    from dualarm.sim.simulate import simulate as run_sim

    ro = run_sim(sc, res.reference)
    files = rollout_figures(
        ro, str(out), prefix=prefix, binding=res.binding.to_dict() if res.binding else None
    )
    if res.history:
        path = out / f"{prefix}ga_convergence.png"
        convergence_figure(res.history, path, title=f"GA convergence: {sc.name} {res.trajectory}")
        files.append(str(path))
    return files
