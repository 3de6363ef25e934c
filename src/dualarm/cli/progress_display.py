"""Progress on stderr for the commands that can run longer than a couple of seconds: transient
(it disappears when the work is done) and only when stderr is a terminal, so that pipes, logs
and tests see nothing of it.

One rich display per command (:func:`work_progress`): a line per step the library tells of
(:mod:`dualarm.progress`: the plants of a robust search or a Monte Carlo, the closed-loop
verification of topp, spline and free, the checks of a sweep's cases), with the time elapsed
and, where the step knows its total, a bar and the time left. :func:`spinner` and
:func:`search_progress` (GA and CMA-ES generations, bisection rounds) draw on the same display.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from typing import Any

from dualarm.progress import Step, reporting

LONG_SIMULATION_STEPS = 500_000
"""Simulation steps above which ``simulate`` shows a spinner (about a second of work)."""


def _live() -> bool:
    return sys.stderr.isatty()


class StepDisplay:
    """A rich Progress drawing one line per step label; :meth:`show` is the listener of
    :func:`dualarm.progress.reporting`."""

    def __init__(self, progress: Any) -> None:
        self.progress = progress
        self.tasks: dict[str, Any] = {}

    def show(self, step: Step) -> None:
        """Draw ``step``: a new label gets its own line (finished lines are hidden), a count
        that starts over restarts its line's clock."""
        p = self.progress
        task = self.tasks.get(step.label)
        if task is None:
            for t in p.tasks:
                if t.finished:
                    p.update(t.id, visible=False)
            task = self.tasks[step.label] = p.add_task(step.label, total=step.total, count="")
        elif step.done < p.tasks[_index(p, task)].completed:
            p.reset(task, total=step.total)
        count = f"{step.done}/{step.total}" if step.total else f"{step.done or ''}"
        p.update(task, completed=step.done, total=step.total, count=count, visible=True)


def _index(progress: Any, task: Any) -> int:
    return next(i for i, t in enumerate(progress.tasks) if t.id == task)


def _time_left_column() -> Any:
    from rich.progress import ProgressColumn, TimeRemainingColumn
    from rich.text import Text

    class TimeLeft(ProgressColumn):
        """``elapsed, H:MM:SS left`` where the total is known, else nothing."""

        left = TimeRemainingColumn()

        def render(self, task: Any) -> Text:
            if task.total is None or task.time_remaining is None:
                return Text("")
            return Text(f"elapsed, {self.left.render(task).plain} left", style="progress.remaining")

    return TimeLeft()


@contextlib.contextmanager
def work_progress(console: Any = None) -> Iterator[StepDisplay | None]:
    """A transient display on stderr (or on ``console``) of every step the library tells of
    inside the block; yields None, and installs nothing, when stderr is not a terminal and no
    ``console`` is given."""
    if console is None and not _live():
        yield None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        Progress,
        SpinnerColumn,
        TextColumn,
        TimeElapsedColumn,
    )

    with Progress(
        SpinnerColumn(),
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.fields[count]}"),
        TimeElapsedColumn(),
        _time_left_column(),
        console=console or Console(stderr=True),
        transient=True,
    ) as progress:
        display = StepDisplay(progress)
        with reporting(display.show):
            yield display


@contextlib.contextmanager
def spinner(text: str, when: bool = True) -> Iterator[None]:
    """A transient line with ``text`` on stderr while the block runs (and the steps it tells
    of)."""
    if not when:
        yield
        return
    with work_progress() as display:
        if display is not None:
            display.show(Step(text, 0, None))
        yield


@contextlib.contextmanager
def search_progress(label: str, unit: str, total: int | None) -> Iterator[Callable[[Any], None]]:
    """A transient progress line for a GA or CMA-ES (``unit`` "generations"; for CMA-ES
    ``total`` is its evaluation budget and the count is in evaluations) or a bisection
    ("rounds"), ``total`` None when not known ahead; yields the callback that
    :func:`dualarm.plan.optimize.optimize` calls. The steps the search tells of (robust
    rounds, plants, verification) get their own lines."""
    with work_progress() as display:

        def callback(stats: Any) -> None:
            if display is None:
                return
            if hasattr(stats, "generation"):  # a GA or CMA-ES generation
                done = stats.evaluations if unit == "evaluations" else stats.generation + 1
                text = f"{label} best {stats.best:.5g} s, {unit}"
                display.show(Step(label, min(done, total or done), total))
                display.progress.update(display.tasks[label], description=text)
            else:  # a bisection round
                display.show(Step(label, stats.round, stats.rounds))
                display.progress.update(
                    display.tasks[label],
                    description=f"{label} [{stats.lo:.7g}, {stats.hi:.7g}] s, rounds",
                )

        yield callback
