"""Planning the paper's polynomial kinds (cubic, quintic): the shortest feasible motion time T_f
(eq. 18) under eq. 19, by GA, bisection or the exact open-loop formula; robustly, the shortest
T_f feasible on every plant sampled from the scenario's [uncertainty] set
(:mod:`dualarm.plan.robust.scenario_approach`). The registry (:mod:`dualarm.plan.kinds.registry`)
sends ``optimize(trajectory="cubic"|"quintic")`` here. Units: s."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan.kinds.kind_options import NoOptions, kind_options
from dualarm.plan.result import PlanResult
from dualarm.plan.robust.plants import PlantSet
from dualarm.plan.robust.robust_problem import RobustProblem
from dualarm.plan.robust.scenario_approach import Solve, bisection_solve, robust_plan
from dualarm.plan.search.duration_problem import DurationProblem, Evaluation
from dualarm.plan.search.duration_search import BisectRound, bisect, exact
from dualarm.plan.search.ga import GAOptions, GenerationStats, ga_minimize
from dualarm.plan.search.search_preflight import check_bounds
from dualarm.scenario import Scenario
from dualarm.sim import ClosedLoop
from dualarm.version import __version__

METHODS = ("ga", "bisect", "exact")
Progress = Callable[[GenerationStats | BisectRound], None]
"""The progress callback of :func:`plan_polynomial`: each GA generation's statistics, or
each bisection round."""


def ga_options(scenario: Scenario) -> GAOptions:
    """The scenario's [optimizer] settings as GA options (with the default adaptive feasible
    mutation, as MATLAB's ga uses for bounded problems)."""
    o = scenario.optimizer
    return GAOptions(
        population_size=o.population_size,
        max_generations=o.max_generations,
        elite_count=o.elite_count,
        crossover_fraction=o.crossover_fraction,
        function_tolerance=o.function_tolerance,
        max_stall_generations=o.max_stall_generations,
        crossover=o.crossover,
    )


def plan_polynomial(
    sc: Scenario,
    trajectory: str,
    method: str,
    loop: str,
    seed: int,
    *,
    bounds: tuple[float, float],
    tol: float = 1e-6,
    callback: Progress | None = None,
    closed_loop: ClosedLoop | None = None,
    plants: Sequence[ClosedLoop] | None = None,
    options: Mapping[str, Any] | None = None,
) -> PlanResult:
    """Shortest feasible duration of the scenario's task with a ``trajectory`` polynomial
    (arguments checked by :func:`dualarm.plan.optimize.optimize`).

    Raises
    ------
    InfeasibleError : no duration in the bounds is feasible (exit code 1 on the CLI)
    """
    kind_options(NoOptions, options, trajectory)
    if plants is not None:
        raise DualArmError(
            f"the {trajectory} kind plans on the scenario's own plant: several plants are "
            "the robust planner's"
        )
    if method == "exact" and loop != "open":
        raise DualArmError(
            "the exact method is the open-loop optimum: use loop 'open', or "
            "'bisect' for the exact closed-loop answer"
        )
    lo, hi = bounds
    problem = DurationProblem(sc, trajectory, loop, closed_loop=closed_loop)
    warnings = tuple(check_bounds(problem, lo, hi, method))
    t_start = time.perf_counter()
    notes: tuple[str, ...] = ()
    history: tuple[GenerationStats, ...] = ()
    if method == "exact":
        res = exact(problem)
        if not (lo <= res.duration <= hi):
            raise InfeasibleError(
                f"the exact open-loop optimum {res.duration:.6g} s lies outside "
                f"the bounds [{lo:g}, {hi:g}] s"
            )
        ev, evaluations, notes = res.evaluation, res.evaluations, res.notes
    elif method == "bisect":
        res = bisect(problem, (lo, hi), tol, callback=callback)
        ev, evaluations, notes = res.evaluation, res.evaluations, res.notes
    else:
        ev, evaluations, history, notes = _run_ga(problem, lo, hi, seed, callback)
    wall = time.perf_counter() - t_start
    return _result(problem, method, seed, ev, evaluations, wall, history, warnings + notes)


