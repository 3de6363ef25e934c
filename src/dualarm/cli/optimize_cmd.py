"""``dualarm optimize``: the shortest feasible T_f by GA, bisection or the exact formula."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from dualarm.cli.common import (
    DebugOpt,
    KindOpt,
    ScenarioOpt,
    app,
    check_kind,
    format_plant,
    guarded,
)
from dualarm.errors import DualArmError


@app.command()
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
    plots: Annotated[
        Path | None,
        typer.Option(
            "--plots",
            help="Write figures into DIR (with --robust also the torque envelope over the "
            "training plants and their margin histograms).",
        ),
    ] = None,
    robust: Annotated[
        bool,
        typer.Option(
            "--robust",
            help="The shortest T_f feasible on all N plants sampled from the scenario's "
            "uncertainty set, with the certified violation probability epsilon and a "
            "validation on M fresh plants (bisect or ga, closed loop).",
        ),
    ] = False,
    debug: DebugOpt = False,
) -> None:
    """Find the shortest feasible motion time T_f (eq. 18) under the limits of eq. 19. With
    --robust the answer must hold on every one of the N plants sampled from the scenario's
    uncertainty section (try --scenario uncertain); the JSON adds "robust": epsilon = 1 - (1 -
    confidence)^(1/N), so that P(violation probability > epsilon) <= 1 - confidence, the
    binding sample, and the violation count, rate and Clopper-Pearson interval on M fresh
    plants. A scenario without an uncertainty section, --method exact or --loop open is bad
    input (exit 2) with --robust.
    """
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
        res = _ga_with_progress(sc, trajectory, loop, seed, robust)
    else:
        res = run_opt(sc, trajectory, method, loop, seed, robust=robust)
    # files first: a closed stdout (a pager, `| head`) must not lose them
    if json_path:
        write_json_atomic(json_path, res.to_dict())
    if plots:
        _result_figures(sc, res, plots)
    typer.echo(
        f"{sc.name} {trajectory} {method} ({res.loop} loop{', robust' if robust else ''}): "
        f"T_f = {res.duration:.7g} s  [{res.evaluations} evaluations, {res.wall_time:.2f} s]"
    )
    if res.binding:
        typer.echo(f"  binding: {res.binding.describe()}")
    if res.robust is not None:
        _print_robust(res.robust, sc.uncertainty.keys + ("noise_seed",))
    for n in res.notes:
        typer.echo(f"  note: {n}")
    typer.echo("  " + res.polynomial_text().replace("\n", "\n  "))


def _print_robust(r: Any, keys: tuple[str, ...]) -> None:
    typer.echo(
        f"  robust: feasible on all {r.samples} sampled plants; certified epsilon = "
        f"{r.epsilon:.4g} at confidence {r.confidence:g} (P(violation probability > epsilon) "
        f"<= {1 - r.confidence:.3g}); nominal T_f = "
        + (f"{r.nominal_duration:.7g} s" if r.nominal_duration is not None else "infeasible")
    )
    typer.echo(f"  binding sample #{r.binding_index}: {format_plant(r.binding_sample, keys)}")
    v = r.validation
    if v is not None:
        typer.echo(
            f"  validation on {v['samples']} fresh plants: {v['violations']} violate, rate "
            f"{v['rate']:.4g}, {100 * v['confidence']:g} % interval "
            f"[{v['interval'][0]:.4g}, {v['interval'][1]:.4g}]"
            + ("  ABOVE epsilon" if v["above_epsilon"] else "")
        )


def _ga_with_progress(
    sc: Any, trajectory: str, loop: str | None, seed: int, robust: bool = False
) -> Any:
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

        return run_opt(sc, trajectory, "ga", loop, seed, callback=cb, robust=robust)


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
    if res.robust is not None:
        from dualarm.study.robust import robust_figures

        files += robust_figures(sc, res, out, prefix)
    return files
