"""``dualarm robustness``: Monte Carlo of one motion over the scenario's uncertainty set."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from dualarm.cli.common import (
    EXIT_CODES,
    DebugOpt,
    ScenarioOpt,
    app,
    check_kind,
    format_plant,
    guarded,
)
from dualarm.cli.output import say
from dualarm.names import KindName


@app.command(epilog=EXIT_CODES)
@guarded
def robustness(
    duration: Annotated[
        float | None, typer.Option("--duration", "-T", help="Motion time T_f in seconds.")
    ] = None,
    trajectory_name: Annotated[
        KindName | None,
        typer.Option(
            "--trajectory",
            "-t",
            help="Trajectory kind with --duration: cubic, quintic (default), topp, spline, free.",
        ),
    ] = None,
    plan: Annotated[
        Path | None,
        typer.Option(
            "--plan",
            help="Re-check a plan as it is: the CSV of optimize --export / simulate --export "
            "(a robust plan included), or any reference file of simulate --reference.",
        ),
    ] = None,
    from_json: Annotated[
        Path | None,
        typer.Option(
            "--from",
            help="Re-check the reference of an optimize --json result (cubic and quintic: "
            "the JSON carries their coefficients; other kinds: use --plan).",
        ),
    ] = None,
    scenario: ScenarioOpt = "paper",
    samples: Annotated[
        int | None,
        typer.Option(
            "--samples", "-n", help="Plants to sample (default: the set's validation count M)."
        ),
    ] = None,
    seed: Annotated[
        int | None,
        typer.Option("--seed", help="Seed of the samples (default: the set's seed)."),
    ] = None,
    json_path: Annotated[Path | None, typer.Option("--json", help="Write the result JSON.")] = None,
    plots: Annotated[
        Path | None,
        typer.Option(
            "--plots",
            help="Write the torque envelope and margin histograms into DIR, and "
            "DIR/index.html: one page with the table and interactive plots, works offline "
            "(plotly.min.js beside it), numbers as in DIR/summary.json; its file:// address "
            "is printed.",
        ),
    ] = None,
    debug: DebugOpt = False,
) -> None:
    """Run one motion on plants sampled from the scenario's uncertainty set (by default the M
    plants of its validation stream: those `optimize --robust` validates on, independent of its
    training plants) and print the violation rate with its Clopper-Pearson interval at the
    set's confidence, the quantiles of each margin and the worst samples with their plant
    values. Exit 0 when every sample stays inside the limits, 1 when some sample breaks one, 2
    on bad input (a scenario without an uncertainty section included).

    cubic/quintic: the polynomial of duration T; topp, spline, free: the kind's optimised
    nominal reference stretched in time to T, as in simulate. A robust topp or spline plan has
    a shape of its own: re-check it as it is with --plan FILE.csv (its exported plan).
    """
    import dataclasses

    import numpy as np

    from dualarm.cli.progress_display import spinner, work_progress
    from dualarm.errors import DualArmError
    from dualarm.plan.optimize import reference_for
    from dualarm.plan.robust.montecarlo import monte_carlo
    from dualarm.plan.robust.plants import require_uncertainty
    from dualarm.report.export import write_json_atomic
    from dualarm.scenario import load_scenario
    from dualarm.uncertainty import MAX_SAMPLES, samples_estimate

    options = (("--duration", duration), ("--plan", plan), ("--from", from_json))
    given = [o for o, v in options if v is not None]
    if len(given) != 1:
        raise DualArmError(
            "give exactly one of --duration T, --plan FILE.csv or --from RESULT.json"
            + (f" (got {' and '.join(given)})" if given else "")
        )
    if trajectory_name is not None and duration is None:
        raise DualArmError(
            f"--trajectory names a kind for --duration: leave it out with {given[0]}"
        )
    trajectory = str(trajectory_name or KindName.QUINTIC)  # plain text from here on
    check_kind(trajectory)
    sc = load_scenario(scenario)
    spec = require_uncertainty(sc, "dualarm robustness")
    if samples is not None and samples < 1:
        raise DualArmError(f"--samples must be >= 1, got {samples}")
    if samples is not None and samples > MAX_SAMPLES:
        raise DualArmError(
            f"--samples must be at most {MAX_SAMPLES:,} (the cap), got {samples_estimate(samples)}"
        )
    if seed is not None:
        if seed < 0:
            raise DualArmError(f"--seed must be >= 0, got {seed}")
        sc = sc.replace(uncertainty=dataclasses.replace(spec, seed=seed))
    if duration is not None:
        if not (np.isfinite(duration) and duration > 0):
            raise DualArmError(f"--duration must be a finite number > 0 s, got {duration:g}")
        with spinner(f"{sc.name} {trajectory}: the reference lasting {duration:g} s"):
            tr = reference_for(sc, trajectory, duration)
    else:
        tr, trajectory = _given_motion(sc, plan, from_json)
    with work_progress():
        mc = monte_carlo(
            sc, tr, samples, kind=trajectory, envelope=plots is not None, label="plants"
        )
    # files first: a closed stdout (a pager, `| head`) must not lose them
    if json_path:
        write_json_atomic(json_path, mc.to_dict())
    figures = _figures(sc, tr, mc, plots) if plots else []
    _print(mc)
    if figures:
        say(f"  figures: {', '.join(Path(f).name for f in figures[:-3])} in {plots}")
        say(f"  report: {_uri(figures[-2])}")
    if mc.violations:
        raise typer.Exit(1)


def _given_motion(sc: Any, plan: Path | None, from_json: Path | None) -> tuple[Any, str]:
    """(the reference, its label) of --plan or --from."""
    import numpy as np

    from dualarm.trajectory.reference_file import check_start, reference_fit
    from dualarm.trajectory.result_file import result_trajectory

    if plan is not None:
        tr, fit = reference_fit(plan, sc)
        if fit.note:
            typer.echo(fit.note, err=True)
        return tr, "plan"
    assert from_json is not None, "one of --plan and --from is given"
    tr, kind = result_trajectory(from_json)
    z0 = tr.evaluate(np.array([tr.t0]))[0][0]
    check_start(f"{from_json}", dict(zip(("x", "y", "theta"), z0, strict=True)), sc)
    return tr, kind


def _print(mc: Any) -> None:
    lo, hi = mc.interval
    say(
        f"{mc.scenario} {mc.trajectory} T_f = {mc.duration:g} s on {mc.samples} sampled plants "
        f"(seed {mc.seed}): {mc.violations} violate a limit, rate {mc.rate:.4g}, "
        f"{100 * mc.confidence:g} % interval [{lo:.4g}, {hi:.4g}]"
    )
    q = mc.quantiles()
    cols = ["0", "0.01", "0.05", "0.5", "1"]
    say("  margin quantiles  " + "".join(f"{c:>11s}" for c in ["min", *cols[1:-1], "max"]))
    for kind, row in q.items():
        say(f"  {kind:16s}  " + "".join(f"{row[c]:11.5f}" for c in cols))
    say("  worst samples:")
    for w in mc.worst_samples():
        b = w["binding"]
        what = (
            f"{b['kind']} of arm {b['arm']} joint {b['joint']} at t = {b['time']:.4g} s"
            if b
            else w["reason"]
        )
        plant = format_plant(w["plant"])
        say(f"    #{w['index']:<5d} margin {w['margin']: .5f}  {what}  [{plant}]")


def _figures(sc: Any, tr: Any, mc: Any, out: Path) -> list[Any]:
    """The figures into ``out``, then summary.json, index.html and plotly.min.js (the last
    three of the paths returned)."""
    from dualarm.report.export import ensure_dir, jsonable
    from dualarm.report.page_sections import monte_carlo_page, write_page
    from dualarm.study.robust_rows import envelope_figures

    ensure_dir(out)
    charts: list[Any] = []
    files = envelope_figures(
        sc,
        tr,
        mc.envelope,
        mc.by_kind,
        mc.samples,
        out,
        f"{sc.name}_{mc.trajectory}_",
        f"{sc.name} {mc.trajectory}, $T_f$ = {mc.duration:.4g} s",
        plants=f"{mc.samples} sampled plants",
        charts=charts,
    )
    summary = jsonable(mc.to_dict())
    return [*files, *write_page(monte_carlo_page(summary, charts), out, summary)]


def _uri(path: Any) -> str:
    from dualarm.report.page import file_uri

    return file_uri(path)
