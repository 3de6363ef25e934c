"""The duration problem over sampled plants (:class:`RobustProblem`) and what it needs of the
problem on the nominal plant (:class:`NominalProblem`): the scenario approach's searches
(:mod:`~dualarm.plan.robust.scenario_approach`) run on it as on a nominal problem. Durations
in s.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from dualarm.errors import DualArmError
from dualarm.plan.robust.plants import PlantMargins, PlantSet
from dualarm.plan.search.duration_problem import Evaluation
from dualarm.plan.search.duration_search import SearchProblem
from dualarm.scenario import Scenario
from dualarm.trajectory.trajectory import Trajectory


class NominalProblem(SearchProblem, Protocol):
    """A :class:`~dualarm.plan.search.duration_search.SearchProblem` with its ``scenario`` and
    the reference of each duration: what a robust plan needs of the problem on the nominal
    plant (a :class:`~dualarm.plan.search.duration_problem.DurationProblem`, or the time
    stretch of a reference, :class:`~dualarm.plan.kinds.verify.StretchProblem`)."""

    scenario: Scenario

    def trajectory(self, duration: float) -> Trajectory: ...


class RobustProblem:
    """A DurationProblem over sampled plants: a batch of durations -> for each, the worst margins
    over the *active* plants (all by default). It has what the searches use (``evaluate``,
    ``evaluations``, ``kind``, ``loop``, ``scenario``, ``trajectory``), so :func:`bisect` and the
    GA run on it unchanged.

    ``base`` gives the reference of each duration (any kind: cubic, quintic, ...); its own
    closed loop (the nominal plant) is not used here.
    """

    def __init__(
        self, base: NominalProblem, plants: PlantSet, active: Sequence[int] | None = None
    ) -> None:
        if base.loop != "closed":
            raise DualArmError("robust planning needs the closed loop: the open loop has no plant")
        self.base = base
        self.plants = plants
        self.scenario = base.scenario
        self.kind = base.kind
        self.loop = base.loop
        self.active: list[int] = list(range(len(plants)) if active is None else active)
        self.evaluations = 0

    def trajectory(self, duration: float) -> Any:
        return self.base.trajectory(duration)

    def evaluate_plants(
        self,
        durations: Sequence[float] | np.ndarray,
        plants: Sequence[int] | None = None,
        *,
        stop_on_violation: bool = False,
    ) -> PlantMargins:
        """Margins of each duration [s] on each plant (all plants unless ``plants``)."""
        T = np.atleast_1d(np.asarray(durations, dtype=float))
        if not np.all(np.isfinite(T)) or np.any(T <= 0):
            raise DualArmError(f"durations must be finite and > 0 s, got {T}")
        trajs = [self.trajectory(float(d)) for d in T]
        return self.plants.evaluate(trajs, plants=plants, stop_on_violation=stop_on_violation)

    def evaluate(
        self, durations: Sequence[float] | np.ndarray, *, stop_on_violation: bool = False
    ) -> list[Evaluation]:
        """For each duration [s] the worst margins over the active plants."""
        T = np.atleast_1d(np.asarray(durations, dtype=float))
        pm = self.evaluate_plants(T, self.active, stop_on_violation=stop_on_violation)
        self.evaluations += len(T)
        return [Evaluation(float(d), pm.combined(c)) for c, d in enumerate(T)]
