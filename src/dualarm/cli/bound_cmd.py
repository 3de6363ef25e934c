"""``dualarm bound``: the time-optimal bound along the straight path (toppra)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from dualarm.cli.common import (
    EXIT_CODES,
    DebugOpt,
    ScenarioOpt,
    TorqueScaleOpt,
    VelocityScaleOpt,
    app,
    guarded,
)
from dualarm.cli.output import say
from dualarm.errors import DualArmError


def closed_loop_text(chk: dict[str, Any]) -> str:
    """How the controller fared tracking the bound, in words: the run's end when it did not
    complete, otherwise the peak torque ratio as an excess over, or a slack under, the limit."""
    ratio = chk["max_torque_ratio"]
    if chk["status"] != "ok":
        peak = f"; until then max |τ|/τmax = {ratio:.4g}" if ratio == ratio else ""
        return f"the run stopped: {chk['status']}{peak}"
    if ratio > 1.0:
        return f"max |τ|/τmax = {ratio:.4f} ({100 * (ratio - 1):.2f} % over the limit)"
    return f"max |τ|/τmax = {ratio:.4f} (within the limit, {100 * (1 - ratio):.2f} % to spare)"


MAX_GRID = 100_000
"""The most toppra grid points ``bound --grid`` takes (about 0.23 GB; the default is 1000)."""
GRID_POINT_BYTES = 2300
"""About what toppra holds per grid point [bytes] (1e7 points were killed at 23 GB)."""


@app.command(epilog=EXIT_CODES)
@guarded
def bound(
    scenario: ScenarioOpt = "paper",
    grid: Annotated[int, typer.Option("--grid", help="toppra grid points along the path.")] = 1000,
    json_path: Annotated[Path | None, typer.Option("--json", help="Write the result JSON.")] = None,
    closed: Annotated[
        bool, typer.Option("--closed/--no-closed", help="Also track it with the controller.")
    ] = True,
    torque_scale: TorqueScaleOpt = 1.0,
    velocity_scale: VelocityScaleOpt = 1.0,
    debug: DebugOpt = False,
) -> None:
    """Time-optimal bound along the same straight path (toppra: joint torque and velocity
    limits, inverse dynamics): no time law on this path can be faster. With --torque-scale s
    (--velocity-scale) the bound of the scenario with s x the limits, also run on the closed
    loop with the full limits (JSON: limits_scale, full_limits)."""
    from dualarm.cli.checks import check_statics
    from dualarm.plan.limits_scale import (
        check_scale,
        full_limits_check,
        limits_scale_dict,
        scaled_scenario,
    )
    from dualarm.plan.path.toppra_bound import closed_loop_check, time_optimal_bound
    from dualarm.report.export import write_json_atomic
    from dualarm.scenario import load_scenario

    if grid < 10:
        raise DualArmError(f"--grid must be at least 10, got {grid}")
    if grid > MAX_GRID:
        raise DualArmError(
            f"--grid must be at most {MAX_GRID:,} (the cap), got {grid:,}: toppra holds about "
            f"{GRID_POINT_BYTES / 1024:.3g} kB per grid point, {grid * GRID_POINT_BYTES / 1e9:.3g} GB"
        )
    check_scale("--torque-scale", torque_scale)
    check_scale("--velocity-scale", velocity_scale)
    full = load_scenario(scenario)
    sc = scaled_scenario(full, torque_scale, velocity_scale)
    check_statics(sc)
    b = time_optimal_bound(sc, grid_points=grid)
    say(
        f"{sc.name}: time-optimal bound T = {b.duration:.6f} s  ({b.grid_points} grid "
        f"points, {b.wall_time:.2f} s)"
    )
    say(
        f"  open loop, fine re-check: max |τ|/τmax = {b.max_torque_ratio:.6f}, "
        f"max |q̇|/q̇max = {b.max_velocity_ratio:.4f}"
    )
    d = b.to_dict()
    if closed:
        chk = closed_loop_check(sc, b)
        say(f"  closed loop tracking it: {closed_loop_text(chk)}")
        d["closed_loop"] = chk
    if sc is not full:
        fc = full_limits_check(full, b.reference())
        say(
            f"  planned to {torque_scale:g} x the torque and {velocity_scale:g} x the velocity "
            "limits; closed loop at the full limits: "
            + ", ".join(f"{k} margin {v:.4g}" for k, v in fc["margins"].items())
        )
        d["limits_scale"] = limits_scale_dict(torque_scale, velocity_scale)
        d["full_limits"] = {k: v for k, v in fc.items() if k != "binding_text"}
    if json_path:
        write_json_atomic(json_path, {"scenario": sc.name, **d})
