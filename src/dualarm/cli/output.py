"""Writing to standard output: a reader that went away (``| head``) ends the run quietly, a
stdout that cannot take the text (``> /dev/full``: no space left) is an output error (exit 2)
with one line on stderr. Either way fd 1 is pointed at /dev/null, so that the interpreter's
final flush has nothing left to fail on."""

from __future__ import annotations

import os
import sys
from typing import Any

import typer

from dualarm.errors import OutputError


def silence_stdout() -> None:
    """Point fd 1 (and ``sys.stdout``) at /dev/null, dropping whatever is still buffered."""
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, sys.stdout.fileno())
        os.close(fd)
    except (OSError, ValueError, AttributeError):  # no real fd (a test runner's buffer)
        pass
    sys.stdout = open(os.devnull, "w")  # noqa: SIM115


def say(text: Any = "", **kwargs: Any) -> None:
    """``typer.echo`` to stdout; OutputError (exit 2) when stdout cannot take the text.

    A closed pipe (BrokenPipeError) propagates: the command's guard ends the run quietly.
    """
    try:
        typer.echo(text, **kwargs)
    except BrokenPipeError:
        raise
    except OSError as exc:
        silence_stdout()
        reason = exc.strerror or str(exc)
        raise OutputError(f"cannot write to standard output: {reason}") from None


PIPE_WIDTH = 100
"""Columns of a table written to a pipe or a file (no terminal to measure)."""


def table_width() -> int:
    """The width tables are laid out to: ``COLUMNS`` when set, else the terminal's width,
    else :data:`PIPE_WIDTH`; rich then wraps the cells of a table wider than that."""
    env = os.environ.get("COLUMNS", "")
    if env.isdigit() and int(env) >= 40:
        return int(env)
    try:
        if sys.stdout.isatty():
            return max(40, os.get_terminal_size(sys.stdout.fileno()).columns)
    except (OSError, ValueError, AttributeError):
        pass
    return PIPE_WIDTH


def print_table(table: Any, width: int | None = None) -> None:
    """A rich renderable on stdout laid out to ``width`` columns (default
    :func:`table_width`), with the same error handling as :func:`say`."""
    from rich.console import Console

    try:
        Console(width=width or table_width()).print(table)
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as exc:
        silence_stdout()
        raise OutputError(f"cannot write to standard output: {exc.strerror or exc}") from None
