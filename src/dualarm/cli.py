"""Command line: ``dualarm`` (also ``python -m dualarm``).

Thin by design: parse, load the scenario, call the library, write outputs, map errors to exit
codes (0 success, 1 no feasible answer, 2 bad input, 130 interrupted). Errors are one line on
stderr; ``--debug`` shows the traceback.
"""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer

from dualarm.errors import DualArmError

app = typer.Typer(
    name="dualarm",
    help="Minimum-time trajectories for a cooperating dual-arm robot, checked on the closed loop "
    "of its own controller. Start with: dualarm reproduce",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
scenario_app = typer.Typer(help="Show or check scenario files.", no_args_is_help=True)
app.add_typer(scenario_app, name="scenario")

ScenarioOpt = Annotated[
    str,
    typer.Option(
        "--scenario", "-s", help="Built-in scenario name (paper, realistic) or a TOML path."
    ),
]
DebugOpt = Annotated[bool, typer.Option("--debug", help="Show tracebacks on errors.")]
KindOpt = Annotated[
    str, typer.Option("--trajectory", "-t", help="Reference polynomial: cubic or quintic.")
]


def _fail(message: str, code: int) -> None:
    one_line = " ".join(message.split())
    typer.echo(f"dualarm: error: {one_line}", err=True)
    raise typer.Exit(code)


def guarded(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Run a command turning errors into one line on stderr and the documented exit code."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        debug = bool(kwargs.get("debug", False))
        try:
            return fn(*args, **kwargs)
        except typer.Exit:
            raise
        except BrokenPipeError:
            # the reader of stdout went away (`| head`): the work is done, say nothing more
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115
            raise typer.Exit(0) from None
        except KeyboardInterrupt:
            typer.echo("dualarm: interrupted", err=True)
            raise typer.Exit(130) from None
        except DualArmError as exc:
            if debug:
                raise
            _fail(str(exc), exc.exit_code)
        except Exception as exc:
            if debug:
                raise
            _fail(
                f"internal error: {type(exc).__name__}: {exc} (rerun with --debug for the "
                "traceback)",
                3,
            )

    return wrapper


def _check_kind(kind: str) -> None:
    from dualarm.trajectory import KINDS

    if kind not in KINDS:
        raise DualArmError(f"--trajectory must be one of {', '.join(KINDS)}, got {kind!r}")


# ---- scenario ---------------------------------------------------------------------------------
@scenario_app.command("show")
@guarded
def scenario_show(
    name: Annotated[str, typer.Argument(help="Scenario name or TOML path.")] = "paper",
    scenario: Annotated[
        str | None, typer.Option("--scenario", "-s", help="Same as the argument.")
    ] = None,
    debug: DebugOpt = False,
) -> None:
    """Print the resolved scenario (every key, defaults filled in) as TOML."""
    from dualarm.scenario import dumps_scenario, load_scenario

    typer.echo(dumps_scenario(load_scenario(scenario or name)), nl=False)


@scenario_app.command("check")
@guarded
def scenario_check(
    path: Annotated[str, typer.Argument(help="Scenario name or TOML path to validate.")] = "paper",
    scenario: Annotated[
        str | None, typer.Option("--scenario", "-s", help="Same as the argument.")
    ] = None,
    debug: DebugOpt = False,
) -> None:
    """Validate a scenario: schema, values, and that the straight path from start to goal is
    reachable, away from singularities (exit 2 otherwise) and inside the joint limits (exit 1)."""
    from dualarm.plan.problem import check_path
    from dualarm.scenario import load_scenario

    sc = load_scenario(scenario or path)
    check_path(sc)
    typer.echo(f"{sc.source}: ok ({sc.name})")


# ---- simulate ---------------------------------------------------------------------------------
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
    debug: DebugOpt = False,
) -> None:
    """Simulate the closed loop (controller eq. 12 driving the plant) for one duration."""
    from dualarm import __version__
    from dualarm.plan.constraints import rollout_margins
    from dualarm.report.export import rollout_csv, write_json_atomic
    from dualarm.scenario import load_scenario
    from dualarm.sim.simulate import simulate as run_sim
    from dualarm.trajectory import task_trajectory

    _check_kind(trajectory)
    sc = load_scenario(scenario)
    tr = task_trajectory(sc, trajectory, duration)
    ro = run_sim(sc, tr, t_end=t_end)
    m = rollout_margins(ro)
    feasible = m.feasible
    b = m.binding if m.completed else None
    import numpy as np

    # files first: a closed stdout (a pager, `| head`) must not lose them
    if json_path:
        write_json_atomic(
            json_path,
            {
                "scenario": sc.name,
                "trajectory": trajectory,
                "duration": duration,
                "t_end": float(ro.t[-1]),
                "feasible": feasible,
                "status": ro.status,
                "coefficients": dict(
                    zip(("x", "y", "theta"), tr.coefficients.tolist(), strict=True)
                ),
                "binding": b.to_dict() if b else None,
                "margins": m.by_kind,
                "max_tracking_error": np.abs(ro.e_p).max(axis=0).tolist(),
                "max_abs_torque": np.abs(ro.tau).max(axis=0).tolist(),
                "grasp": ro.grasp_summary(),
                "version": __version__,
            },
        )
    if csv_path:
        rollout_csv(ro, csv_path)
    if plots:
        from dualarm.report.figures import rollout_figures

        figures = rollout_figures(ro, str(plots), binding=b.to_dict() if b else None)
    typer.echo(
        f"{sc.name} {trajectory} T_f = {duration:g} s: "
        f"{'feasible' if feasible else 'INFEASIBLE'} ({ro.status})"
    )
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
    if plots:
        typer.echo(f"  figures: {', '.join(Path(f).name for f in figures)} in {plots}")
    if not ro.completed:
        raise typer.Exit(1)


# ---- optimize ---------------------------------------------------------------------------------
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
    plots: Annotated[Path | None, typer.Option("--plots", help="Write figures into DIR.")] = None,
    debug: DebugOpt = False,
) -> None:
    """Find the shortest feasible motion time T_f (eq. 18) under the limits of eq. 19."""
    from dualarm.plan.optimize import METHODS
    from dualarm.plan.optimize import optimize as run_opt
    from dualarm.report.export import write_json_atomic
    from dualarm.scenario import load_scenario

    _check_kind(trajectory)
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
    typer.echo(
        f"{sc.name} {trajectory} {method} ({res.loop} loop): T_f = {res.duration:.7g} s  "
        f"[{res.evaluations} evaluations, {res.wall_time:.2f} s]"
    )
    if res.binding:
        typer.echo(f"  binding: {res.binding.describe()}")
    for n in res.notes:
        typer.echo(f"  note: {n}")
    typer.echo("  " + res.polynomial_text().replace("\n", "\n  "))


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


