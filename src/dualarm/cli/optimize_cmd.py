"""``dualarm optimize``: the shortest feasible T_f of any trajectory kind (GA, bisection, the exact
formula, or the kind's own search)."""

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
    TorqueScaleOpt,
    VelocityScaleOpt,
    app,
    check_kind,
    file_tag,
    format_plant,
    guarded,
    plain,
)
from dualarm.cli.output import say
from dualarm.errors import DualArmError, InfeasibleError
from dualarm.names import KindName, Loop, Method

MethodOpt = Annotated[
    Method | None,
    typer.Option(
        "--method",
        "-m",
        help="cubic/quintic: ga (default), bisect or exact; topp: lp; spline: cmaes; "
        "free: ocp. Default: the kind's own.",
    ),
]
LoopOpt = Annotated[
    Loop | None,
    typer.Option(
        "--loop",
        help="closed (controller in the loop; default, and the only loop of topp, spline "
        "and free) or open (inverse dynamics; the only loop of exact).",
    ),
]
SeedOpt = Annotated[
    int, typer.Option("--seed", min=0, help="Seed of the GA and of CMA-ES (an integer >= 0).")
]
BudgetOpt = Annotated[
    int | None,
    typer.Option(
        "--budget",
        help="spline: candidates the CMA-ES may evaluate, one closed-loop rollout each "
        "(default 3000).",
    ),
]
ObjectiveOpt = Annotated[
    str,
    typer.Option(
        "--objective",
        help="time (default: the shortest T_f) or time+jerk: minimise T_f + w ∫Σ q⃛² dt, the "
        "weighted sum of the paper's ref. [12], a point of the time-jerk front (spline only; "
        "give --weight).",
    ),
]
WeightOpt = Annotated[
    float | None,
    typer.Option("--weight", help="w of --objective time+jerk [s per rad² s⁻⁵], e.g. 1e-4."),
]
PlotsOpt = Annotated[
    Path | None,
    typer.Option(
        "--plots",
        help="Write figures into DIR (with --robust also the torque envelope over the "
        "training plants and their margin histograms), and DIR/index.html: one page with "
        "the plan's table and interactive plots, works offline (plotly.min.js beside it), "
        "numbers as in DIR/summary.json; its file:// address is printed.",
    ),
]
RobustOpt = Annotated[
    bool,
    typer.Option(
        "--robust",
        help="The shortest T_f feasible on all N plants sampled from the scenario's "
        "uncertainty set, with the certified violation probability epsilon and a "
        "validation on M fresh plants (closed loop; cubic/quintic by bisect or ga; topp "
        "and spline: a shape learned on the hardest of an independent shaping draw, "
        "stretched in time until it holds on all N).",
    ),
]


