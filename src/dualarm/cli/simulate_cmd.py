"""``dualarm simulate``: the closed loop for one reference, its verdict and outputs."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from dualarm.cli.common import (
    EXIT_CODES,
    DebugOpt,
    ExportOpt,
    RateOpt,
    ScenarioOpt,
    app,
    check_kind,
    file_tag,
    guarded,
)
from dualarm.cli.output import say
from dualarm.errors import DualArmError
from dualarm.names import KindName

MIN_STEPS = 10
"""Fewest simulation steps a --duration may span."""


@app.command(epilog=EXIT_CODES)
@guarded
def simulate(
    duration: Annotated[
        float | None, typer.Option("--duration", "-T", help="Motion time T_f in s.")
    ] = None,
    trajectory: Annotated[
        KindName | None,
        typer.Option(
            "--trajectory",
            "-t",
            help="Trajectory kind: cubic, quintic (default), topp, spline or free.",
        ),
    ] = None,
    reference: Annotated[
        Path | None,
        typer.Option(
            "--reference",
            help="Run your own object motion instead: a CSV with columns t,x,y,theta "
            "(optional dx,dy,dtheta and ddx,ddy,ddtheta), interpolated by a C2 spline.",
        ),
    ] = None,
    smooth: Annotated[
        str | None,
        typer.Option(
            "--smooth",
            help="With --reference: auto (default: dense samples at ordinary precision are "
            "fitted by a smoothing spline to their printed digits), off (interpolate every "
            "sample), or the poses' noise level [m, rad] to fit to.",
        ),
    ] = None,
    scenario: ScenarioOpt = "paper",
    t_end: Annotated[
        float | None,
        typer.Option("--t-end", help="Simulate until this time (s), at least T_f (default T_f)."),
    ] = None,
    json_path: Annotated[Path | None, typer.Option("--json", help="Write a summary JSON.")] = None,
    csv_path: Annotated[
        Path | None, typer.Option("--csv", help="Write every sample as CSV.")
    ] = None,
    plots: Annotated[
        Path | None,
        typer.Option(
            "--plots",
            help="Write figures into DIR, and DIR/index.html: one page with the run's table "
            "and interactive plots, works offline (plotly.min.js beside it), numbers as in "
            "DIR/summary.json (the --json summary); its file:// address is printed.",
        ),
    ] = None,
    seed: Annotated[
        int, typer.Option("--seed", min=0, help="Seed of the spline's CMA-ES (an integer >= 0).")
    ] = 0,
    export: ExportOpt = None,
    rate: RateOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Simulate the closed loop (controller eq. 12 driving the plant) for one reference: the
    scenario's trajectory kind of duration T_f, or your own motion (--reference). Prints the
    verdict under eq. 19 and exits 1 when the run breaks a limit.

    cubic/quintic: the polynomial of duration T. topp, spline, free: the kind's optimised,
    closed-loop-verified reference (planned first: seconds for topp, up to a minute for
    spline) stretched in time to T, exactly."""
    from dualarm.cli.checks import check_outputs
    from dualarm.cli.progress_display import LONG_SIMULATION_STEPS, spinner
    from dualarm.scenario import load_scenario
    from dualarm.sim import ClosedLoop
    from dualarm.sim.simulate import simulate as run_sim

    check_outputs(json_path, csv_path, export, plots=plots)
    sc = load_scenario(scenario)
    loop = ClosedLoop(sc)
    tr, label = _reference(sc, duration, trajectory, reference, seed, loop, smooth)
    T = tr.duration
    if t_end is not None and not (np.isfinite(t_end) and t_end >= tr.breaks[-1] - 1e-12):
        raise DualArmError(
            f"--t-end {t_end:g} s ends before the motion does (T_f = {T:g} s): a shorter run "
            "cannot judge the motion; give --t-end >= T_f, or leave it out"
        )
    if rate is not None and not (np.isfinite(rate) and rate > 0):
        raise DualArmError(f"--rate must be a finite number > 0 Hz, got {rate:g}")
    steps = ((t_end if t_end is not None else tr.breaks[-1]) - tr.t0) / loop.dt
    with spinner(
        f"simulating {sc.name} {label}: {steps:,.0f} steps", steps > LONG_SIMULATION_STEPS
    ):
        ro = run_sim(sc, tr, t_end=t_end, closed_loop=loop)
    m = ro.margins
    b = m.binding if m.completed else None
    # files first: a closed stdout (a pager, `| head`) must not lose them
    _write_files(sc, ro, loop, T, json_path, csv_path, export, rate)
    figures = _figures(sc, ro, plots, b)
    _report(sc, ro, label, T, figures, plots, export)
    if not ro.feasible:
        raise typer.Exit(1)


