"""Usage errors (unknown option, missing value, a value of the wrong type) as the one line on
stderr and exit code 2 that every other bad input gets, instead of click's multi-line box; and
the exit codes every command's help states."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

import click
import typer
from typer.core import TyperGroup

EXIT_CODES = (
    "Exit codes: 0 success; 1 no feasible answer, or the simulated run breaks a limit of "
    "eq. 19; 2 bad input (one line on stderr); 3 a bug (rerun with --debug and report it); "
    "130 interrupted."
)
"""The exit codes, as each command's help ends."""


def usage_line(exc: click.ClickException) -> str:
    """One line for a click error: the command, click's message, where the help is."""
    message = " ".join(exc.format_message().split())
    ctx = getattr(exc, "ctx", None)
    if ctx is None:
        return message
    path = ctx.command_path.split()[1:]  # without the program name
    where = f"{' '.join(path)}: " if path else ""
    hint = f" (see dualarm {' '.join(path)} --help)".replace("  ", " ")
    return f"{where}{message}{hint}"


class OneLineErrors(TyperGroup):
    """The root command group: runs click non-standalone and maps its errors itself."""

    def main(  # type: ignore[override]
        self,
        args: Sequence[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.exceptions.NoArgsIsHelpError as exc:
            typer.echo(exc.ctx.get_help())
            sys.exit(2)
        except click.ClickException as exc:
            typer.echo(f"dualarm: error: {usage_line(exc)}", err=True)
            sys.exit(exc.exit_code if exc.exit_code else 2)
        except click.exceptions.Abort:
            typer.echo("dualarm: interrupted", err=True)
            sys.exit(130)
        sys.exit(rv if isinstance(rv, int) else 0)
