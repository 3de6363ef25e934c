"""The ``spline`` kind: a B-spline time law along the straight path, searched on the closed loop.

The reference is z(t) = z0 + S(t / T) Δ with S a clamped B-spline of degree 5 on [0, 1]
(:func:`~dualarm.trajectory.timelaw.spline_time_law`): three control points fixed at 0 and three
at 1 make it rest to rest (S, S', S'' vanish at both ends: zero velocity and acceleration), the
``CONTROL_POINTS`` interior ones (default 8) are free in [0, 1] and sorted, so S is monotone.
The decision vector is those control points and the duration T, all in [0, 1] (T mapped
linearly onto [0.9, 3] x the toppra bound, inside the scenario's duration bounds).

Search: CMA-ES (the maintained ``cma`` package) with box bounds, seeded through its ``randn``
option from ``numpy.random.default_rng(seed)`` (no global random state). Each generation is one
batch of closed-loop rollouts (``ClosedLoop.run``, per plant), scored by an exact L1 penalty

    f = T + ``PENALTY`` · T_bound · v,   v = Σ max(0, -margin) (eq. 19; + 10 when a rollout fails)

(a violation of 1 % of a torque limit costs 10 % of the bound, far above what 1 % of torque buys
in time, so the penalised optimum lies on the feasible boundary). It starts from the spline
fitted (least squares) to the bound's s(t/T), at the smallest duration of a ladder of one batch
that is feasible. It stops at the rollout ``budget`` or cma's own criteria. The best feasible
candidate is then tightened by the closed-loop bisection of a time stretch
(:func:`~dualarm.plan.kinds.verify.tighten`): feasible, and 1e-5 relative faster is not.
Units: s.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan.kinds.kind_options import kind_options
from dualarm.plan.kinds.verify import Tightened, as_closed_loops, check_within_bounds, tighten
from dualarm.plan.path.path_checks import is_rest_to_rest
from dualarm.plan.path.toppra_bound import TimeOptimalBound, bound_on_loop
from dualarm.plan.result import PlanResult, verified_result
from dualarm.plan.search.ga import GenerationStats
from dualarm.scenario import Scenario
from dualarm.sim import ClosedLoop
from dualarm.trajectory.polynomial import Trajectory
from dualarm.trajectory.timelaw import (
    SPLINE_DEGREE,
    along_path,
    spline_control_points,
    spline_knots,
    spline_time_law,
)

CONTROL_POINTS = 8
BUDGET = 3000
"""Candidates the CMA-ES may evaluate (one closed-loop rollout per plant each)."""
SIGMA0 = 0.05
"""Initial CMA-ES step size in the unit box."""
PENALTY = 10.0
T_RANGE = (0.9, 3.0)
"""The searched durations, as multiples of the toppra bound."""
LADDER = (1.0, 1.02, 1.05, 1.1, 1.15, 1.2, 1.3, 1.5, 1.75, 2.0, 2.5, 3.0)


@dataclass(frozen=True)
class SplineOptions:
    """The ``spline`` kind's options (:func:`spline_plan`): free ``control_points`` of the time
    law, the CMA-ES ``budget`` (candidates) and ``popsize`` (None: cma's default)."""

    control_points: int = CONTROL_POINTS
    budget: int = BUDGET
    popsize: int | None = None


@dataclass(frozen=True, eq=False)
class SplinePlan:
    """The verified spline: its free control points, the tightened answer, the bound [s], the
    best duration the search found before tightening, and how the search went."""

    free: np.ndarray
    tightened: Tightened
    bound_duration: float
    search_duration: float
    generations: int
    evaluations: int
    stop: tuple[str, ...]
    history: tuple[GenerationStats, ...]

    def details(self) -> dict[str, Any]:
        t = self.tightened
        T = t.evaluation.duration
        return {
            "bound_duration": self.bound_duration,
            "ratio_to_bound": T / self.bound_duration,
            "degree": SPLINE_DEGREE,
            "knots": spline_knots(len(self.free)).tolist(),
            "control_points": spline_control_points(self.free).tolist(),
            "search_duration": self.search_duration if np.isfinite(self.search_duration) else None,
            "stretch": t.stretch,
            "generations": self.generations,
            "search_evaluations": self.evaluations,
            "stop": list(self.stop),
            "monotone": t.monotone,
        }


def spline_reference(scenario: Scenario, free: np.ndarray, duration: float) -> Trajectory:
    """The spline kind's reference with interior control points ``free`` lasting ``duration``."""
    breaks, coefs = spline_time_law(free, duration)
    return along_path("spline", scenario.task.start, scenario.task.goal, breaks, coefs)


def fit_to_bound(bound: TimeOptimalBound, n_free: int) -> np.ndarray:
    """Interior control points whose S(u) fits the bound's s(u T_bound) (least squares)."""
    from scipy.interpolate import BSpline

    u = np.linspace(0.0, 1.0, 400)
    z = bound.reference()(u * bound.duration)
    d = bound.delta
    s = (z - bound.z0) @ d / (d @ d)
    n_ctrl = n_free + 6
    basis = BSpline(spline_knots(n_free), np.eye(n_ctrl), SPLINE_DEGREE)(u)
    A, rhs = basis[:, 3:-3], s - basis[:, -3:].sum(axis=1)
    p, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    return np.clip(np.sort(p), 0.0, 1.0)


class _Search:
    """Candidates (unit box) -> references -> worst margins over the plants -> penalised T."""

    def __init__(
        self, sc: Scenario, loops: list[ClosedLoop], span: tuple[float, float], ref: float
    ):
        self.sc, self.loops, self.span, self.ref = sc, loops, span, ref
        self.rollouts = 0
        self.best: tuple[float, np.ndarray | None] = (np.inf, None)

    def duration(self, x: np.ndarray) -> float:
        lo, hi = self.span
        return float(lo + np.clip(x[-1], 0.0, 1.0) * (hi - lo))

    def scores(self, X: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        trajs = [spline_reference(self.sc, x[:-1], self.duration(x)) for x in X]
        viol = np.zeros(len(X))
        for cl in self.loops:
            bm, _ = cl.run(trajs, record=False)
            for b in range(len(X)):
                m = bm.margin[b]
                v = float(np.sum(np.maximum(0.0, -m[np.isfinite(m)])))
                v += 10.0 if int(bm.status[b]) not in (0, 1) else 0.0
                viol[b] = max(viol[b], v)
        self.rollouts += len(X) * len(self.loops)
        T = np.array([tr.duration for tr in trajs])
        for b in map(int, np.flatnonzero(viol == 0)):
            if T[b] < self.best[0]:
                self.best = (float(T[b]), np.array(X[b], dtype=float))
        return T + PENALTY * self.ref * viol, viol


def _cma(
    search: _Search,
    start: np.ndarray,
    budget: int,
    seed: int,
    popsize: int | None,
    callback: Callable[[GenerationStats], None] | None,
) -> tuple[tuple[GenerationStats, ...], tuple[str, ...]]:
    """CMA-ES from ``start`` (unit box), one closed-loop batch per generation; returns the
    per-generation statistics and cma's stop reasons (the best feasible is in ``search``)."""
    import cma

    n = len(start)
    rng = np.random.default_rng(seed)
    opts: dict[str, Any] = {
        "bounds": [[0.0] * n, [1.0] * n],
        "maxfevals": budget,
        "randn": lambda *shape: rng.standard_normal(shape),
        "seed": np.nan,  # cma seeds numpy's global generator only when it draws from it
        "verbose": -9,
        "verb_log": 0,
        "verb_disp": 0,
    }
    if popsize is not None:
        opts["popsize"] = int(popsize)
    es = cma.CMAEvolutionStrategy(start, SIGMA0, opts)
    history: list[GenerationStats] = []
    while not es.stop():
        X = es.ask()
        f, v = search.scores(X)
        es.tell(X, f.tolist())
        stats = GenerationStats(
            generation=len(history),
            best=float(np.min(f)),
            mean=float(np.mean(f)),
            feasible=int(np.sum(v == 0)),
            evaluations=search.rollouts,
            best_x=np.array(X[int(np.argmin(f))], dtype=float),
            population=np.array(X, dtype=float),
            scores=f,
        )
        history.append(stats)
        if callback is not None:
            callback(stats)
    return tuple(history), tuple(str(k) for k in es.stop())


def spline_plan(
    scenario: Scenario,
    *,
    closed_loops: ClosedLoop | Sequence[ClosedLoop] | None = None,
    control_points: int = CONTROL_POINTS,
    budget: int = BUDGET,
    seed: int = 0,
    bounds: tuple[float, float] | None = None,
    popsize: int | None = None,
    callback: Callable[[GenerationStats], None] | None = None,
) -> SplinePlan:
    """The fastest spline time law the closed loop of every plant executes (module docstring).

    ``budget``: candidates the CMA-ES may evaluate (one closed-loop rollout per plant each;
    the initial ladder and the final bisection come on top); ``popsize``: cma's default
    (4 + 3 ln n) when None."""
    if not is_rest_to_rest(scenario):
        raise DualArmError(
            "the spline kind needs a rest-to-rest task (zero boundary velocities and accelerations)"
        )
    n = int(control_points)
    if n < 1 or int(budget) < 1:
        raise DualArmError(f"need control_points >= 1 and budget >= 1, got {n}, {budget}")
    loops = as_closed_loops(closed_loops if closed_loops is not None else ClosedLoop(scenario))
    bound = bound_on_loop(scenario, loops[0])
    Tb = bound.duration
    lo, hi = bounds if bounds is not None else scenario.optimizer.duration_bounds
    span = (max(lo, T_RANGE[0] * Tb), min(hi, T_RANGE[1] * Tb))
    if span[0] >= span[1]:
        raise InfeasibleError(
            f"the duration bounds [{lo:g}, {hi:g}] s leave no room above the time-optimal "
            f"bound {Tb:.4g} s"
        )
    search = _Search(scenario, loops, span, Tb)
    p0 = fit_to_bound(bound, n)
    ladder = np.clip(Tb * np.asarray(LADDER), *span)
    X0 = [np.append(p0, (T - span[0]) / (span[1] - span[0])) for T in ladder]
    _, v0 = search.scores(X0)
    start = X0[int(np.argmax(v0 == 0))] if np.any(v0 == 0) else X0[-1]
    history, stop = _cma(search, start, int(budget), seed, popsize, callback)
    T_best, x_best = search.best
    if x_best is None:  # nothing feasible: stretch the start until it is (or give up)
        x_best, T_best = np.asarray(start, dtype=float), np.inf
    base = spline_reference(scenario, x_best[:-1], search.duration(x_best))
    final = tighten(base, loops, "spline")
    return SplinePlan(
        np.sort(np.clip(x_best[:-1], 0.0, 1.0)),
        final,
        Tb,
        T_best,
        len(history),
        search.rollouts,
        stop,
        history,
    )


def plan_spline(
    scenario: Scenario,
    kind: str,
    method: str,
    loop: str,
    seed: int,
    *,
    bounds: tuple[float, float],
    tol: float = 1e-6,
    callback: Callable[[GenerationStats], None] | None = None,
    closed_loop: ClosedLoop | None = None,
    plants: Sequence[ClosedLoop] | None = None,
    options: Mapping[str, Any] | None = None,
) -> PlanResult:
    """The registry's planner of the ``spline`` kind (``tol`` unused: its final stretch is the
    closed-loop bisection to 1e-5 relative); ``options``: :class:`SplineOptions` (:func:`spline_plan`)."""
    o = kind_options(SplineOptions, options, kind)
    t0 = time.perf_counter()
    loops = plants if plants is not None else (closed_loop or ClosedLoop(scenario))
    plan = spline_plan(
        scenario,
        closed_loops=loops,
        control_points=o.control_points,
        budget=o.budget,
        seed=seed,
        bounds=bounds,
        popsize=o.popsize,
        callback=callback,
    )
    t = plan.tightened
    check_within_bounds("spline", t.evaluation.duration, bounds)
    return verified_result(
        scenario.name,
        kind,
        method,
        seed,
        t.evaluation,
        t.trajectory,
        plan.evaluations + t.evaluations,
        time.perf_counter() - t0,
        notes=(f"CMA-ES stopped after {plan.generations} generations ({', '.join(plan.stop)})",)
        + t.notes,
        details=plan.details(),
        history=plan.history,
        loop_scenario=as_closed_loops(loops)[0].scenario,
    )
