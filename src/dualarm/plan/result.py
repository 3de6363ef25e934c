"""The result of a planning run (DESIGN.md §6 is its JSON form)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from dualarm.errors import DualArmError
from dualarm.sim import Binding, ClosedLoop, RobotPlan, robot_plan
from dualarm.trajectory.polynomial import Trajectory


@dataclass(frozen=True, eq=False)
class PlanResult:
    """Shortest feasible duration of one scenario, polynomial kind, method and loop.

    ``coefficients`` are the reference's coefficients in powers of (t - t0) per coordinate;
    ``margins`` the smallest slack of each constraint kind at the answer; ``history`` the GA's
    per-generation statistics (empty for the deterministic methods); ``notes`` what the
    search noticed (monotonicity, bounds).
    """

    scenario: str
    trajectory: str
    method: str
    loop: str
    seed: int | None
    duration: float
    feasible: bool
    reference: Trajectory = field(repr=False)
    binding: Binding | None
    margins: dict[str, float]
    evaluations: int
    wall_time: float
    version: str
    history: tuple[Any, ...] = field(default=(), repr=False)
    notes: tuple[str, ...] = ()
    closed_loop: ClosedLoop | None = field(default=None, repr=False)
    """The scenario's closed loop the plan was made with (its model gives :meth:`plan`)."""

    def plan(self, rate: float | None = None) -> RobotPlan:
        """The plan a robot controller loads, sampled at ``rate`` [Hz] (default 1/dt): the
        object reference, the joint reference of both arms and the feed-forward torque (the
        controller model's inverse dynamics of the reference), from t = 0 to T_f
        (:func:`dualarm.sim.robot_plan`; ``optimize --export`` writes it as CSV)."""
        if self.closed_loop is None:
            raise DualArmError("this result carries no model to compute its plan from")
        return robot_plan(self.closed_loop, self.reference, rate)

    @property
    def coefficients(self) -> dict[str, list[float]]:
        c = self.reference.coefficients
        return {"x": c[0].tolist(), "y": c[1].tolist(), "theta": c[2].tolist()}

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of DESIGN.md §6 (plus ``notes`` and the GA ``history``)."""
        d: dict[str, Any] = {
            "scenario": self.scenario,
            "trajectory": self.trajectory,
            "method": self.method,
            "loop": self.loop,
            "seed": self.seed,
            "duration": self.duration,
            "feasible": self.feasible,
            "coefficients": self.coefficients,
            "binding": self.binding.to_dict() if self.binding else None,
            "margins": self.margins,
            "evaluations": self.evaluations,
            "wall_time": self.wall_time,
            "version": self.version,
            "notes": list(self.notes),
        }
        if self.history:
            d["history"] = [
                {
                    "generation": h.generation,
                    "best": h.best,
                    "mean": h.mean,
                    "feasible": h.feasible,
                    "evaluations": h.evaluations,
                }
                for h in self.history
            ]
        return d

    def polynomial_text(self) -> str:
        """The reference as the paper prints it, e.g. ``x = 0.54 + 0.4440 t^3 - ...``."""
        lines = []
        for name, coefs in zip(("x", "y", "theta"), self.reference.coefficients, strict=True):
            terms = []
            for p, a in enumerate(coefs):
                if abs(a) < 5e-13:
                    continue
                mono = "" if p == 0 else ("t" if p == 1 else f"t^{p}")
                mag = f"{abs(a):.6g}" if p == 0 else f"{abs(a):.4f}"
                body = f"{mag} {mono}".strip()
                if not terms:
                    terms.append(("-" if a < 0 else "") + body)
                else:
                    terms.append(("- " if a < 0 else "+ ") + body)
            lines.append(f"{name} = {' '.join(terms) if terms else '0'}")
        return "\n".join(lines)
