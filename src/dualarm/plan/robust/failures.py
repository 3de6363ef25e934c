"""Why a robust plan has no answer: which sampled plants fail, where, and whether time helps.

A robust search fails when some plant breaks a limit at the longest duration it may use (the
upper end of ``duration_bounds``). :func:`diagnose` runs one reference (the kind's, stretched
to that duration) on every plant and groups the failing ones by the constraint that binds on
each (kind, arm, joint, and whether it binds at the start, t <= ``AT_START``). A limit broken
at the start of the motion at the longest duration is the initial-error kick: the controller's
first command, Ks γ e for a grasp error e, does not depend on T_f, so no duration at all helps
that plant; the others are infeasible at every duration up to the upper end (feasibility is
monotone in T_f) and might pass with a larger one. Units: s.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dualarm.plan.robust.plants import PlantMargins, PlantSet
from dualarm.trajectory.trajectory import Trajectory

AT_START = 0.005
"""A limit whose smallest margin lies at or before this time [s] is broken at the start."""
LISTED = 5
"""How many plant indices the one-line message names per cause."""


@dataclass(frozen=True)
class Cause:
    """The failing plants whose binding constraint is the same: ``what`` (e.g. "torque arm 1
    joint 3", or "rollout failed: ..."), ``at_start`` (bound at t <= AT_START), the plants,
    and the range of the binding times [s]."""

    what: str
    at_start: bool
    plants: tuple[int, ...]
    times: tuple[float, float]

    def describe(self) -> str:
        n = len(self.plants)
        lo, hi = self.times
        when = f"t = {lo:.3g} s" if lo == hi else f"t = {lo:.3g}-{hi:.3g} s"
        listed = ", ".join(map(str, self.plants[:LISTED])) + (", ..." if n > LISTED else "")
        return f"{n} {self.what} at {when} (plant{'s' if n > 1 else ''} {listed})"

    def to_dict(self) -> dict[str, Any]:
        return {
            "constraint": self.what,
            "at_start": self.at_start,
            "count": len(self.plants),
            "plants": list(self.plants),
            "time_range": list(self.times),
        }


@dataclass(frozen=True)
class PlantFailures:
    """The plants that fail at ``duration`` [s] (the longest one allowed), of ``checked``."""

    duration: float
    checked: int
    causes: tuple[Cause, ...]

    @property
    def failing(self) -> int:
        return sum(len(c.plants) for c in self.causes)

    @property
    def at_start(self) -> int:
        """Plants that break a limit at the start: no duration helps them."""
        return sum(len(c.plants) for c in self.causes if c.at_start)

    def describe(self) -> str:
        """One line: how many fail, where, and whether any duration could help."""
        if not self.causes:
            return f"every one of the {self.checked} plants is feasible at {self.duration:.6g} s"
        head = (
            f"{self.failing} of {self.checked} plants break a limit at the longest duration, "
            f"{self.duration:.6g} s: " + "; ".join(c.describe() for c in self.causes)
        )
        rest = self.failing - self.at_start
        if self.at_start == self.failing:
            return head + (
                " - each at the start of the motion (the initial-error kick, independent of "
                "T_f): no duration helps"
            )
        if self.at_start:
            return head + (
                f" - {self.at_start} at the start (the initial-error kick, independent of T_f): "
                f"no duration helps them; the other {rest} might pass above {self.duration:.6g} s"
            )
        return head + f" - none at the start: a duration above {self.duration:.6g} s might help"

    def drawn(self, values: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
        """The drawn values of each failing plant (``values``: the set's, by plant index),
        keyed by the index as text (a JSON key)."""
        return {str(i): dict(values[i]) for c in self.causes for i in c.plants}

    def to_dict(self) -> dict[str, Any]:
        return {
            "duration": self.duration,
            "plants_checked": self.checked,
            "plants_failing": self.failing,
            "plants_failing_at_start": self.at_start,
            "duration_could_help": self.failing > self.at_start,
            "causes": [c.to_dict() for c in self.causes],
        }


def failures_of(pm: PlantMargins, duration: float, c: int = 0) -> PlantFailures:
    """The failing plants of candidate ``c`` of ``pm`` (run at ``duration`` [s]), grouped by
    binding constraint, the largest group first."""
    groups: dict[tuple[str, bool], list[tuple[int, float]]] = {}
    for p in np.flatnonzero(~pm.feasible[c]):
        m = pm.margins(c, int(p))
        if m.completed:
            b = m.binding
            where = b.component if b.kind == "grasp" else f"joint {b.joint}"
            key, t = (f"{b.kind} arm {b.arm} {where}", b.time <= AT_START), b.time
        else:
            key, t = (f"rollout failed ({m.reason or f'status {m.status}'})", False), np.nan
        groups.setdefault(key, []).append((int(pm.plants[p]), float(t)))
    causes = []
    for (what, start), items in groups.items():
        ts = [t for _, t in items if np.isfinite(t)]
        times = (min(ts), max(ts)) if ts else (np.nan, np.nan)
        causes.append(Cause(what, start, tuple(i for i, _ in items), times))
    causes.sort(key=lambda c: (-len(c.plants), c.what))
    return PlantFailures(float(duration), len(pm.plants), tuple(causes))


def diagnose(
    plants: PlantSet,
    trajectory: Trajectory,
    duration: float,
    plant_indices: Sequence[int] | None = None,
) -> PlantFailures:
    """Run ``trajectory`` (the kind's reference at ``duration`` [s], the longest allowed) on
    every plant (or ``plant_indices``) and describe the failing ones."""
    pm = plants.evaluate([trajectory], plants=plant_indices, label="plants at the longest duration")
    return failures_of(pm, duration)
