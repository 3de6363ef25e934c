"""``dualarm simulate``: the closed loop for one duration, its verdict and outputs."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from dualarm.cli.common import (
    DebugOpt,
    KindOpt,
    ScenarioOpt,
    app,
    check_kind,
    guarded,
)
from dualarm.errors import DualArmError


@app.command()
@guarded
def simulate(
    duration: Annotated[float, typer.Option("--duration", "-T", help="Motion time T_f [s].")],
    trajectory: KindOpt = "quintic",
    scenario: ScenarioOpt = "paper",
    t_end: Annotated[
        float | None, typer.Option("--t-end", help="Simulate until this time [s] (default T_f).")
    ] = None,
    json_path: Annotated[Path | None, typer.Option("--json", help="Write a summary JSON.")] = None,
    csv_path: Annotated[
        Path | None, typer.Option("--csv", help="Write every sample as CSV.")
    ] = None,
    plots: Annotated[Path | None, typer.Option("--plots", help="Write figures into DIR.")] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the spline's CMA-ES.")] = 0,
    debug: DebugOpt = False,
) -> None:
    """Simulate the closed loop (controller eq. 12 driving the plant) for one duration.

    cubic/quintic: the polynomial of duration T. topp, spline, free: the kind's optimised,
    closed-loop-verified reference (planned first: seconds for topp, up to a minute for
    spline) stretched in time to T, exactly."""
    from dualarm.plan.constraints import rollout_margins
    from dualarm.plan.kinds import reference_for
    from dualarm.report.export import rollout_csv, write_json_atomic
    from dualarm.report.summary import rollout_summary
    from dualarm.scenario import load_scenario
    from dualarm.sim import ClosedLoop
    from dualarm.sim.simulate import simulate as run_sim

    check_kind(trajectory)
    sc = load_scenario(scenario)
    if not (np.isfinite(duration) and duration > 0):
        raise DualArmError(f"--duration must be a finite number > 0 s, got {duration}")
    cl = ClosedLoop(sc)
    tr = reference_for(sc, trajectory, duration, seed=seed, closed_loop=cl)
    ro = run_sim(sc, tr, t_end=t_end, closed_loop=cl)
    m = rollout_margins(ro)
    feasible = m.feasible
    b = m.binding if m.completed else None

    # files first: a closed stdout (a pager, `| head`) must not lose them
    if json_path:
        summary = rollout_summary(
            ro,
            sc.name,
            trajectory,
            duration,
            feasible=feasible,
            margins=m.by_kind,
            binding=b.to_dict() if b else None,
        )
        write_json_atomic(json_path, summary)
    if csv_path:
        rollout_csv(ro, csv_path)
    if plots:
        from dualarm.report.figures import rollout_figures

        figures = rollout_figures(ro, str(plots), binding=b.to_dict() if b else None)
    typer.echo(
        f"{sc.name} {trajectory} T_f = {duration:g} s: "
        f"{'feasible' if feasible else 'INFEASIBLE'} ({ro.status})"
    )
    _echo_details(ro, m, b)
    if plots:
        typer.echo(f"  figures: {', '.join(Path(f).name for f in figures)} in {plots}")
    if not ro.completed:
        raise typer.Exit(1)


def _echo_details(ro: Any, m: Any, b: Any) -> None:
    """Margins, the binding constraint, the largest tracking error and the grasp forces."""
    for k, v in m.by_kind.items():
        typer.echo(f"  margin {k:15s} {v: .6f}")
    if b is not None:
        typer.echo(f"  binding: {b.describe()}")
    typer.echo(
        f"  max |tracking error| = {np.abs(ro.e_p).max(axis=0).round(9).tolist()} [m, m, rad]"
    )
    g = ro.grasp_summary()
    f1, f2 = g["min_normal_force"]
    typer.echo(
        f"  grasp: smallest normal force f1 = {f1:.3g} N, f2 = {f2:.3g} N"
        + (
            "  (an arm pulls: the grasp must hold by adhesion, or add a squeeze with "
            "[controller] internal_force)"
            if min(f1, f2) < 0
            else ""
        )
    )
