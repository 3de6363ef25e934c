"""Progress on stderr for the commands that can run longer than a couple of seconds: transient
(it disappears when the work is done) and only when stderr is a terminal, so that pipes, logs
and tests see nothing of it."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from typing import Any

LONG_SIMULATION_STEPS = 500_000
"""Simulation steps above which ``simulate`` shows a spinner (about a second of work)."""


def _live() -> bool:
    return sys.stderr.isatty()


@contextlib.contextmanager
def spinner(text: str, when: bool = True) -> Iterator[None]:
    """A transient spinner with ``text`` on stderr while the block runs."""
    if not (when and _live()):
        yield
        return
    from rich.console import Console

    with Console(stderr=True).status(text):
        yield


@contextlib.contextmanager
def search_progress(label: str, unit: str, total: int | None) -> Iterator[Callable[[Any], None]]:
    """A transient progress bar for a GA or CMA-ES (``unit`` "generations") or a bisection
    ("rounds"), ``total`` None when not known ahead; yields the callback that
    :func:`dualarm.plan.optimize.optimize` calls."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn(
            f"{{task.completed}}/{{task.total}} {unit}" if total else f"{{task.completed}} {unit}"
        ),
        TimeElapsedColumn(),
        transient=True,
        disable=not _live(),
    ) as progress:
        task = progress.add_task(label, total=total)

        def callback(stats: Any) -> None:
            if hasattr(stats, "generation"):  # a GA generation
                progress.update(
                    task,
                    completed=stats.generation + 1,
                    description=f"{label} best {stats.best:.5g} s",
                )
            else:  # a bisection round
                progress.update(
                    task,
                    completed=stats.round,
                    total=stats.rounds,
                    description=f"{label} [{stats.lo:.7g}, {stats.hi:.7g}] s",
                )

        yield callback
