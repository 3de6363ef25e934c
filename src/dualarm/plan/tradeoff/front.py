"""The trade-off front of time against energy, losses or jerk (DESIGN §14).

For each duration T from the kind's minimum T* upward, the motion of that duration that
minimises the objective (:mod:`.fixed_duration`: the ε-constraint method, T the constraint),
verified on the closed loop like every other answer. T* is the kind's own closed-loop answer
(``optimize``: cubic and quintic by bisection, topp by its LP, spline by CMA-ES); the naive
alternative at T is that motion stretched in time to T, always a candidate, so the saving
(J_naive - J) / J_naive is never negative. The durations are swept upward and each point's
search also starts from the previous point's answer (its control points, stretched to T).

Durations are given in seconds or as a span of multiples of T*; any below T* is bad input.
Units: s, J, rad.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dualarm.errors import DualArmError
from dualarm.plan.kinds.spline import CONTROL_POINTS
from dualarm.plan.tradeoff.fixed_duration import FixedDuration, fit_time_law, minimise_at_duration
from dualarm.plan.tradeoff.pareto import nondominated
from dualarm.scenario import Scenario, as_scenario
from dualarm.sim import OBJECTIVES, ClosedLoop, Measures
from dualarm.trajectory.timelaw import time_scaled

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


def tradeoff_front(
    scenario: Scenario | str,
    kind: str = "spline",
    objective: str = "energy",
    *,
    durations: Sequence[float] | None = None,
    span: tuple[float, float, int] | None = None,
    seed: int = 0,
    budget: int = POINT_BUDGET,
    plan_budget: int = PLAN_BUDGET,
    closed_loop: ClosedLoop | None = None,
    callback: Callable[[FrontPoint], None] | None = None,
) -> Front:
    """The front of ``objective`` against the duration for ``kind`` (module docstring).

    ``budget``: CMA-ES closed-loop runs per duration; ``plan_budget``: the spline kind's for T*
    (neither is used by the free kind: :mod:`.free_front`); ``callback`` is called with each
    point as it is found."""
    from dualarm.plan.optimize import optimize

    sc = as_scenario(scenario)
    check_objective(objective)
    check_tradeoff_kind(kind)
    if durations is None and span is not None:
        check_span(span)
    if int(budget) < 0:
        raise DualArmError(f"the budget per duration must be >= 0, got {budget}")
    t0 = time.perf_counter()
    loop = closed_loop or ClosedLoop(sc)
    if kind == "free":  # the fixed-duration OCP (its own module)
        from dualarm.plan.tradeoff.free_front import free_front

        return free_front(sc, objective, durations=durations, span=span, seed=seed,
                          closed_loop=loop, callback=callback)  # fmt: skip
    opts = {"budget": int(plan_budget)} if kind == "spline" else None
    res = optimize(sc, kind, _METHODS.get(kind), seed=seed, closed_loop=loop, options=opts)
    T_star = res.duration
    Ts = sweep_durations(T_star, durations, span)
    fit = fit_time_law(res.reference, sc.task.start, sc.task.goal, CONTROL_POINTS)
    points: list[FrontPoint] = []
    prev: np.ndarray | None = None
    for k, T in enumerate(Ts):
        problem = FixedDuration(sc, loop, objective, float(T))
        starts = [fit] + ([prev] if prev is not None else [])
        b = minimise_at_duration(
            problem, time_scaled(res.reference, float(T)), starts, budget=int(budget),
            seed=seed + k,
        )  # fmt: skip
        J0 = b.naive.measures.value(objective)
        if b.best is not None:
            J = b.best.measures.value(objective)
            saving = (J0 - J) / J0 if J0 > 0 else 0.0
            prev = b.control_points if b.control_points is not None else fit
        else:
            J, saving = float("nan"), float("nan")
        p = FrontPoint(
            duration=float(T),
            objective=objective,
            value=J,
            measures=b.best.measures if b.best else None,
            naive=b.naive.measures,
            feasible=b.best is not None,
            saving_vs_stretched=max(0.0, saving) if np.isfinite(saving) else saving,
            method=b.method,
            min_margin=b.best.min_margin if b.best else b.naive.min_margin,
            rollouts=b.rollouts,
            control_points=None if b.control_points is None else tuple(b.control_points),
        )
        points.append(p)
        if callback is not None:
            callback(p)
    dom = ~nondominated(np.array([[p.duration, p.value] for p in points]))
    points = [_with(p, dominated=bool(d)) for p, d in zip(points, dom, strict=True)]
    spent = sum(p.rollouts for p in points)
    return Front(
        sc.name, kind, objective, T_star, tuple(points), int(res.evaluations),
        int(res.evaluations) + spent, time.perf_counter() - t0, int(seed),
    )  # fmt: skip


def _with(p: FrontPoint, **kw: Any) -> FrontPoint:
    import dataclasses

    return dataclasses.replace(p, **kw)
