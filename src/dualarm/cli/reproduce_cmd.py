"""``dualarm reproduce``: the paper's study end to end."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from dualarm.cli.common import (
    EXIT_CODES,
    DebugOpt,
    app,
    guarded,
)
from dualarm.cli.output import print_table, say
from dualarm.errors import DualArmError

KindsOpt = Annotated[
    str,
    typer.Option(
        "--kinds",
        "-k",
        help="Comma-separated trajectory kinds, or 'all' (default: every kind whose planner "
        "is installed). cubic/quintic: the paper's table; topp, spline, free: the table of "
        "the fastest kinds. 'cubic,quintic' is the paper's study alone (spline's search "
        "takes most of the extra minute).",
    ),
]
RobustRowsOpt = Annotated[
    bool,
    typer.Option(
        "--robust/--no-robust",
        help="Add the robust rows: the robust plans of quintic and topp (those of them "
        "in --kinds) on 'uncertain' (N = 300 plants, validated on 1000; about 30 s), or on "
        "each --scenario that has an uncertainty section.",
    ),
]
DistributionRowsOpt = Annotated[
    bool,
    typer.Option(
        "--distribution/--no-distribution",
        help="Add the load-distribution rows: the straight-path bound, the quintic "
        "(closed-loop bisection) and topp of each scenario under the paper's E⁺ split "
        "(min_norm) and under the optimal internal wrench, with the torques of both and the "
        "contact wrenches of the optimal one (about 20 s a scenario; those of quintic and "
        "topp that are in --kinds).",
    ),
]


@app.command(epilog=EXIT_CODES)
@guarded
def reproduce(
    out: Annotated[
        Path,
        typer.Option(
            "--out",
            "-o",
            help="Output directory: new, empty, or one an earlier reproduce wrote (its files "
            "are replaced); two runs into one directory at once are refused. DIR/index.html "
            "is the study on one page (tables, interactive plots; works offline with "
            "DIR/plotly.min.js beside it); its file:// address is printed.",
        ),
    ] = Path("out"),
    seed: Annotated[
        int, typer.Option("--seed", min=0, help="Seed of the GA and CMA-ES (an integer >= 0).")
    ] = 0,
    scenario: Annotated[
        list[str] | None,
        typer.Option("--scenario", "-s", help="Scenario(s) to run (default: paper and realistic)."),
    ] = None,
    kinds: KindsOpt = "all",
    robust: RobustRowsOpt = True,
    distribution: DistributionRowsOpt = True,
    debug: DebugOpt = False,
) -> None:
    """The paper's study end to end: cubic and quintic, GA (closed loop, the paper's settings),
    bisection (closed loop) and the exact open-loop optimum, on paper and realistic; one table,
    a summary JSON, the polynomials, the figures of the paper's Fig. 4-21 and GA convergence.
    Then the fastest kinds (topp, spline, free), each closed-loop verified, in a second table
    beside the quintic, the straight-path bound and the free OCP's optimum (discretised, about
    1 % above the true free-path optimum: not a bound), with the phase plane
    and the torques of the fastest verified motion. The paper's own T_f is shown beside the
    scenarios that model the paper's robot and task. The robust rows (--no-robust leaves them
    out): the shortest T_f feasible on every plant sampled from the uncertainty set of
    'uncertain', its certified epsilon and its validation on fresh plants, with the torque
    envelope and margin histograms. The load-distribution rows (--no-distribution leaves them
    out): quintic and topp with the internal wrench free against the paper's split."""
    import time

    from dualarm.cli.progress_display import spinner
    from dualarm.report.outdir import claim_output_dir
    from dualarm.scenario import load_scenario
    from dualarm.sim import warm_up
    from dualarm.study import (
        distribution_table,
        fast_table,
        robust_table,
        study_table,
        write_study,
    )
    from dualarm.version import __version__

    chosen = _kinds(kinds)
    names = scenario or ["paper", "realistic"]
    loaded = [load_scenario(s) for s in names]  # every scenario checked before any work
    uncertain = []
    if robust:  # the robust rows: 'uncertain', or the given scenarios with [uncertainty]
        pool = loaded if scenario else [load_scenario("uncertain")]
        uncertain = [sc for sc in pool if sc.uncertainty is not None]
        without = [sc.name for sc in pool if sc.uncertainty is None]
        if without:  # said first: the run is long, the missing rows should not surprise
            say(
                f"dualarm: note: no robust rows for {', '.join(without)}: "
                f"{'it has' if len(without) == 1 else 'they have'} no [uncertainty] section "
                "(try --scenario uncertain)",
                err=True,
            )
    with claim_output_dir(out) as target:
        t0 = time.perf_counter()
        with spinner("compiling the simulator (once per installation) ..."):
            compile_s = warm_up(loaded[0])
        cases, fast, dist = [], [], []
        for sc in loaded:
            c, f = _scenario(sc, chosen, seed)
            cases += c
            fast += f
            if distribution:
                dist += _distribution_case(sc, chosen, c, f)
        robust_cases = _robust_cases(uncertain, chosen)
        meta = {
            "compile_wall_time": compile_s,
            "seed": seed,
            "version": __version__,
            "scenarios": names,
            "kinds": list(chosen),
            "wall_time": time.perf_counter() - t0,
        }
        files = write_study(cases, target.path, meta, fast, robust_cases, dist)
        target.finish(files, {"command": "reproduce", "seed": seed, "scenarios": names})
    if cases:
        print_table(study_table(cases))
    if fast:
        print_table(fast_table(fast))
    if robust_cases:
        print_table(robust_table(robust_cases))
    if dist:
        print_table(distribution_table(dist))
    from dualarm.report.page import PAGE, file_uri

    say(
        f"wrote {len(files)} files into {out}/ (summary.json, summary.md, polynomials.txt, "
        f"figures, index.html) in {meta['wall_time']:.1f} s"
    )
    say(f"report: {file_uri(out / PAGE)}")


