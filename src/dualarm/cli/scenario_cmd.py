"""``dualarm scenario show|check``: print or validate a scenario."""

from __future__ import annotations

from typing import Annotated

import typer

from dualarm.cli.common import (
    EXIT_CODES,
    DebugOpt,
    guarded,
    scenario_app,
)
from dualarm.cli.output import say


@scenario_app.command("show", epilog=EXIT_CODES)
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

    say(dumps_scenario(load_scenario(scenario or name)), nl=False)


@scenario_app.command("check", epilog=EXIT_CODES)
@guarded
def scenario_check(
    path: Annotated[str, typer.Argument(help="Scenario name or TOML path to validate.")] = "paper",
    scenario: Annotated[
        str | None, typer.Option("--scenario", "-s", help="Same as the argument.")
    ] = None,
    debug: DebugOpt = False,
) -> None:
    """Validate a scenario: schema, values, and that the straight path from start to goal is
    reachable, away from singularities (exit 2 otherwise), inside the joint limits (exit 1), and
    that the robot can hold the object still at the start, the goal and along the path, its
    gravity torque with the object's weight inside torque_max (exit 1)."""
    from dualarm.cli.checks import check_statics
    from dualarm.plan.path.path_checks import check_path
    from dualarm.scenario import load_scenario

    sc = load_scenario(scenario or path)
    check_path(sc)
    check_statics(sc)
    say(f"{sc.source}: ok ({sc.name})")
