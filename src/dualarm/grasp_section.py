"""The ``[grasp]`` section of a scenario (DESIGN §13): limits on each arm's contact wrench in
its contact frame, every key optional and at least one present. Units: N, N m.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from dualarm.errors import ScenarioError
from dualarm.schema import convert_value, plain

__all__ = ["GraspParams", "parse_grasp"]


@dataclass(frozen=True)
class GraspParams:
    """Limits on each arm's contact wrench in its contact frame (DESIGN §13); None: no limit.

    normal_force [f_min, f_max] [N] (f > 0 pushes into the object), friction μ (|t| <= μ f),
    moment_max [N m] (|m| <= moment_max).
    """

    normal_force: tuple[float, float] | None = None
    friction: float | None = None
    moment_max: float | None = None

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
    if not isinstance(table, dict):
        raise ScenarioError(src, "grasp", f"must be a table, got {type(table).__name__}")
    known = [f.name for f in dataclasses.fields(GraspParams)]
    for key in table:
        if key not in known:
            why = f"unknown key (known keys: {', '.join(known)})"
            raise ScenarioError(src, f"grasp.{key}", why)
    if not table:
        raise ScenarioError(src, "grasp", f"empty section: give at least one of {', '.join(known)}")
    values: dict[str, Any] = {}
    if "normal_force" in table:
        lo, hi = convert_value(
            table["normal_force"], {"kind": "vec", "n": 2, "check": ""}, src, "grasp.normal_force"
        )
        if not lo < hi:
            why = f"min {lo:g} N must be below max {hi:g} N"
            raise ScenarioError(src, "grasp.normal_force", why)
        values["normal_force"] = (lo, hi)
    for key in ("friction", "moment_max"):
        if key in table:
            meta = {"kind": "float", "n": 0, "check": ">0"}
            values[key] = convert_value(table[key], meta, src, f"grasp.{key}")
    return GraspParams(**values)