def _robust_cases(scenarios: list[Any], chosen: tuple[str, ...]) -> list[Any]:
    """The robust row of each scenario (which has an [uncertainty] section) and each chosen
    robust kind."""
    from dualarm.cli.progress_display import spinner
    from dualarm.study import ROBUST_KINDS, run_robust_case

    cases = []
    for sc in scenarios:
        for kind in (k for k in ROBUST_KINDS if k in chosen):
            n = sc.uncertainty.samples
            with spinner(f"{sc.name} {kind}: robust plan on {n} plants ..."):
                cases.append(run_robust_case(sc, kind))
    return cases


def _distribution_case(sc: Any, chosen: tuple[str, ...], cases: list, fast: list) -> list:
    """The scenario's load-distribution row (0 or 1), reusing the study's min_norm answers."""
    from dualarm.cli.progress_display import spinner
    from dualarm.study import DISTRIBUTION_KINDS, run_distribution_case

    kinds = tuple(k for k in DISTRIBUTION_KINDS if k in chosen)
    if not kinds:
        return []
    given: dict[str, Any] = {}
    bound = None
    if sc.controller.load_distribution == "min_norm":
        given = {c.kind: c.bisect for c in cases if c.kind in kinds}
        for f in fast:
            given.update({k: r for k, r in f.results.items() if k in kinds})
            bound = float(f.bound["duration"])
    with spinner(f"{sc.name}: quintic and topp under both load distributions ..."):
        return [run_distribution_case(sc, kinds, min_norm=given, min_norm_bound=bound)]


def _scenario(sc: Any, chosen: tuple[str, ...], seed: int) -> tuple[list, list]:
    """One scenario's cases: the paper's (cubic, quintic) and the fastest kinds' (0 or 1)."""
    from dualarm.cli.progress_display import spinner
    from dualarm.plan.path.toppra_bound import time_optimal_bound
    from dualarm.sim import ClosedLoop
    from dualarm.study import FAST_KINDS, bound_summary, run_case, run_fast_case

    closed_loop = ClosedLoop(sc)
    with spinner(f"{sc.name}: time-optimal bound ..."):
        b = time_optimal_bound(sc, closed_loop=closed_loop)
        bound = bound_summary(sc, closed_loop, b)
    cases = []
    for kind in (k for k in ("cubic", "quintic") if k in chosen):
        with spinner(f"{sc.name} {kind}: GA, bisection, exact ..."):
            cases.append(run_case(sc, kind, seed, closed_loop=closed_loop, bound=bound))
    fast_kinds = [k for k in FAST_KINDS if k in chosen]
    if not fast_kinds:
        return cases, []
    with spinner(f"{sc.name}: the fastest kinds ({', '.join(fast_kinds)}) ..."):
        fast = run_fast_case(
            sc,
            fast_kinds,
            seed,
            closed_loop=closed_loop,
            bound=b,
            bound_summary=bound,
            polynomials={c.kind: c.bisect for c in cases},
        )
    return cases, [fast]


def _kinds(text: str) -> tuple[str, ...]:
    """The kinds of ``--kinds`` in the registry's order; bad input names an unknown one."""
    from dualarm.plan.kinds.registry import KINDS, get_kind

    if text.strip() == "all":
        return tuple(KINDS)
    asked = [k.strip() for k in text.split(",") if k.strip()]
    if not asked:
        raise DualArmError("--kinds needs at least one kind (or 'all')")
    for k in asked:
        try:
            get_kind(k)
        except DualArmError:
            raise DualArmError(f"--kinds: unknown kind {k!r} (kinds: {', '.join(KINDS)})") from None
    return tuple(k for k in KINDS if k in asked)