@app.command(epilog=EXIT_CODES)
@guarded
def optimize(
    trajectory_name: KindOpt = KindName.QUINTIC,
    method_name: MethodOpt = None,
    loop_name: LoopOpt = None,
    seed: SeedOpt = 0,
    budget: BudgetOpt = None,
    scenario: ScenarioOpt = "paper",
    json_path: Annotated[Path | None, typer.Option("--json", help="Write the result JSON.")] = None,
    plots: PlotsOpt = None,
    export: ExportOpt = None,
    rate: RateOpt = None,
    robust: RobustOpt = False,
    objective: ObjectiveOpt = "time",
    weight: WeightOpt = None,
    torque_scale: TorqueScaleOpt = 1.0,
    velocity_scale: VelocityScaleOpt = 1.0,
    debug: DebugOpt = False,
) -> None:
    """Find the shortest feasible motion time T_f (eq. 18) under the limits of eq. 19; exits 1
    when no duration inside optimizer.duration_bounds is feasible. topp, spline and free are
    always verified on the closed loop: their answer is feasible and a 1e-5 relative time
    stretch faster is not; their JSON has "coefficients": null and a "details" object (the
    kind's own description). With --robust the answer must hold on every one of the N plants
    sampled from the scenario's uncertainty section (try --scenario uncertain); the JSON adds
    "robust": epsilon = 1 - (1 - confidence)^(1/N), so that P(violation probability >
    epsilon) <= 1 - confidence, the binding sample, and the violation count, rate and
    Clopper-Pearson interval on M fresh plants. A scenario without an uncertainty section,
    --method exact, --loop open or a kind without a robust planner is bad input (exit 2) with
    --robust. --objective time+jerk --weight w minimises T_f + w times the joint jerk (spline,
    closed loop): one point of the front of dualarm tradeoff --objective jerk. The JSON's
    "measures" are the answer's time, energy, losses and jerk on the closed loop.
    --torque-scale s (and --velocity-scale) plans for the scenario with s x the limits and
    reports the answer against both: the JSON adds "limits_scale" and "full_limits" (margins,
    feasibility and binding constraint on the closed loop with the full limits)."""
    import numpy as np

    from dualarm.cli.checks import check_outputs, check_statics
    from dualarm.plan.limits_scale import (
        check_scale,
        full_limits_check,
        limits_scale_dict,
        scaled_scenario,
    )
    from dualarm.report.export import write_json_atomic
    from dualarm.report.plan_export import write_plan_csv
    from dualarm.scenario import load_scenario

    # plain text from here on (names, labels, files); typer has checked each is a choice
    trajectory, method, loop = str(trajectory_name), plain(method_name), plain(loop_name)
    check_kind(trajectory, method)
    if budget is not None and budget < 1:
        raise DualArmError(f"--budget must be >= 1, got {budget}")
    if rate is not None and not (np.isfinite(rate) and rate > 0):
        raise DualArmError(f"--rate must be a finite number > 0 Hz, got {rate:g}")
    options = {"budget": budget} if budget is not None else None
    _check_objective(objective, weight, trajectory, robust)
    check_scale("--torque-scale", torque_scale)
    check_scale("--velocity-scale", velocity_scale)
    check_outputs(json_path, export, plots=plots)
    full = load_scenario(scenario)
    sc = scaled_scenario(full, torque_scale, velocity_scale)
    check_statics(sc, trajectory)
    if objective == "time+jerk":
        from dualarm.plan.tradeoff.weighted import BUDGET, weighted_time_jerk

        assert weight is not None
        import dataclasses

        from dualarm.plan.noise_note import noise_notes

        res = weighted_time_jerk(sc, weight, seed=seed, budget=budget or BUDGET)
        res = dataclasses.replace(res, notes=res.notes + noise_notes(sc, res.loop, False))
    else:
        try:
            res = _run_with_progress(sc, trajectory, method, loop, seed, options, robust)
        except InfeasibleError as exc:
            if json_path and exc.details:  # why, as data (e.g. the robust plants that fail)
                write_json_atomic(json_path, {"error": str(exc), "exit_code": 1, **exc.details})
            raise
    for n in res.notes:
        if n.startswith("warning: "):
            say(f"dualarm: {n}", err=True)
    doc = res.to_dict()
    full_check = None
    if sc is not full:
        full_check = full_limits_check(full, res.reference)
        doc["limits_scale"] = limits_scale_dict(torque_scale, velocity_scale)
        doc["full_limits"] = {k: v for k, v in full_check.items() if k != "binding_text"}
    # files first: a closed stdout (a pager, `| head`) must not lose them
    if json_path:
        write_json_atomic(json_path, doc)
    if export:
        write_plan_csv(export, res.plan(rate))
    page = None
    if plots:
        page = _result_figures(sc, res, plots, prefix=file_tag(sc.name, trajectory, res.method))
    evals = res.evaluations
    say(
        f"{sc.name} {trajectory} {res.method} ({res.loop} loop{', robust' if robust else ''}): "
        f"T_f = {res.duration:.7g} s  "
        f"[{evals} evaluation{'' if evals == 1 else 's'}, {res.wall_time:.2f} s]"
    )
    if res.binding:
        say(f"  binding: {res.binding.describe()}")
    d = res.details
    if "ratio_to_bound" in d:
        say(
            f"  {d['ratio_to_bound']:.4f} x the time-optimal bound along the straight path "
            f"({d['bound_duration']:.6g} s, open loop)"
        )
    if "free_path_bound" in d:
        from dualarm.study.fastest import FREE_OCP_ACCURACY

        say(f"  free-path OCP optimum: {d['free_path_bound']:.6g} s ({FREE_OCP_ACCURACY})")
    if "weight" in d:
        say(
            f"  time+jerk: jerk = {d['jerk']:.6g} rad² s⁻⁵, cost T_f + w jerk = {d['cost']:.6g} "
            f"s (w = {d['weight']:g}); T* = {d['t_star']:.6g} s"
        )
    if full_check is not None:
        say(
            f"  planned to {torque_scale:g} x the torque and {velocity_scale:g} x the velocity "
            "limits; at the full limits: "
            + ", ".join(f"{k} margin {v:.4g}" for k, v in full_check["margins"].items())
            + f"; binding {full_check['binding_text']}"
        )
    if res.robust is not None:
        assert sc.uncertainty is not None  # a robust plan needs the [uncertainty] section
        _print_robust(res.robust, sc.uncertainty.keys + ("noise_seed",))
    for note in res.notes:
        say(f"  note: {note}")
    say("  " + res.polynomial_text().replace("\n", "\n  "))
    if export:
        say(f"  plan: {export}")
    if page is not None:
        say(f"  report: {_uri(page)}")


