"""``optimize``: the shortest feasible motion time T_f (eq. 18) under eq. 19, by GA, bisection or
the exact open-loop formula; with ``robust``, the shortest T_f feasible on every plant sampled
from the scenario's [uncertainty] set (:mod:`dualarm.plan.robust`). Units: s."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan.ga import GAOptions, GenerationStats, ga_minimize
from dualarm.plan.plants import PlantSet, require_uncertainty
from dualarm.plan.problem import DurationProblem, Evaluation
from dualarm.plan.result import PlanResult
from dualarm.plan.robust import RobustProblem, Solve, robust_plan
from dualarm.plan.search import bisect, exact
from dualarm.scenario import Scenario, load_scenario
from dualarm.sim import ClosedLoop
from dualarm.version import __version__

METHODS = ("ga", "bisect", "exact")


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


def optimize(
    scenario: Scenario | str,
    trajectory: str = "quintic",
    method: str = "ga",
    loop: str | None = None,
    seed: int = 0,
    *,
    bounds: tuple[float, float] | None = None,
    tol: float = 1e-6,
    callback: Callable[[GenerationStats], None] | None = None,
    closed_loop: ClosedLoop | None = None,
    robust: bool = False,
    plants: PlantSet | None = None,
) -> PlanResult:
    """Shortest feasible duration of the scenario's task with a ``trajectory`` polynomial.

    Parameters
    ----------
    method : "ga" (the paper's genetic algorithm, MATLAB ga semantics), "bisect" (to ``tol``
        seconds) or "exact" (the open-loop optimum in closed form)
    loop : "closed" (controller in the loop; default for ga and bisect) or "open" (inverse
        dynamics of the reference; the only loop for exact)
    seed : seeds the GA (the plant's noise has its own seed in the scenario)
    bounds : search interval [s]; default the scenario's optimizer.duration_bounds
    callback : called after each GA generation
    closed_loop : the scenario's :class:`~dualarm.sim.ClosedLoop` when the caller already
        built it (docs/architecture.md: build it once, pass it down)
    robust : feasible on all N plants sampled from the scenario's [uncertainty] set, certified
        and validated (``PlanResult.robust``; ga and bisect, closed loop only)
    plants : the training plants (:class:`~dualarm.plan.plants.PlantSet`); default the N drawn

    Raises
    ------
    InfeasibleError : no duration in the bounds is feasible (exit code 1 on the CLI)
    ScenarioError : ``robust`` on a scenario without [uncertainty] (exit code 2)
    """
    sc = load_scenario(scenario) if isinstance(scenario, str) else scenario
    loop, lo, hi = _checked(sc, method, loop, bounds, robust)
    problem = DurationProblem(sc, trajectory, loop, closed_loop=closed_loop)
    t_start = time.perf_counter()
    summary = None
    history: tuple[GenerationStats, ...] = ()
    if robust:
        solve = _inner_search(method, (lo, hi), tol, seed, callback)
        search, summary = robust_plan(
            problem, solve, (lo, hi), tol=tol, exact_minimum=method == "bisect", plants=plants
        )
        ev, history, notes = search.evaluation, search.history, search.notes
        evaluations = problem.evaluations + summary.rollouts  # rollouts, nominal and sampled
    elif method == "ga":
        ev, evaluations, history, notes = _run_ga(problem, lo, hi, seed, callback)
    else:
        res = exact(problem) if method == "exact" else bisect(problem, (lo, hi), tol)
        if not (lo <= res.duration <= hi):
            raise InfeasibleError(
                f"the exact open-loop optimum {res.duration:.6g} s lies outside "
                f"the bounds [{lo:g}, {hi:g}] s"
            )
        ev, evaluations, notes = res.evaluation, res.evaluations, res.notes
    wall = time.perf_counter() - t_start
    m = ev.margins
    return PlanResult(
        scenario=sc.name,
        trajectory=trajectory,
        method=method,
        loop=loop,
        seed=seed if method == "ga" else None,
        duration=ev.duration,
        feasible=ev.feasible,
        reference=problem.trajectory(ev.duration),
        binding=m.binding if m.completed else None,
        margins=m.by_kind,
        evaluations=evaluations,
        wall_time=wall,
        version=__version__,
        history=history,
        notes=notes,
        robust=summary,
    )


def _checked(
    sc: Scenario,
    method: str,
    loop: str | None,
    bounds: tuple[float, float] | None,
    robust: bool,
) -> tuple[str, float, float]:
    """The loop (its default for the method) and the bounds, after checking the arguments."""
    if method not in METHODS:
        raise DualArmError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if loop is None:
        loop = "open" if method == "exact" else "closed"
    if method == "exact" and loop != "open":
        raise DualArmError(
            "the exact method is the open-loop optimum: use loop 'open', or "
            "'bisect' for the exact closed-loop answer"
        )
    if robust:
        _check_robust(sc, method, loop)
    lo, hi = bounds if bounds is not None else sc.optimizer.duration_bounds
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise DualArmError(f"duration bounds must satisfy 0 < lower < upper, got [{lo}, {hi}]")
    return loop, float(lo), float(hi)


def _check_robust(sc: Scenario, method: str, loop: str) -> None:
    """Bad input (exit 2) unless a robust plan can be made: closed loop, ga or bisect, and an
    [uncertainty] section."""
    if method == "exact" or loop != "closed":
        raise DualArmError(
            "robust planning runs the closed loop on sampled plants: the exact method and the "
            "open loop use the controller's model only; use --method bisect or ga"
        )
    require_uncertainty(sc)


def _inner_search(
    method: str,
    bounds: tuple[float, float],
    tol: float,
    seed: int,
    callback: Callable[[GenerationStats], None] | None,
) -> Solve:
    """The search a robust plan runs on its active plants: bisection on the bracket it is
    given, or the GA on the whole interval ``bounds`` (MATLAB ga semantics)."""

    def solve(rp: RobustProblem, lo: float, hi: float) -> tuple[Any, ...]:
        if method == "bisect":
            res = bisect(rp, (lo, hi), tol, check_monotone=False)  # type: ignore[arg-type]
            return res.evaluation, res.evaluations, (), res.notes
        return _run_ga(rp, bounds[0], bounds[1], seed, callback)  # type: ignore[arg-type]

    return solve  # type: ignore[return-value]


def _run_ga(
    problem: DurationProblem,
    lo: float,
    hi: float,
    seed: int,
    callback: Callable[[GenerationStats], None] | None,
) -> tuple[Evaluation, int, tuple[GenerationStats, ...], tuple[str, ...]]:
    cache: dict[float, Evaluation] = {}

    def evaluate(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        evs = problem.evaluate(X[:, 0])
        for e in evs:
            cache[e.duration] = e
        return X[:, 0].copy(), np.array([e.violation for e in evs])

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
