"""Progress of long library steps, told to whoever listens (the command line draws it).

Library code never writes to the terminal: a step that can run longer than a couple of seconds
(the plants of a robust search or a Monte Carlo, the closed-loop verification rounds of topp,
spline and free, the checks of a sweep's cases) calls :func:`tell` with a label and how far it
is; :func:`reporting` installs a listener for the duration of a block (a context variable, so
threads and nested calls see the right one). Without a listener :func:`tell` does nothing.

Example::

    steps = []
    with reporting(steps.append):
        monte_carlo(sc, trajectory, 20)
    steps[-1]  # Step(label='Monte Carlo', done=20, total=20)
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Callable, Iterator
from dataclasses import dataclass


@dataclass(frozen=True)
class Step:
    """How far one step is: ``done`` of ``total`` units (None: not known ahead)."""

    label: str
    done: int
    total: int | None = None


Listener = Callable[[Step], None]

_listener: contextvars.ContextVar[Listener | None] = contextvars.ContextVar(
    "dualarm_progress", default=None
)


@contextlib.contextmanager
def reporting(listener: Listener | None) -> Iterator[None]:
    """Send every :func:`tell` inside the block to ``listener`` (None: to nobody)."""
    token = _listener.set(listener)
    try:
        yield
    finally:
        _listener.reset(token)


def tell(label: str, done: int, total: int | None = None) -> None:
    """Report that ``label`` has done ``done`` of ``total`` units (nothing without a
    listener)."""
    listener = _listener.get()
    if listener is not None:
        listener(Step(label, int(done), None if total is None else int(total)))


def listening() -> bool:
    """True when a listener is installed (to skip preparing a costly label)."""
    return _listener.get() is not None