# ---- bound ------------------------------------------------------------------------------------
@app.command()
@guarded
def bound(
    scenario: ScenarioOpt = "paper",
    grid: Annotated[int, typer.Option("--grid", help="toppra grid points along the path.")] = 1000,
    json_path: Annotated[Path | None, typer.Option("--json", help="Write the result JSON.")] = None,
    closed: Annotated[
        bool, typer.Option("--closed/--no-closed", help="Also track it with the controller.")
    ] = True,
    debug: DebugOpt = False,
) -> None:
    """Time-optimal bound along the same straight path (toppra: joint torque and velocity
    limits, inverse dynamics): no time law on this path can be faster."""
    from dualarm.plan.bound import closed_loop_check, time_optimal_bound
    from dualarm.report.export import write_json_atomic
    from dualarm.scenario import load_scenario

    if grid < 10:
        raise DualArmError(f"--grid must be at least 10, got {grid}")
    sc = load_scenario(scenario)
    b = time_optimal_bound(sc, grid_points=grid)
    typer.echo(
        f"{sc.name}: time-optimal bound T = {b.duration:.6f} s  ({b.grid_points} grid "
        f"points, {b.wall_time:.2f} s)"
    )
    typer.echo(
        f"  open loop, fine re-check: max |τ|/τmax = {b.max_torque_ratio:.6f}, "
        f"max |q̇|/q̇max = {b.max_velocity_ratio:.4f}"
    )
    d = b.to_dict()
    if closed:
        chk = closed_loop_check(sc, b)
        typer.echo(
            f"  closed loop tracking it: max |τ|/τmax = {chk['max_torque_ratio']:.4f} "
            f"({chk['max_excess_percent']:+.2f} % over the limit)"
        )
        d["closed_loop"] = chk
    if json_path:
        write_json_atomic(json_path, {"scenario": sc.name, **d})


