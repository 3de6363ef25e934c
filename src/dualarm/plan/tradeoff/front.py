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
from typing import Any

import numpy as np

from dualarm.errors import DualArmError
from dualarm.plan.kinds.spline import CONTROL_POINTS
from dualarm.plan.tradeoff.fixed_duration import FixedDuration, fit_time_law, minimise_at_duration
from dualarm.plan.tradeoff.front_data import (
    _METHODS,
    PLAN_BUDGET,
    POINT_BUDGET,
    SPAN,
    STRAIGHT_PATH_KINDS,
    Front,
    FrontPoint,
    check_objective,
    check_span,
    check_tradeoff_kind,
    sweep_durations,
)
from dualarm.plan.tradeoff.pareto import nondominated
from dualarm.scenario import Scenario, as_scenario
from dualarm.sim import ClosedLoop
from dualarm.trajectory.timelaw import time_scaled

__all__ = [
    "PLAN_BUDGET",
    "POINT_BUDGET",
    "SPAN",
    "STRAIGHT_PATH_KINDS",
    "Front",
    "FrontPoint",
    "check_objective",
    "check_span",
    "check_tradeoff_kind",
    "sweep_durations",
    "tradeoff_front",
]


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
