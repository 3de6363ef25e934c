"""The result of a planning run (DESIGN.md §6 is its JSON form)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from dualarm.plan.constraints import Binding
from dualarm.trajectory.polynomial import Trajectory


@dataclass(frozen=True, eq=False)
class RobustSummary:
    """What a robust plan adds (DESIGN.md §11's ``robust`` object): N, the certified ε at the
    confidence and its formula, the binding sample (its plant values, index and binding
    constraint), the nominal optimum, the monotonicity check, and the fresh validation.

    ``training_margins`` (N, 3): each training plant's smallest margin per constraint kind at
    the answer (not in the JSON, which gives its quantiles).
    """

    samples: int
    confidence: float
    epsilon: float
    epsilon_formula: str
    seed: int
    binding_index: int
    binding_sample: dict[str, Any]
    binding: Binding | None
    nominal_duration: float | None
    monotone: bool
    checked_durations: tuple[float, ...]
    active_plants: tuple[int, ...]
    rounds: int
    candidates: int
    rollouts: int
    search_wall_time: float
    validation: dict[str, Any] | None
    training_quantiles: dict[str, dict[str, float]]
    training_margins: Any = field(default=None, repr=False)

    def to_dict(self) -> dict[str, Any]:
        return {
            "samples": self.samples,
            "confidence": self.confidence,
            "epsilon": self.epsilon,
            "epsilon_formula": self.epsilon_formula,
            "seed": self.seed,
            "binding_sample": self.binding_sample,
            "binding_index": self.binding_index,
            "binding": self.binding.to_dict() if self.binding else None,
            "nominal_duration": self.nominal_duration,
            "monotone": self.monotone,
            "checked_durations": list(self.checked_durations),
            "active_plants": list(self.active_plants),
            "rounds": self.rounds,
            "candidates": self.candidates,
            "rollouts": self.rollouts,
            "search_wall_time": self.search_wall_time,
            "training_margins": self.training_quantiles,
            "validation": self.validation,
        }


@dataclass(frozen=True, eq=False)
class PlanResult:
    """Shortest feasible duration of one scenario, polynomial kind, method and loop.

    ``coefficients`` are the reference's coefficients in powers of (t - t0) per coordinate;
    ``margins`` the smallest slack of each constraint kind at the answer; ``history`` the GA's
    per-generation statistics (empty for the deterministic methods); ``notes`` what the
    search noticed (monotonicity, bounds); ``robust`` what a robust plan adds (None for a
    nominal plan).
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
    robust: RobustSummary | None = None

    @property
    def coefficients(self) -> dict[str, list[float]]:
        c = self.reference.coefficients
        return {"x": c[0].tolist(), "y": c[1].tolist(), "theta": c[2].tolist()}

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of DESIGN.md §6 (plus ``notes``, the GA ``history`` and, for a
        robust plan, ``robust`` as DESIGN.md §11)."""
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
        if self.robust is not None:
            d["robust"] = self.robust.to_dict()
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
