"""The ``[grasp]`` section of a scenario (DESIGN §13): limits on each arm's contact wrench in
its contact frame, every key optional and at least one present. Units: N, N m.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from dualarm.errors import ScenarioError
from dualarm.schema import check_table, convert, plain, spec

__all__ = ["GraspParams", "parse_grasp"]


@dataclass(frozen=True)
class GraspParams:
    """Limits on each arm's contact wrench in its contact frame (DESIGN §13); None: no limit.

    normal_force [f_min, f_max] [N] (f > 0 pushes into the object), friction μ (|t| <= μ f),
    moment_max [N m] (|m| <= moment_max).
    """

    normal_force: tuple[float, float] | None = spec("vec", 2, default=None)
    friction: float | None = spec("float", check=">0", default=None)
    moment_max: float | None = spec("float", check=">0", default=None)

    def to_dict(self) -> dict[str, Any]:
        return {k: plain(v) for k, v in dataclasses.asdict(self).items() if v is not None}

    def bounds(self) -> tuple[float, float, float, float]:
        """(f_min, f_max, μ, m_max), ±inf where a limit is absent."""
        lo, hi = self.normal_force if self.normal_force is not None else (-math.inf, math.inf)
        mu = math.inf if self.friction is None else self.friction
        mmax = math.inf if self.moment_max is None else self.moment_max
        return lo, hi, mu, mmax


def parse_grasp(table: Any, src: str) -> GraspParams:
    """The ``[grasp]`` section: each key optional, at least one present (DESIGN §13)."""
    known = [f.name for f in dataclasses.fields(GraspParams)]
    if not check_table(table, src, "grasp"):
        raise ScenarioError(src, "grasp", f"empty section: give at least one of {', '.join(known)}")
    grasp = convert(GraspParams, table, src, "grasp")
    if grasp.normal_force is not None:
        lo, hi = grasp.normal_force
        if not lo < hi:
            raise ScenarioError(
                src, "grasp.normal_force", f"min {lo:g} N must be below max {hi:g} N"
            )
    return grasp