def plan_polynomial_robust(
    sc: Scenario,
    trajectory: str,
    method: str,
    loop: str,
    seed: int,
    *,
    bounds: tuple[float, float],
    tol: float = 1e-6,
    callback: Callable[[GenerationStats], None] | None = None,
    closed_loop: ClosedLoop | None = None,
    plants: PlantSet | None = None,
    options: Mapping[str, Any] | None = None,
) -> PlanResult:
    """The registry's robust planner of cubic and quintic: the shortest T_f feasible on all N
    training plants (``plants``, default the scenario's training stream) by bisection or the
    GA on the active plants (:func:`~dualarm.plan.robust.scenario_approach.robust_plan`), certified
    and validated (``PlanResult.robust``). Arguments checked by
    :func:`dualarm.plan.optimize.optimize` (closed loop, ga or bisect, [uncertainty] present).
    """
    kind_options(NoOptions, options, trajectory)
    problem = DurationProblem(sc, trajectory, loop, closed_loop=closed_loop)
    warnings = tuple(check_bounds(problem, *bounds, method))
    t_start = time.perf_counter()
    solve = _inner_search(method, bounds, tol, seed, callback)
    search, summary = robust_plan(
        problem, solve, bounds, tol=tol, exact_minimum=method == "bisect", plants=plants
    )
    return _result(
        problem,
        method,
        seed,
        search.evaluation,
        problem.evaluations + summary.rollouts,  # rollouts, nominal and sampled
        time.perf_counter() - t_start,
        search.history,
        warnings + search.notes,
        robust=summary,
    )


def _inner_search(
    method: str,
    bounds: tuple[float, float],
    tol: float,
    seed: int,
    callback: Callable[[GenerationStats], None] | None,
) -> Solve:
    """The search a robust plan runs on its active plants: bisection on the bracket it is
    given, or the GA on the whole interval ``bounds`` (MATLAB ga semantics)."""

    if method == "bisect":
        return bisection_solve(tol)

    def solve(rp: RobustProblem, lo: float, hi: float) -> tuple[Any, ...]:
        return _run_ga(rp, bounds[0], bounds[1], seed, callback)  # type: ignore[arg-type]

    return solve


def _run_ga(
    problem: DurationProblem,
    lo: float,
    hi: float,
    seed: int,
    callback: Callable[[GenerationStats], None] | None,
) -> tuple[Evaluation, int, tuple[GenerationStats, ...], tuple[str, ...]]:
    # every duration simulated once: in one dimension a crossover child is a copy of a parent
    # (about 3 of 4 individuals repeat a duration already run), and a rollout depends on its
    # duration only, so a repeat takes the margins of the first run (the same bit for bit)
    cache: dict[float, Evaluation] = {}

    def evaluate(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        T = X[:, 0].tolist()
        new = [d for d in dict.fromkeys(T) if d not in cache]
        if new:
            for e in problem.evaluate(new):
                cache[e.duration] = e
        return X[:, 0].copy(), np.array([cache[d].violation for d in T])

    res = ga_minimize(
        evaluate,
        np.array([lo]),
        np.array([hi]),
        ga_options(problem.scenario),
        seed=seed,
        callback=callback,
    )
    best = float(res.x[0])
    if not res.feasible:
        e = cache.get(best) or problem.evaluate([best])[0]
        why = e.margins.reason or f"binding: {e.margins.binding.describe()}"
        raise InfeasibleError(
            f"the GA found no feasible duration in [{lo:g}, {hi:g}] s for the "
            f"{problem.kind} ({problem.loop} loop); best candidate "
            f"{best:.6g} s: {why}"
        )
    ev = cache.get(best) or problem.evaluate([best])[0]
    notes = (f"GA stopped after {res.generations} generations ({res.stop_reason})",)
    return ev, res.evaluations, res.history, notes


def _result(
    problem: DurationProblem,
    method: str,
    seed: int,
    ev: Evaluation,
    evaluations: int,
    wall_time: float,
    history: tuple[Any, ...],
    notes: tuple[str, ...],
    robust: Any = None,
) -> PlanResult:
    """The PlanResult of a polynomial's search that ended at ``ev`` (its duration [s] and
    margins); ``robust`` the certificate of a robust search."""
    m = ev.margins
    return PlanResult(
        scenario=problem.scenario.name,
        trajectory=problem.kind,
        method=method,
        loop=problem.loop,
        seed=seed if method == "ga" else None,
        duration=ev.duration,
        feasible=ev.feasible,
        reference=problem.trajectory(ev.duration),
        binding=m.binding if m.completed else None,
        margins=m.by_kind,
        evaluations=evaluations,
        wall_time=wall_time,
        version=__version__,
        history=history,
        notes=notes,
        loop_scenario=problem.closed_loop.scenario,
        robust=robust,
    )
