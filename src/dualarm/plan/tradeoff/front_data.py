"""The trade-off front as data (DESIGN §14): its points, the front, and the checks of its
inputs (objective, kind, durations); shared by the straight-path front (:mod:`.front`) and the
free kind's (:mod:`.free_front`). Units: s, J, rad.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dualarm.errors import DualArmError
from dualarm.sim import OBJECTIVES, Measures

STRAIGHT_PATH_KINDS = ("cubic", "quintic", "topp", "spline")
"""The kinds whose front the time-law family along the straight path gives."""
POINT_BUDGET = 150
"""CMA-ES closed-loop runs per duration (after the starts)."""
PLAN_BUDGET = 1500
"""The spline kind's CMA-ES budget for T*."""
SPAN = (1.0, 1.5, 11)
"""Default durations: 11 from T* to 1.5 T*."""
_METHODS = {"cubic": "bisect", "quintic": "bisect"}


@dataclass(frozen=True)
class FrontPoint:
    """One duration: the objective's ``value`` at the best feasible motion, all its measures,
    those of the naive alternative (the time-optimal motion stretched to T), the relative
    saving, how it was found (``method``: stretched, start or cmaes), ``dominated`` by another
    point of the front, the smallest margin of eq. 19, and the control points (None: the
    stretched motion itself)."""

    duration: float
    objective: str
    value: float
    measures: Measures | None
    naive: Measures
    feasible: bool
    saving_vs_stretched: float
    method: str
    min_margin: float
    rollouts: int
    control_points: tuple[float, ...] | None = None
    dominated: bool = False

    def row(self) -> dict[str, Any]:
        """The table row of DESIGN §14 (plus the naive value, jerk peak and bookkeeping)."""
        m = self.measures
        nan = float("nan")
        return {
            "duration": self.duration,
            "objective": self.objective,
            "value": self.value,
            "energy": m.energy if m else nan,
            "losses": m.losses if m else nan,
            "jerk": m.jerk if m else nan,
            "feasible": self.feasible,
            "saving_vs_stretched": self.saving_vs_stretched,
            "method": self.method,
            "stretched_value": self.naive.value(self.objective),
            "jerk_peak": m.jerk_peak if m else nan,
            "min_margin": self.min_margin,
            "dominated": self.dominated,
            "rollouts": self.rollouts,
        }


@dataclass(frozen=True)
class Front:
    """A trade-off front: the scenario, kind and objective, T* [s], one point per duration,
    the closed-loop runs (``plan_rollouts`` for T*, ``rollouts`` in all), the wall time [s],
    the seed, and ``extra`` (e.g. the multi-objective comparison)."""

    scenario: str
    kind: str
    objective: str
    t_star: float
    points: tuple[FrontPoint, ...]
    plan_rollouts: int
    rollouts: int
    wall_time: float
    seed: int
    extra: dict[str, Any] = field(default_factory=dict)

    def rows(self) -> list[dict[str, Any]]:
        return [p.row() for p in self.points]

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "trajectory": self.kind,
            "objective": self.objective,
            "t_star": self.t_star,
            "plan_rollouts": self.plan_rollouts,
            "rollouts": self.rollouts,
            "wall_time": self.wall_time,
            "seed": self.seed,
            "points": [
                {
                    **p.row(),
                    "measures": p.measures.to_dict() if p.measures else None,
                    "stretched": p.naive.to_dict(),
                    "control_points": p.control_points,
                }
                for p in self.points
            ],
            **self.extra,
        }


def check_objective(objective: str) -> str:
    if objective not in OBJECTIVES:
        raise DualArmError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    return objective


def check_tradeoff_kind(kind: str) -> str:
    """``kind`` when its front can be computed; DualArmError (bad input) otherwise."""
    if kind not in (*STRAIGHT_PATH_KINDS, "free"):
        raise DualArmError(
            f"the {kind} kind has no trade-off front (supported: "
            f"{', '.join(STRAIGHT_PATH_KINDS)}, free)"
        )
    return kind


def check_span(span: tuple[float, float, int]) -> tuple[float, float, int]:
    """A span LO:HI:N of multiples of T*: 1 <= LO <= HI, N >= 1 (N = 1 needs LO = HI)."""
    lo, hi, n = span
    if not (np.isfinite(lo) and np.isfinite(hi)) or int(n) != n or n < 1:
        raise DualArmError(f"span must be LO:HI:N with finite LO, HI and N >= 1, got {span}")
    if lo < 1.0:
        raise DualArmError(f"span starts below T* ({lo:g} x T*): no motion is that fast")
    if hi < lo or (n == 1 and hi != lo):
        raise DualArmError(f"span needs LO <= HI (and LO = HI for N = 1), got {lo:g}:{hi:g}:{n}")
    return float(lo), float(hi), int(n)


def sweep_durations(
    t_star: float, durations: Sequence[float] | None, span: tuple[float, float, int] | None
) -> np.ndarray:
    """The front's durations [s], ascending: the given ones (none below T*) or the span's."""
    if durations is not None:
        T = np.sort(np.asarray(list(durations), dtype=float))
        if T.size == 0 or not np.all(np.isfinite(T)):
            raise DualArmError(f"durations must be finite numbers, got {list(durations)}")
        if T[0] < t_star * (1 - 1e-9):
            raise DualArmError(
                f"duration {T[0]:g} s is below the kind's minimum T* = {t_star:.6g} s"
            )
        return np.maximum(T, t_star)
    lo, hi, n = check_span(span if span is not None else SPAN)
    return t_star * np.linspace(lo, hi, n)
