"""``dualarm optimize``: the shortest feasible T_f by GA, bisection or the exact formula."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from dualarm.cli.common import (
    EXIT_CODES,
    DebugOpt,
    ExportOpt,
    KindOpt,
    RateOpt,
    ScenarioOpt,
    app,
    check_kind,
    file_tag,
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
    seed: Annotated[int, typer.Option("--seed", min=0, help="GA seed (an integer >= 0).")] = 0,
    scenario: ScenarioOpt = "paper",
    json_path: Annotated[Path | None, typer.Option("--json", help="Write the result JSON.")] = None,
    plots: Annotated[Path | None, typer.Option("--plots", help="Write figures into DIR.")] = None,
    export: ExportOpt = None,
    rate: RateOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Find the shortest feasible motion time T_f (eq. 18) under the limits of eq. 19; exits 1
    when no duration inside optimizer.duration_bounds is feasible."""
    import numpy as np

    from dualarm.plan.optimize import METHODS
    from dualarm.report.export import write_json_atomic
    from dualarm.report.plan_export import write_plan_csv
    from dualarm.scenario import load_scenario

    check_kind(trajectory)
    if method not in METHODS:
        raise DualArmError(f"--method must be one of {', '.join(METHODS)}, got {method!r}")
    if loop is not None and loop not in ("closed", "open"):
        raise DualArmError(f"--loop must be closed or open, got {loop!r}")
    if rate is not None and not (np.isfinite(rate) and rate > 0):
        raise DualArmError(f"--rate must be a finite number > 0 Hz, got {rate:g}")
    sc = load_scenario(scenario)
    res = _run_with_progress(sc, trajectory, method, loop, seed)
    for n in res.notes:
        if n.startswith("warning: "):
            say(f"dualarm: {n}", err=True)
    # files first: a closed stdout (a pager, `| head`) must not lose them
    if json_path:
        write_json_atomic(json_path, res.to_dict())
    if export:
        write_plan_csv(export, res.plan(rate))
    if plots:
        _result_figures(sc, res, plots, prefix=file_tag(sc.name, trajectory, method))
    n = res.evaluations
    say(
        f"{sc.name} {trajectory} {method} ({res.loop} loop): T_f = {res.duration:.7g} s  "
        f"[{n} evaluation{'' if n == 1 else 's'}, {res.wall_time:.2f} s]"
    )
    if res.binding:
        say(f"  binding: {res.binding.describe()}")
    for note in res.notes:
        say(f"  note: {note}")
    say("  " + res.polynomial_text().replace("\n", "\n  "))
    if export:
        say(f"  plan: {export}")


def _run_with_progress(sc: Any, trajectory: str, method: str, loop: str | None, seed: int) -> Any:
    """The search, with a transient progress bar on stderr for the GA and the bisection."""
    from dualarm.cli.progress import search_progress
    from dualarm.plan.optimize import optimize as run_opt
    from dualarm.plan.search import bisect_rounds

    if method == "exact":
        return run_opt(sc, trajectory, method, loop, seed)
    if method == "ga":
        label, unit, total = (
            f"GA {sc.name} {trajectory}",
            "generations",
            sc.optimizer.max_generations + 1,
        )
    else:
        lo, hi = sc.optimizer.duration_bounds
        label, unit, total = f"bisect {sc.name} {trajectory}", "rounds", bisect_rounds(lo, hi, 1e-6)
    with search_progress(label, unit, total) as cb:
        return run_opt(sc, trajectory, method, loop, seed, callback=cb)


def _result_figures(sc: Any, res: Any, out: Path, prefix: str = "") -> list[str]:
    from dualarm.report.figures import convergence_figure, rollout_figures
    from dualarm.sim.simulate import simulate as run_sim

    ro = run_sim(sc, res.reference, closed_loop=res.closed_loop)
    files = rollout_figures(
        ro, str(out), prefix=prefix, binding=res.binding.to_dict() if res.binding else None
    )
    if res.history:
        path = out / f"{prefix}ga_convergence.png"
        convergence_figure(res.history, path, title=f"GA convergence: {sc.name} {res.trajectory}")
        files.append(str(path))
    return files