def _check_objective(objective: str, weight: float | None, kind: str, robust: bool) -> None:
    """Bad input (exit 2) unless the objective is time, or time+jerk with a weight >= 0 on the
    spline kind, not robust."""
    if objective not in ("time", "time+jerk"):
        raise DualArmError(f"--objective must be time or time+jerk, got {objective!r}")
    if objective == "time":
        if weight is not None:
            raise DualArmError("--weight goes with --objective time+jerk")
        return
    if weight is None or not (weight >= 0 and weight != float("inf")):
        raise DualArmError(f"--objective time+jerk needs --weight w >= 0 (finite), got {weight}")
    if kind != "spline" or robust:
        raise DualArmError(
            "--objective time+jerk is planned with the spline kind (-t spline), not robust"
        )


def _print_robust(r: Any, keys: tuple[str, ...]) -> None:
    say(
        f"  robust: feasible on all {r.samples} sampled plants; certified epsilon = "
        f"{r.epsilon:.4g} at confidence {r.confidence:g} (P(violation probability > epsilon) "
        f"<= {1 - r.confidence:.3g}); nominal T_f = "
        + (f"{r.nominal_duration:.7g} s" if r.nominal_duration is not None else "infeasible")
    )
    say(f"  binding sample #{r.binding_index}: {format_plant(r.binding_sample, keys)}")
    v = r.validation
    if v is not None:
        say(
            f"  validation on {v['samples']} fresh plants: {v['violations']} violate, rate "
            f"{v['rate']:.4g}, {100 * v['confidence']:g} % interval "
            f"[{v['interval'][0]:.4g}, {v['interval'][1]:.4g}]"
            + ("  ABOVE epsilon" if v["above_epsilon"] else "")
        )


def _run_with_progress(
    sc: Any,
    trajectory: str,
    method: str | None,
    loop: str | None,
    seed: int,
    options: Any,
    robust: bool = False,
) -> Any:
    """The search, with transient progress on stderr (a terminal only): GA generations,
    CMA-ES evaluations out of the budget, bisection rounds (not the robust one, which bisects
    the brackets of its rounds), and the steps the planners tell of (robust rounds, plants,
    validation, closed-loop verification of topp, spline and free)."""
    from dualarm.cli.progress_display import search_progress, spinner
    from dualarm.plan.kinds.registry import get_kind
    from dualarm.plan.kinds.spline import BUDGET
    from dualarm.plan.optimize import optimize as run_opt
    from dualarm.plan.search.duration_search import bisect_rounds

    label = method or get_kind(trajectory).default_method
    if label == "ga":
        total, unit = sc.optimizer.max_generations + 1, "generations"
    elif label == "cmaes":
        total, unit = (options or {}).get("budget", BUDGET), "evaluations"
    elif label == "bisect" and not robust:
        lo, hi = sc.optimizer.duration_bounds
        total, unit = bisect_rounds(lo, hi, 1e-6), "rounds"
    else:
        text = f"{label} {sc.name} {trajectory}{' robust' if robust else ''}"
        with spinner(text):
            return run_opt(sc, trajectory, method, loop, seed, options=options, robust=robust)
    with search_progress(f"{label} {sc.name} {trajectory}", unit, total) as cb:
        return run_opt(
            sc, trajectory, method, loop, seed, callback=cb, options=options, robust=robust
        )


def _result_figures(sc: Any, res: Any, out: Path, prefix: str = "") -> Path:
    """The figures of a plan into ``out`` and its page (summary.json, index.html); returns the
    page's path."""
    from dualarm.plan.kinds.registry import METHOD_LABELS
    from dualarm.report.export import jsonable
    from dualarm.report.figures import convergence_figure, rollout_figures
    from dualarm.report.page_sections import plan_page, write_page
    from dualarm.sim.simulate import simulate as run_sim

    ro = run_sim(sc, res.reference)
    files = rollout_figures(
        ro, str(out), prefix=prefix, binding=res.binding.to_dict() if res.binding else None
    )
    if res.history:
        label = METHOD_LABELS.get(res.method, res.method)
        path = out / f"{prefix}{res.method}_convergence.png"
        convergence_figure(
            res.history, path, title=f"{label} convergence: {sc.name} {res.trajectory}"
        )
        files.append(str(path))
    charts: list[Any] = []
    if res.robust is not None:
        from dualarm.study.robust_rows import robust_figures

        files += robust_figures(sc, res, out, prefix, charts)
    summary = jsonable(res.to_dict())
    label = METHOD_LABELS.get(res.method, res.method)
    page = plan_page(summary, ro, res.history, charts, method_label=label)
    return write_page(page, out, summary)[1]


def _uri(path: Any) -> str:
    from dualarm.report.page import file_uri

    return file_uri(path)
