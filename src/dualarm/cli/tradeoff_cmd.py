"""``dualarm tradeoff``: the front of time against energy, losses or jerk (DESIGN §14)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from dualarm.cli.common import EXIT_CODES, DebugOpt, ScenarioOpt, app, check_kind, guarded
from dualarm.cli.output import say
from dualarm.errors import DualArmError
from dualarm.names import KindName


def parse_durations(text: str) -> list[float]:
    """``T1,T2,...`` [s] as floats; DualArmError (bad input) naming the bad entry."""
    out = []
    for part in text.split(","):
        try:
            v = float(part)
        except ValueError:
            raise DualArmError(f"--durations must be numbers T1,T2,... [s], got {part!r}") from None
        if not (v == v and v > 0 and v != float("inf")):
            raise DualArmError(f"--durations must be finite and > 0 s, got {part!r}")
        out.append(v)
    return out


def parse_span(text: str) -> tuple[float, float, int]:
    """``LO:HI:N`` (multiples of T*) as (lo, hi, n); DualArmError (bad input) otherwise."""
    from dualarm.plan.tradeoff.front import check_span

    parts = text.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise DualArmError(
            f"--span must be LO:HI:N (multiples of T*, N points), e.g. 1.0:1.5:11, got {text!r}"
        ) from None
    return check_span((lo, hi, n))


@app.command(epilog=EXIT_CODES)
@guarded
def tradeoff(
    trajectory_name: Annotated[
        KindName,
        typer.Option(
            "--trajectory",
            "-t",
            help="Trajectory kind: cubic, quintic, topp or spline (T* is its own closed-loop "
            "minimum; the motions at each duration are spline time laws along the straight "
            "path), or free (the free-path OCP with T fixed and the objective as its cost).",
        ),
    ] = KindName.SPLINE,
    objective: Annotated[
        str,
        typer.Option(
            "--objective",
            help="What to minimise at each duration: energy (positive mechanical work "
            "[J]), losses (∫Σ(τ/τmax)² dt [s]) or jerk (∫Σ q⃛² dt [rad² s⁻⁵]).",
        ),
    ] = "energy",
    durations: Annotated[
        str | None,
        typer.Option("--durations", help="Durations T1,T2,... [s], none below T*."),
    ] = None,
    span: Annotated[
        str | None,
        typer.Option(
            "--span", help="LO:HI:N: N durations from LO T* to HI T* (default 1.0:1.5:11)."
        ),
    ] = None,
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Output directory (front.csv/.parquet/.png).")
    ] = Path("tradeoff"),
    json_path: Annotated[Path | None, typer.Option("--json", help="Write the front JSON.")] = None,
    budget: Annotated[
        int | None,
        typer.Option(
            "--budget",
            help="CMA-ES closed-loop runs per duration (default 150; not used by -t free).",
        ),
    ] = None,
    compare: Annotated[
        bool,
        typer.Option(
            "--compare/--no-compare",
            help="Also run the multi-objective search (pymoo NSGA-II over the spline's control "
            "points and T) with the same number of closed-loop runs, and report both fronts' "
            "hypervolume.",
        ),
    ] = False,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of every search.")] = 0,
    scenario: ScenarioOpt = "paper",
    debug: DebugOpt = False,
) -> None:
    """For each duration from the kind's minimum T* upward, the motion of that duration that
    minimises the objective, every one run on the closed loop and feasible (margins of eq. 19
    >= 0), against the naive alternative: the time-optimal motion stretched to the same
    duration (always a candidate, so the saving is never negative). Writes OUT/front.csv,
    OUT/front.parquet (one row per duration: duration, objective, value, energy, losses,
    jerk, feasible, saving_vs_stretched, method, ...) and OUT/front.png (the objective against
    T_f, T* marked)."""
    from dualarm.cli.checks import check_outputs, check_statics
    from dualarm.plan.tradeoff.front import (
        POINT_BUDGET,
        check_objective,
        check_tradeoff_kind,
        tradeoff_front,
    )
    from dualarm.report.export import write_json_atomic
    from dualarm.report.tradeoff_front import front_figure, write_front_table
    from dualarm.scenario import load_scenario

    trajectory = str(trajectory_name)  # plain text from here on (the front's rows and files)
    check_kind(trajectory)
    check_tradeoff_kind(trajectory)
    check_objective(objective)
    if compare and trajectory == "free":
        raise DualArmError("--compare searches spline time laws: it is not for -t free")
    if durations is not None and span is not None:
        raise DualArmError("give --durations or --span, not both")
    Ts = parse_durations(durations) if durations is not None else None
    sp = parse_span(span) if span is not None else None
    if budget is not None and budget < 0:
        raise DualArmError(f"--budget must be >= 0, got {budget}")
    check_outputs(json_path, plots=out)
    sc = load_scenario(scenario)
    check_statics(sc, trajectory)

    def tell(p: Any) -> None:
        flag = "" if p.feasible else "  INFEASIBLE"
        say(
            f"  T_f = {p.duration:.5g} s: {objective} = {p.value:.6g} "
            f"(stretched {p.naive.value(objective):.6g}, saving "
            f"{100 * p.saving_vs_stretched:.2f} %, {p.method}){flag}"
        )

    front = tradeoff_front(
        sc, trajectory, objective, durations=Ts, span=sp, seed=seed,
        budget=POINT_BUDGET if budget is None else budget, callback=tell,
    )  # fmt: skip
    other = None
    if compare:
        from dualarm.plan.tradeoff.pareto_search import compare_with_pareto_search

        front = compare_with_pareto_search(sc, front, seed=seed)
        other = front.extra["pareto_search"]["front"]
    files = write_front_table(front.rows(), out)
    title = f"{sc.name}, {trajectory}: {objective} against duration"
    files.append(Path(front_figure(front.rows(), out / "front.png", t_star=front.t_star,
                                   title=title, other=other)))  # fmt: skip
    if json_path:
        write_json_atomic(json_path, front.to_dict())
    n_dom = sum(p.dominated for p in front.points)
    say(
        f"{sc.name} {trajectory} {objective}: T* = {front.t_star:.6g} s, {len(front.points)} "
        f"durations, {front.rollouts} closed-loop runs, {front.wall_time:.1f} s"
        + (f"; {n_dom} dominated" if n_dom else "")
    )
    if compare:
        c = front.extra["pareto_search"]
        say(
            f"  hypervolume: epsilon-constraint {c['hypervolume_epsilon']:.4f}, "
            f"{c['method']} {c['hypervolume_search']:.4f} ({c['rollouts']} closed-loop runs each)"
            f"; read at the same durations {c['hypervolume_search_at_durations']:.4f} (lower at "
            f"{c['search_lower_at']}, epsilon lower at {c['epsilon_lower_at']} of "
            f"{len(front.points)})"
        )
    for f in files:
        say(f"  wrote {f}")
