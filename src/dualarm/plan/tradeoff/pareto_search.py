"""The multi-objective search against the ε-constraint front, at the same budget of runs.

pymoo's NSGA-II over the spline kind's interior control points and T ∈ [T*, T_max] (T_max the
ε front's longest duration), in the unit box, both objectives minimised: T and the measure J.
Each generation is one batch of closed-loop runs with the arrays recorded (ask and tell), each
objective penalised by eq. 19 as the spline kind does: F = (T + P T* v, J + P J* v), v the
violation, J* the measure at T*. The initial population holds the time-optimal motion (the T*
answer's time law, shared with the ε front, whose runs are not counted for either) at five
durations across the span, the rest Latin-hypercube. The search stops at the ε front's number
of runs beyond T*; its front is the non-dominated feasible runs of every generation (the
archive, not only the last population).

Both fronts are scored by their hypervolume (:func:`.pareto.hypervolume`) in the box from the
ideal (T*, smallest J of either) to the reference point 10 % beyond the worse of the two
fronts' nadirs. A dense front (the search's archive) gains hypervolume over 11 durations for
its density alone, so the search's front is also read at the ε front's durations (its
attainment: the best J no longer than each T_k) and compared point by point. Units: s and the
measure's.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from dualarm.plan.kinds.spline import CONTROL_POINTS
from dualarm.plan.tradeoff.fixed_duration import FixedDuration, fit_time_law, spline_along_path
from dualarm.plan.tradeoff.front import Front
from dualarm.plan.tradeoff.pareto import hypervolume, nondominated
from dualarm.scenario import Scenario
from dualarm.sim import ClosedLoop
from dualarm.trajectory.trajectory import Trajectory

POP_SIZE = 40
PENALTY = 10.0
METHOD = "NSGA-II (pymoo)"


def compare_with_pareto_search(
    scenario: Scenario,
    front: Front,
    *,
    seed: int = 0,
    closed_loop: ClosedLoop | None = None,
    budget: int | None = None,
    t_star_reference: Trajectory | None = None,
) -> Front:
    """``front`` with ``extra["pareto_search"]``: NSGA-II's front, its runs and both
    hypervolumes (module docstring). ``budget`` default: the ε front's runs beyond T*."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.evaluator import Evaluator
    from pymoo.core.problem import Problem
    from pymoo.problems.static import StaticProblem

    from dualarm.plan.optimize import optimize

    t0 = time.perf_counter()
    sc = scenario
    loop = closed_loop or ClosedLoop(sc)
    obj = front.objective
    n_budget = int(budget if budget is not None else front.rollouts - front.plan_rollouts)
    T_lo, T_hi = front.t_star, max(p.duration for p in front.points)
    if T_hi <= T_lo:
        T_hi = T_lo * 1.0 + 1e-6
    ref = t_star_reference
    if ref is None:  # the same T* answer as the front's (deterministic for a seed)
        from dualarm.plan.tradeoff.front import _METHODS, PLAN_BUDGET

        opts = {"budget": PLAN_BUDGET} if front.kind == "spline" else None
        ref = optimize(sc, front.kind, _METHODS.get(front.kind), seed=front.seed,
                       closed_loop=loop, options=opts).reference  # fmt: skip
    fit = fit_time_law(ref, sc.task.start, sc.task.goal, CONTROL_POINTS)
    J_star = front.points[0].naive.value(obj)
    J_star = J_star if np.isfinite(J_star) and J_star > 0 else 1.0
    problem = FixedDuration(sc, loop, obj, T_lo)
    archive: list[tuple[float, float]] = []

    def evaluate(X: np.ndarray) -> np.ndarray:
        Ts = T_lo + np.clip(X[:, -1], 0, 1) * (T_hi - T_lo)
        runs = problem.run([spline_along_path(sc, x[:-1], T) for x, T in zip(X, Ts, strict=True)])
        F = np.empty((len(X), 2))
        for i, s in enumerate(runs):
            J = s.measures.value(obj)
            J = J if np.isfinite(J) else 1e3 * J_star
            F[i] = (Ts[i] + PENALTY * T_lo * s.violation, J + PENALTY * J_star * s.violation)
            if s.feasible:
                archive.append((float(Ts[i]), float(J)))
        return F

    n = CONTROL_POINTS + 1
    rng = np.random.default_rng(seed)
    seeds = np.array([np.append(fit, u) for u in np.linspace(0.0, 1.0, 5)])
    rest = _latin_hypercube(rng, POP_SIZE - len(seeds), n)
    rest[:, :-1] = np.sort(rest[:, :-1], axis=1)
    pb = Problem(n_var=n, n_obj=2, xl=np.zeros(n), xu=np.ones(n))
    algo = NSGA2(pop_size=POP_SIZE, sampling=np.vstack([seeds, rest]))
    algo.setup(pb, termination=("n_evals", n_budget), seed=int(seed), verbose=False)
    while algo.has_next() and problem.rollouts < n_budget:
        pop = algo.ask()
        X = pop.get("X")
        X = X[: max(1, n_budget - problem.rollouts)]
        pop = pop[: len(X)]
        Evaluator().eval(StaticProblem(pb, F=evaluate(np.asarray(X))), pop)
        algo.tell(infills=pop)
    A = np.array(archive, dtype=float).reshape(-1, 2)
    A = A[nondominated(A)] if len(A) else A
    A = A[np.argsort(A[:, 0])] if len(A) else A
    E = np.array([[p.duration, p.value] for p in front.points], dtype=float)
    both = np.vstack([E, A]) if len(A) else E
    ok = both[np.all(np.isfinite(both), axis=1)]
    ideal = np.array([T_lo, ok[:, 1].min()])
    nadir = np.array([T_hi, max(_nadir(E), _nadir(A) if len(A) else -np.inf)])
    refp = nadir + 0.1 * np.maximum(nadir - ideal, 1e-12)
    info = {
        "method": METHOD,
        "rollouts": problem.rollouts,
        "budget": n_budget,
        "population": POP_SIZE,
        "penalty": PENALTY,
        "front": A.tolist(),
        "ideal": ideal.tolist(),
        "reference_point": refp.tolist(),
        "hypervolume_epsilon": hypervolume(E, ideal, refp),
        "hypervolume_search": hypervolume(A, ideal, refp) if len(A) else 0.0,
        "epsilon_rollouts": front.rollouts - front.plan_rollouts,
        **_at_durations(E, A, ideal, refp),
        "wall_time": time.perf_counter() - t0,
    }
    return dataclasses.replace(front, extra={**front.extra, "pareto_search": info})


