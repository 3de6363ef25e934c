"""The weighted sum of time and joint jerk (the paper's ref. [12]): min T + w ∫ Σ q⃛² dt.

A point of the time-jerk front: the minimiser of T + w J is where a line of slope -1/w supports
the front (J against T), so it lies on the front's convex hull and a larger w picks a slower,
smoother point. ``w`` is in s per rad² s⁻⁵ (J in rad² s⁻⁵, :mod:`dualarm.sim.measures`).

The decision is the spline kind's interior control points and T in [T*, ``T_SPAN`` T*], T*
the spline kind's own minimum (its answer is the start); each CMA-ES generation is one batch of
closed-loop runs with the arrays recorded, scored by T + w J + ``PENALTY`` T* v (eq. 19, as
the spline kind). The best feasible candidate is the answer, re-run on the closed loop as a
plain stretch evaluation for its margins. Units: s.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import numpy as np

from dualarm.errors import DualArmError
from dualarm.plan.kinds.spline import CONTROL_POINTS
from dualarm.plan.kinds.verify import StretchProblem
from dualarm.plan.result import PlanResult, verified_result
from dualarm.plan.tradeoff.fixed_duration import (
    FixedDuration,
    fit_time_law,
    spline_along_path,
)
from dualarm.scenario import Scenario, as_scenario
from dualarm.sim import ClosedLoop

BUDGET = 600
PENALTY = 10.0
T_SPAN = 2.0
SIGMA0 = 0.05
PLAN_BUDGET = 1500


def weighted_time_jerk(
    scenario: Scenario | str,
    weight: float,
    *,
    seed: int = 0,
    budget: int = BUDGET,
    plan_budget: int = PLAN_BUDGET,
    closed_loop: ClosedLoop | None = None,
) -> PlanResult:
    """The spline motion minimising T + ``weight`` · jerk on the closed loop (module docstring);
    its ``details`` carry the weight, the jerk, the cost and T*."""
    import cma

    from dualarm.plan.optimize import optimize

    w = float(weight)
    if not (np.isfinite(w) and w >= 0):
        raise DualArmError(f"--weight must be a finite number >= 0, got {weight}")
    sc = as_scenario(scenario)
    t0 = time.perf_counter()
    loop = closed_loop or ClosedLoop(sc)
    fastest = optimize(sc, "spline", seed=seed, closed_loop=loop, options={"budget": plan_budget})
    T_star = fastest.duration
    span = (T_star, T_SPAN * T_star)
    problem = FixedDuration(sc, loop, "jerk", T_star)

    def decode(x: np.ndarray) -> tuple[np.ndarray, float]:
        return x[:-1], float(span[0] + np.clip(x[-1], 0, 1) * (span[1] - span[0]))

    best: tuple[float, Any, float] = (np.inf, None, np.nan)

    def scores(X: list[np.ndarray]) -> list[float]:
        nonlocal best
        trs = [spline_along_path(sc, *decode(np.asarray(x))) for x in X]
        out = []
        for s in problem.run(trs):
            c = s.trajectory.duration + w * s.measures.jerk
            if s.feasible and c < best[0]:
                best = (c, s, s.measures.jerk)
            out.append(c + PENALTY * T_star * s.violation if np.isfinite(c) else 1e3 * T_star)
        return out

    fit = fit_time_law(fastest.reference, sc.task.start, sc.task.goal, CONTROL_POINTS)
    x0 = np.append(fit, 0.0)
    scores([x0, np.append(fit, 0.1), np.append(fit, 0.3)])
    n = len(x0)
    rng = np.random.default_rng(seed)
    es = cma.CMAEvolutionStrategy(
        x0 if best[1] is None else np.append(fit, 0.0), SIGMA0,
        {"bounds": [[0.0] * n, [1.0] * n], "maxfevals": int(budget),
         "randn": lambda *shape: rng.standard_normal(shape), "seed": np.nan,
         "verbose": -9, "verb_log": 0, "verb_disp": 0},
    )  # fmt: skip
    while not es.stop() and problem.rollouts < int(budget) + 3:
        X = es.ask()
        es.tell(X, scores(X))
    cost, s, jerk = best
    if s is None:
        raise DualArmError("no feasible spline motion found for the weighted sum")
    check = StretchProblem(s.trajectory, [loop], "spline")
    ev = check.evaluate([s.trajectory.duration])[0]
    details = {
        "objective": "time+jerk",
        "weight": w,
        "jerk": jerk,
        "cost": cost,
        "t_star": T_star,
        "front_point": {"duration": s.trajectory.duration, "jerk": jerk},
        "search_rollouts": problem.rollouts,
    }
    res = verified_result(
        sc.name, "spline", "cmaes", seed, ev, s.trajectory,
        fastest.evaluations + problem.rollouts + check.evaluations, time.perf_counter() - t0,
        notes=(f"weighted sum T + {w:g} jerk (ref. [12]): a point of the time-jerk front",),
        details=details, loop_scenario=loop.scenario,
    )  # fmt: skip
    return dataclasses.replace(res, measures=s.measures)
