"""``dualarm simulate``: the closed loop for one duration, its verdict and outputs."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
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


@app.command(epilog=EXIT_CODES)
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
    debug: DebugOpt = False,
) -> None:
    """Simulate the closed loop (controller eq. 12 driving the plant) for one duration."""
    from dualarm.plan.constraints import rollout_margins
    from dualarm.report.export import rollout_csv, write_json_atomic
    from dualarm.report.summary import rollout_summary
    from dualarm.scenario import load_scenario
    from dualarm.sim.simulate import simulate as run_sim
    from dualarm.trajectory import task_trajectory

    check_kind(trajectory)
    sc = load_scenario(scenario)
    tr = task_trajectory(sc, trajectory, duration)
    ro = run_sim(sc, tr, t_end=t_end)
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
    say(
        f"{sc.name} {trajectory} T_f = {duration:g} s: "
        f"{'feasible' if feasible else 'INFEASIBLE'} ({ro.status})"
    )
    for k, v in m.by_kind.items():
        say(f"  margin {k:15s} {v: .6f}")
    if b is not None:
        say(f"  binding: {b.describe()}")
    say(f"  max |tracking error| = {np.abs(ro.e_p).max(axis=0).round(9).tolist()} [m, m, rad]")
    g = ro.grasp_summary()
    f1, f2 = g["min_normal_force"]
    say(
        f"  grasp: smallest normal force f1 = {f1:.3g} N, f2 = {f2:.3g} N"
        + (
            "  (an arm pulls: the grasp must hold by adhesion, or add a squeeze with "
            "[controller] internal_force)"
            if min(f1, f2) < 0
            else ""
        )
    )
    if plots:
        say(f"  figures: {', '.join(Path(f).name for f in figures)} in {plots}")
    if not ro.completed:
        raise typer.Exit(1)