def _at_durations(
    E: np.ndarray, A: np.ndarray, ideal: np.ndarray, refp: np.ndarray
) -> dict[str, object]:
    """The search's front read at the ε front's durations: at each T_k the smallest J of its
    feasible runs no longer than T_k (its attainment), the hypervolume of those points, and
    per duration which front is lower (relative difference (J_search - J_eps) / J_eps)."""
    att = np.full(len(E), np.nan)
    for k, T in enumerate(E[:, 0]):
        ok = A[:, 0] <= T * (1 + 1e-12) if len(A) else np.zeros(0, bool)
        if np.any(ok):
            att[k] = A[ok, 1].min()
    rel = (att - E[:, 1]) / E[:, 1]
    S = np.column_stack([E[:, 0], att])
    return {
        "search_at_durations": att.tolist(),
        "relative_difference_at_durations": rel.tolist(),
        "epsilon_lower_at": int(np.sum(rel > 0)),
        "search_lower_at": int(np.sum(rel < 0)),
        "hypervolume_search_at_durations": hypervolume(S, ideal, refp),
    }


def _nadir(F: np.ndarray) -> float:
    F = F[np.all(np.isfinite(F), axis=1)]
    return float(F[nondominated(F), 1].max()) if len(F) else -np.inf


def _latin_hypercube(rng: np.random.Generator, m: int, n: int) -> np.ndarray:
    """``m`` points of a Latin hypercube in [0, 1]^n."""
    if m <= 0:
        return np.empty((0, n))
    cut = (np.arange(m)[:, None] + rng.random((m, n))) / m
    for j in range(n):
        cut[:, j] = cut[rng.permutation(m), j]
    return cut