def _report(
    sc: Any,
    ro: Any,
    label: str,
    T: float,
    figures: list[str],
    plots: Path | None,
    export: Path | None,
) -> None:
    """The verdict, margins, binding constraint, tracking and grasp on stdout."""
    m = ro.margins
    b = m.binding if m.completed else None
    verdict = "feasible" if ro.feasible else f"INFEASIBLE ({_why(ro)})"
    say(f"{sc.name} {label} T_f = {T:g} s: {verdict}")
    for k, v in m.by_kind.items():
        say(f"  margin {k:15s} {v: .6f}")
    if b is not None:
        say(f"  binding: {b.describe()}")
    if len(ro.t):
        err = np.abs(ro.e_p).max(axis=0).round(9).tolist()
        say(f"  max |tracking error| = {err} [m, m, rad]")
        f1, f2 = ro.grasp_summary()["min_normal_force"]
        pulls = (
            "  (an arm pulls: the grasp must hold by adhesion, or add a squeeze with "
            "[controller] internal_force)"
        )
        say(
            f"  grasp: smallest normal force f1 = {f1:.3g} N, f2 = {f2:.3g} N"
            + (pulls if min(f1, f2) < 0 else "")
        )
    if figures:
        pngs = [f for f in figures if str(f).endswith(".png")]
        say(f"  figures: {', '.join(Path(f).name for f in pngs)} in {plots}")
        say(f"  report: {Path(figures[-2]).resolve().as_uri()}")
    if export:
        say(f"  plan: {export}")


def _reference(
    sc: Any,
    duration: float | None,
    kind: str | None,
    reference: Path | None,
    seed: int,
    closed_loop: Any,
    smooth: str | None = None,
) -> tuple[Any, str]:
    """The reference to run and its label, from exactly one of --duration and --reference;
    a reference file's note on its fit (smoothed, or noisy derivatives) goes to stderr."""
    from dualarm.plan.optimize import reference_for
    from dualarm.trajectory.reference_file import reference_fit

    if (duration is None) == (reference is None):
        raise DualArmError("give exactly one of --duration T or --reference FILE.csv")
    if reference is not None:
        if kind is not None:
            raise DualArmError("--trajectory names a kind: leave it out with --reference")
        tr, fit = reference_fit(reference, sc, smooth=smooth or "auto")
        if fit.note:
            typer.echo(fit.note, err=True)
        return tr, f"reference {reference.name}"
    if smooth is not None:
        raise DualArmError("--smooth applies to --reference FILE.csv only")
    kind = str(kind or KindName.QUINTIC)  # plain text from here on (the label, the JSON)
    check_kind(kind)
    assert duration is not None
    if not (np.isfinite(duration) and duration > 0):
        raise DualArmError(f"--duration must be a finite number > 0 s, got {duration:g}")
    dt = sc.simulation.dt
    if duration < MIN_STEPS * dt:
        raise DualArmError(
            f"--duration {duration:g} s is shorter than {MIN_STEPS} simulation steps of "
            f"simulation.dt = {dt:g} s"
        )
    return reference_for(sc, kind, duration, seed=seed, closed_loop=closed_loop), kind


def _why(ro: Any) -> str:
    if not ro.completed:
        return ro.status
    return "a limit of eq. 19 is broken"


def _write_files(
    sc: Any,
    ro: Any,
    loop: Any,
    T: float,
    json_path: Path | None,
    csv_path: Path | None,
    export: Path | None,
    rate: float | None,
) -> None:
    from dualarm.report.export import rollout_csv, write_json_atomic
    from dualarm.report.plan_export import write_plan_csv
    from dualarm.report.summary import rollout_summary
    from dualarm.sim import robot_plan

    m = ro.margins
    if json_path:
        b = m.binding if m.completed else None
        summary = rollout_summary(
            ro,
            sc.name,
            ro.trajectory.kind,
            T,
            feasible=ro.feasible,
            margins=m.by_kind,
            binding=b.to_dict() if b else None,
        )
        write_json_atomic(json_path, summary)
    if csv_path:
        rollout_csv(ro, csv_path)
    if export:
        write_plan_csv(export, robot_plan(loop, ro.trajectory, rate))


def _figures(sc: Any, ro: Any, plots: Path | None, b: Any) -> list[Any]:
    """The rollout's figures in ``plots``, named after the scenario and the reference kind,
    then its page: summary.json (as --json), index.html, plotly.min.js."""
    if not plots:
        return []
    from dualarm.report.export import jsonable
    from dualarm.report.figures import rollout_figures
    from dualarm.report.page_sections import rollout_page, write_page
    from dualarm.report.summary import rollout_summary

    tag = file_tag(sc.name, ro.trajectory.kind)
    binding = b.to_dict() if b else None
    files: list[Any] = rollout_figures(ro, str(plots), prefix=tag, binding=binding)
    m = ro.margins
    summary = jsonable(
        rollout_summary(
            ro,
            sc.name,
            ro.trajectory.kind,
            ro.trajectory.duration,
            feasible=ro.feasible,
            margins=m.by_kind,
            binding=binding,
        )
    )
    return files + write_page(rollout_page(summary, ro), plots, summary)
