"""``dualarm animate``: a GIF (and a still) of both arms carrying the object."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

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
from dualarm.errors import DualArmError
from dualarm.names import KindName


@app.command(epilog=EXIT_CODES)
@guarded
def animate(
    trajectory_name: KindOpt = KindName.QUINTIC,
    duration: Annotated[
        float | None, typer.Option("--duration", "-T", help="Motion time T_f in s.")
    ] = None,
    optimal: Annotated[
        bool,
        typer.Option(
            "--optimal",
            help="Use the closed-loop optimum as T_f (bisection for cubic/quintic, the kind's "
            "own search otherwise).",
        ),
    ] = False,
    out: Annotated[Path, typer.Option("--out", "-o", help="GIF file to write.")] = Path(
        "motion.gif"
    ),
    fps: Annotated[float, typer.Option("--fps", help="Frames per second of the GIF.")] = 25.0,
    snapshot: Annotated[
        Path | None, typer.Option("--snapshot", help="Also write a still PNG of several poses.")
    ] = None,
    scenario: ScenarioOpt = "paper",
    seed: Annotated[int, typer.Option("--seed", help="Seed of the spline's CMA-ES.")] = 0,
    debug: DebugOpt = False,
) -> None:
    """Animate both arms carrying the box along the closed-loop motion (reference as a ghost).

    For topp, spline and free the reference is the kind's optimised one (stretched in time to
    --duration when given)."""
    from dualarm.model import DualArmSystem
    from dualarm.plan.kinds.registry import get_kind
    from dualarm.plan.optimize import optimize as run_opt
    from dualarm.plan.optimize import reference_for
    from dualarm.report.animation import animate as make_gif
    from dualarm.report.animation import snapshot_figure
    from dualarm.scenario import load_scenario
    from dualarm.sim import ClosedLoop
    from dualarm.sim.simulate import simulate as run_sim

    trajectory = str(trajectory_name)  # plain text from here on (names, labels, files)
    check_kind(trajectory)
    if (duration is None) == (not optimal):
        raise DualArmError("give exactly one of --duration T or --optimal")
    if not (fps > 0 and fps <= 100):
        raise DualArmError(f"--fps must be in (0, 100], got {fps}")
    if out.suffix.lower() != ".gif":
        raise DualArmError(f"--out must name a .gif file, got {out}")
    sc = load_scenario(scenario)
    cl = ClosedLoop(sc)
    if optimal:
        method = "bisect" if get_kind(trajectory).polynomial else None
        ref = run_opt(sc, trajectory, method, seed=seed, closed_loop=cl).reference
        duration = ref.duration
    else:
        assert duration is not None
        ref = reference_for(sc, trajectory, duration, seed=seed, closed_loop=cl)
    ro = run_sim(sc, ref, closed_loop=cl)
    system = DualArmSystem(sc)
    make_gif(system, ro, out, fps=fps)
    say(f"wrote {out} ({sc.name} {trajectory}, T_f = {duration:.6g} s)")
    if snapshot:
        snapshot_figure(system, ro, snapshot)
        say(f"wrote {snapshot}")
