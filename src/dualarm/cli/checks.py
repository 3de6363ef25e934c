"""Checks a command makes before any work: outputs it will write, and a robot too weak to
hold its load (issue 19, items 5 and 6)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dualarm.errors import InfeasibleError


def check_outputs(*files: Path | None, plots: Path | None = None) -> None:
    """OutputError (exit 2) now, not after the plan, when a file (``--json``, ``--csv``,
    ``--export``) or the ``--plots`` directory cannot be written."""
    from dualarm.report.export import check_writable

    for f in files:
        if f is not None:
            check_writable(f)
    if plots is not None:
        check_writable(plots, directory=True)


def check_statics(sc: Any, kind: str | None = None) -> None:
    """InfeasibleError (exit 1) when the robot cannot hold the object still at task.start or
    task.goal, or (for a straight-path kind, or when ``kind`` is None) somewhere along the
    straight path between them (:mod:`dualarm.model.statics`)."""
    from dualarm.model.statics import static_overload
    from dualarm.model.system import DualArmSystem

    overload = static_overload(
        DualArmSystem(sc), sc.task.start, sc.task.goal, straight_path=kind != "free"
    )
    if overload is not None:
        raise InfeasibleError(overload.describe())
