"""The closed loops of a plant set, each built when first asked for.

A robust plan runs its plants as one packed batch on the first plant's loop
(:meth:`~dualarm.plan.robust.plants.PlantSet.evaluate`); the other plants' own
:class:`~dualarm.sim.ClosedLoop` are needed only by a fallback (plants that cannot share a batch)
or a caller that picks a few (the shaping plants of topp and spline), so building all of them up
front is wasted work.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import overload

from dualarm.scenario import Scenario
from dualarm.sim import ClosedLoop


class LazyLoops(Sequence[ClosedLoop]):
    """``[ClosedLoop(s) for s in scenarios]``, each loop built on first access and kept."""

    def __init__(self, scenarios: Sequence[Scenario]) -> None:
        self._scenarios = list(scenarios)
        self._loops: list[ClosedLoop | None] = [None] * len(self._scenarios)

    def __len__(self) -> int:
        return len(self._scenarios)

    def _get(self, i: int) -> ClosedLoop:
        loop = self._loops[i]
        if loop is None:
            loop = self._loops[i] = ClosedLoop(self._scenarios[i])
        return loop

    @overload
    def __getitem__(self, i: int) -> ClosedLoop: ...

    @overload
    def __getitem__(self, i: slice) -> list[ClosedLoop]: ...

    def __getitem__(self, i: int | slice) -> ClosedLoop | list[ClosedLoop]:
        if isinstance(i, slice):
            return [self._get(k) for k in range(len(self))[i]]
        return self._get(range(len(self))[i])  # IndexError and negative indices as a list's

    def built(self) -> int:
        """How many of the loops have been built so far."""
        return sum(loop is not None for loop in self._loops)

    def build_all(self) -> None:
        """Build every loop now, in order (the first bad plant raises, as a list would)."""
        for i in range(len(self)):
            self._get(i)
