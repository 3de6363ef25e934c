"""The signature every planner of the registry has (:class:`Planner`).

A planner is called by :func:`dualarm.plan.optimize.optimize` with every argument below: the
first five by position (their names are the planner's own), the others by keyword; a planner names each one (it may ignore some: topp has no
seed to use, only cubic/quintic's bisection reads ``tol``) and takes no others, so a misspelt
keyword is a TypeError rather than silently dropped.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from dualarm.plan.result import PlanResult
    from dualarm.scenario import Scenario
    from dualarm.sim import ClosedLoop

__all__ = ["Planner"]


class Planner(Protocol):
    """``(scenario, kind, method, loop, seed, *, bounds, tol, callback, closed_loop, plants,
    options) -> PlanResult``.

    ``kind``, ``method``, ``loop``: plain names, checked by ``optimize`` against the kind's
    (:class:`~dualarm.plan.kinds.registry.Kind`); ``bounds``: the searched durations [s];
    ``tol``: the bisection's tolerance [s]; ``callback``: progress, one call per generation or
    bisection round; ``closed_loop``: the scenario's, when the caller built it; ``plants``: None for the
    scenario's own plant, else the closed loops to verify on (a sequence of ``ClosedLoop``;
    a robust planner's: its training :class:`~dualarm.plan.robust.plants.PlantSet`), hence
    typed ``Any`` here and narrowed by each planner; ``options``:
    the kind's own settings (:mod:`dualarm.plan.kinds.kind_options`).
    """

    def __call__(
        self,
        scenario: Scenario,
        kind: str,
        method: str,
        loop: str,
        seed: int,
        /,
        *,
        bounds: tuple[float, float],
        tol: float,
        callback: Callable[[Any], None] | None,
        closed_loop: ClosedLoop | None,
        plants: Any,
        options: Mapping[str, Any] | None,
    ) -> PlanResult: ...
