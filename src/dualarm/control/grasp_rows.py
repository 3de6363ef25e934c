"""The grasp limits as linear rows on each arm's contact wrench: the one definition that the
controller's distribution LP (:mod:`dualarm.control.distribution`) and the path LPs
(:mod:`dualarm.plan.path.path_rows`, the phase LP of topp) build their rows from.

Each arm i's contact-frame wrench is (f_i, t_i, m_i) (normal force, tangential force [N],
moment [N m]; DESIGN §13). A limit is a row coef · (f_i, t_i, m_i) <= bound:

| component | side | row |
|---|---|---|
| normal | min | -f <= -f_min |
| normal | max | f <= f_max |
| friction | +t | t - μ f <= 0 |
| friction | -t | -t - μ f <= 0 |
| moment | + | m <= m_max |
| moment | - | -m <= m_max |

per arm in that order, a row only where its limit exists (finite; μ and m_max None or inf:
none). The controller's plan keeps a back-off inside them (:data:`GRASP_BACKOFF`): ``d`` [N]
on the force rows, the fraction ``backoff`` of m_max on the moment rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["GRASP_BACKOFF", "GraspRow", "grasp_rows"]

GRASP_BACKOFF = 0.02
"""The plan keeps this far inside the grasp limits, as a fraction of the object's weight for the
normal and friction limits and of moment_max for the moment, so that the closed loop's
feedback does not push a contact that the plan holds on a limit over it."""

COMPONENTS = ("normal", "friction", "moment")
"""The wrench components (f, t, m) of each arm, in contact-frame order."""


@dataclass(frozen=True)
class GraspRow:
    """One grasp limit: ``Σ c · w[k] <= bound`` over ``coef`` = ((k, c), ...), k the index in
    the arm's (f, t, m); ``arm`` 0 or 1."""

    arm: int
    component: str
    side: str
    coef: tuple[tuple[int, float], ...]
    bound: float

    def backoff(self, d: float, backoff: float) -> float:
        """How far the plan keeps inside this row: ``d`` [N] for a force row, ``backoff`` x
        m_max [N m] for a moment row."""
        return backoff * self.bound if self.component == "moment" else d

    def tightened(self, d: float, backoff: float) -> float:
        """The bound moved :meth:`backoff` inside (m_max (1 - backoff) for a moment row)."""
        if self.component == "moment":
            return self.bound * (1.0 - backoff)
        return -(d - self.bound)  # = bound - d, and -d (-0.0 for d = 0) on a friction row


def grasp_rows(
    f_min: float, f_max: float, mu: float | None, m_max: float | None
) -> tuple[GraspRow, ...]:
    """The rows of both arms (module docstring), arm 1's first; ``f_min`` / ``f_max`` ±inf,
    ``mu`` and ``m_max`` None or inf, where a limit is absent."""

    def present(v: float | None) -> bool:
        return v is not None and math.isfinite(v)

    rows: list[GraspRow] = []
    for arm in range(2):
        if present(f_min):
            rows.append(GraspRow(arm, "normal", "min", ((0, -1.0),), -f_min))
        if present(f_max):
            rows.append(GraspRow(arm, "normal", "max", ((0, 1.0),), f_max))
        if present(mu):
            assert mu is not None
            rows.append(GraspRow(arm, "friction", "+t", ((1, 1.0), (0, -mu)), 0.0))
            rows.append(GraspRow(arm, "friction", "-t", ((1, -1.0), (0, -mu)), 0.0))
        if present(m_max):
            assert m_max is not None
            rows.append(GraspRow(arm, "moment", "+", ((2, 1.0),), m_max))
            rows.append(GraspRow(arm, "moment", "-", ((2, -1.0),), m_max))
    return tuple(rows)
