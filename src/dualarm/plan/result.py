"""The result of a planning run (``to_dict`` is the JSON of ``dualarm optimize --json``).

For the paper's polynomials (cubic, quintic) ``coefficients`` are the polynomial's, in powers of
(t - t0). The other kinds (topp, spline, free) are piecewise polynomials: their JSON keeps the
key ``coefficients`` with the value null (consumers read a polynomial or nothing) and adds
``details``, the kind's own description (e.g. the spline's control points, topp's ṡ² spline,
the learned margins and the final time stretch). The JSON of cubic/quintic is unchanged (no
``details`` key). The reference itself, whatever its kind, is ``PlanResult.reference``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from dualarm.errors import DualArmError
from dualarm.scenario import Scenario
from dualarm.sim import Binding, Measures, RobotPlan, robot_plan, shared_loop
from dualarm.trajectory.trajectory import Trajectory


@dataclass(frozen=True, eq=False)
class RobustSummary:
    """What a robust plan adds (the JSON's ``robust`` object): N, the certified ε at the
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
    """Shortest feasible duration of one scenario, trajectory kind, method and loop.

    ``coefficients`` are the reference's coefficients in powers of (t - t0) per coordinate;
    ``margins`` the smallest slack of each constraint kind at the answer; ``history`` the GA's
    or CMA-ES's per-generation statistics (empty for the deterministic methods); ``notes`` what
    the search noticed (monotonicity, bounds); ``details`` the kind's own description (topp,
    spline, free); ``measures`` the closed-loop run's time, energy, losses and jerk; ``robust`` what a robust plan adds (None for a nominal plan).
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
    details: dict[str, Any] = field(default_factory=dict, repr=False)
    robust: RobustSummary | None = None
    loop_scenario: Scenario | None = field(default=None, repr=False)
    """The scenario of the closed loop the answer was planned with (plain data; its controller
    model gives :meth:`plan`, through the scenario-keyed loop cache
    :func:`dualarm.sim.simulate.shared_loop`)."""
    load_distribution: str = "min_norm"
    """The controller's load distribution the answer used (DESIGN §13)."""
    measures: Measures | None = None
    """Time, energy, losses and jerk of the answer's closed-loop run (``dualarm.sim.measures``;
    the JSON's ``measures``), filled in by ``optimize``."""

    def plan(self, rate: float | None = None) -> RobotPlan:
        """The plan a robot controller loads, sampled at ``rate`` [Hz] (default 1/dt): the
        object reference, the joint reference of both arms and the feed-forward torque (the
        controller model's inverse dynamics of the reference), from t = 0 to T_f
        (:func:`dualarm.sim.robot_plan`; ``optimize --export`` writes it as CSV)."""
        if self.loop_scenario is None:
            raise DualArmError("this result carries no model to compute its plan from")
        return robot_plan(shared_loop(self.loop_scenario), self.reference, rate)

    @property
    def coefficients(self) -> dict[str, list[float]] | None:
        """Per coordinate the polynomial's coefficients; None for a piecewise reference."""
        if len(self.reference.coefs) != 1:
            return None
        c = self.reference.coefficients
        return {"x": c[0].tolist(), "y": c[1].tolist(), "theta": c[2].tolist()}

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``dualarm optimize --json`` (plus ``notes``, the
        GA or CMA-ES ``history``, for kinds other than the polynomials ``details`` and, for a
        robust plan, ``robust``)."""
        d: dict[str, Any] = {
            "scenario": self.scenario,
            "trajectory": self.trajectory,
            "method": self.method,
            "loop": self.loop,
            "seed": self.seed,
            "duration": self.duration,
            "load_distribution": self.load_distribution,
            "feasible": self.feasible,
            "coefficients": self.coefficients,
            "binding": self.binding.to_dict() if self.binding else None,
            "margins": self.margins,
            "evaluations": self.evaluations,
            "wall_time": self.wall_time,
            "version": self.version,
            "notes": list(self.notes),
        }
        if self.measures is not None:
            d["measures"] = self.measures.to_dict()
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
        if self.details:
            d["details"] = self.details
        if self.robust is not None:
            d["robust"] = self.robust.to_dict()
        return d

    def polynomial_text(self) -> str:
        """The reference as the paper prints it, e.g. ``x = 0.54 + 0.4440 t^3 - ...``; for a
        piecewise reference one line saying so."""
        ref = self.reference
        if len(ref.coefs) != 1:
            return (
                f"{self.trajectory}: piecewise polynomial reference, {len(ref.coefs)} pieces of "
                f"degree {ref.coefs.shape[-1] - 1} over {ref.duration:.6g} s"
            )
        lines = []
        for name, coefs in zip(("x", "y", "theta"), self.reference.coefficients, strict=True):
            terms: list[str] = []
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


def verified_result(
    scenario: str,
    kind: str,
    method: str,
    seed: int | None,
    evaluation: Any,
    reference: Trajectory,
    evaluations: int,
    wall_time: float,
    *,
    notes: tuple[str, ...] = (),
    details: dict[str, Any] | None = None,
    history: tuple[Any, ...] = (),
    loop_scenario: Scenario | None = None,
) -> PlanResult:
    """The result of a closed-loop-verified kind (topp, spline, free) from its final
    ``evaluation`` (duration [s] and margins, the worst over the plants); ``loop_scenario`` is
    the nominal loop's scenario (its model, the controller's, gives :meth:`PlanResult.plan`)."""
    from dualarm.version import __version__

    m = evaluation.margins
    return PlanResult(
        scenario=scenario,
        trajectory=kind,
        method=method,
        loop="closed",
        seed=seed,
        duration=float(evaluation.duration),
        feasible=bool(evaluation.feasible),
        reference=reference,
        binding=m.binding if m.completed else None,
        margins=m.by_kind,
        evaluations=int(evaluations),
        wall_time=float(wall_time),
        version=__version__,
        history=history,
        notes=tuple(notes),
        details=dict(details or {}),
        loop_scenario=loop_scenario,
    )
