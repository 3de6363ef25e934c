"""Usage errors (unknown option, missing value, a value of the wrong type) as the one line on
stderr and exit code 2 that every other bad input gets, instead of click's multi-line box; and
the exit codes every command's help states."""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence
from typing import Any

import typer
from typer.core import TyperGroup

# the click that typer runs on (recent typer versions carry their own copy of it)
_click = importlib.import_module(typer.BadParameter.__module__)
ClickException = _click.ClickException
NoArgsIsHelpError = getattr(_click, "NoArgsIsHelpError", ())
Abort = typer.Abort

EXIT_CODES = (
    "Exit codes: 0 success; 1 no feasible answer, or the simulated run breaks a limit of "
    "eq. 19; 2 bad input (one line on stderr); 3 a bug (rerun with --debug and report it); "
    "130 interrupted."
)
"""The exit codes, as each command's help ends."""


def usage_line(exc: Any) -> str:
    """One line for a click error: the command, click's message, where the help is."""
    message = " ".join(exc.format_message().split())
    names: list[str] = []
    ctx = getattr(exc, "ctx", None)
    while ctx is not None and ctx.parent is not None:  # the root is the program itself
        names.insert(0, ctx.info_name)
        ctx = ctx.parent
    if not names:
        return message
    command = " ".join(names)
    return f"{command}: {message} (see dualarm {command} --help)"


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
        except NoArgsIsHelpError as exc:
            typer.echo(exc.ctx.get_help())
            sys.exit(2)
        except ClickException as exc:
            typer.echo(f"dualarm: error: {usage_line(exc)}", err=True)
            sys.exit(exc.exit_code if exc.exit_code else 2)
        except Abort:
            typer.echo("dualarm: interrupted", err=True)
            sys.exit(130)
        sys.exit(rv if isinstance(rv, int) else 0)