# ---- animate ----------------------------------------------------------------------------------
@app.command()
@guarded
def animate(
    trajectory: KindOpt = "quintic",
    duration: Annotated[
        float | None, typer.Option("--duration", "-T", help="Motion time T_f [s].")
    ] = None,
    optimal: Annotated[
        bool, typer.Option("--optimal", help="Use the closed-loop optimum (bisection) as T_f.")
    ] = False,
    out: Annotated[Path, typer.Option("--out", "-o", help="GIF file to write.")] = Path(
        "motion.gif"
    ),
    fps: Annotated[float, typer.Option("--fps", help="Frames per second of the GIF.")] = 25.0,
    snapshot: Annotated[
        Path | None, typer.Option("--snapshot", help="Also write a still PNG of several poses.")
    ] = None,
    scenario: ScenarioOpt = "paper",
    debug: DebugOpt = False,
) -> None:
    """Animate both arms carrying the box along the closed-loop motion (reference as a ghost)."""
    from dualarm.model import DualArmSystem
    from dualarm.plan.optimize import optimize as run_opt
    from dualarm.report.animation import animate as make_gif
    from dualarm.report.animation import snapshot_figure
    from dualarm.scenario import load_scenario
    from dualarm.sim.simulate import simulate as run_sim
    from dualarm.trajectory import task_trajectory

    _check_kind(trajectory)
    if (duration is None) == (not optimal):
        raise DualArmError("give exactly one of --duration T or --optimal")
    if not (fps > 0 and fps <= 100):
        raise DualArmError(f"--fps must be in (0, 100], got {fps}")
    if out.suffix.lower() != ".gif":
        raise DualArmError(f"--out must name a .gif file, got {out}")
    sc = load_scenario(scenario)
    if optimal:
        duration = run_opt(sc, trajectory, "bisect").duration
    assert duration is not None
    ro = run_sim(sc, task_trajectory(sc, trajectory, duration))
    system = DualArmSystem(sc)
    make_gif(system, ro, out, fps=fps)
    typer.echo(f"wrote {out} ({sc.name} {trajectory}, T_f = {duration:.6g} s)")
    if snapshot:
        snapshot_figure(system, ro, snapshot)
        typer.echo(f"wrote {snapshot}")


# ---- reproduce --------------------------------------------------------------------------------
@app.command()
@guarded
def reproduce(
    out: Annotated[Path, typer.Option("--out", "-o", help="Output directory.")] = Path("out"),
    seed: Annotated[int, typer.Option("--seed", help="GA seed.")] = 0,
    scenario: Annotated[
        list[str] | None,
        typer.Option("--scenario", "-s", help="Scenario(s) to run (default: paper and realistic)."),
    ] = None,
    debug: DebugOpt = False,
) -> None:
    """The paper's study end to end: cubic and quintic, GA (closed loop, the paper's settings),
    bisection (closed loop) and the exact open-loop optimum, on paper and realistic; one table,
    a summary JSON, the polynomials, the figures of the paper's Fig. 4-21 and GA convergence."""
    import time

    from rich.console import Console

    from dualarm import __version__
    from dualarm.report.export import ensure_dir
    from dualarm.report.study import study_table, write_study
    from dualarm.scenario import load_scenario
    from dualarm.sim.simulate import warm_up
    from dualarm.study import run_case

    names = scenario or ["paper", "realistic"]
    loaded = [load_scenario(s) for s in names]  # every scenario checked before any work
    ensure_dir(out)
    console = Console(stderr=True)
    t0 = time.perf_counter()
    with console.status("compiling the simulator (once per installation) ..."):
        compile_s = warm_up(loaded[0])
    cases = []
    for sc in loaded:
        for kind in ("cubic", "quintic"):
            with console.status(f"{sc.name} {kind}: GA, bisection, exact ..."):
                cases.append(run_case(sc, kind, seed))
    meta = {
        "compile_wall_time": compile_s,
        "seed": seed,
        "version": __version__,
        "scenarios": names,
        "wall_time": time.perf_counter() - t0,
    }
    files = write_study(cases, out, meta)
    Console(width=200).print(study_table(cases))
    typer.echo(
        f"wrote {len(files)} files into {out}/ (summary.json, summary.md, polynomials.txt, "
        "figures) in "
        f"{meta['wall_time']:.1f} s"
    )


def main() -> None:
    """Entry point of the ``dualarm`` console script."""
    app()


if __name__ == "__main__":
    main()
