"""The motion of one fixed duration T that minimises a measure, along the straight path.

The family is the spline kind's time law (:mod:`dualarm.plan.kinds.spline`): z(t) = z0 +
S(t / T) Δ with S a clamped quintic B-spline whose free control points are the decision (the
paper's quintic 10u³ - 15u⁴ + 6u⁵ is one of them: a degree-5 polynomial lies in the spline
space). T is fixed: this is the ε-constraint form of the trade-off (the time is the
constraint, the measure the objective).

Every candidate is run on the closed loop (``ClosedLoop.run`` with the arrays recorded: one
batch per CMA-ES generation) and scored by an exact L1 penalty, as the spline kind does,

    f = J / J_ref + ``PENALTY`` · v,   v = Σ max(0, -margin) (eq. 19; + 10 when a run fails)

with J the measure of the run (:mod:`dualarm.sim.measures`) and J_ref that of the naive
alternative (the time-optimal motion stretched to T). The naive alternative and the other
``starts`` are evaluated first, so the answer is never worse than any of them; only feasible
runs (completed, every margin >= 0) can be the answer. The search is CMA-ES (``cma``, box
[0, 1]), seeded through its ``randn`` option from ``numpy.random.default_rng(seed)``.
Units: s, J, rad.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from dualarm.scenario import Scenario
from dualarm.sim import ClosedLoop, Measures, measures_from_arrays
from dualarm.trajectory.timelaw import SPLINE_DEGREE, along_path, spline_knots, spline_time_law
from dualarm.trajectory.trajectory import Trajectory

PENALTY = 10.0
SIGMA0 = 0.03
"""Initial CMA-ES step size in the unit box of the control points."""
FIT_SAMPLES = 400
IMPROVEMENT = 1e-9
"""A candidate replaces the best so far when its measure is smaller by this fraction (ties keep
the earlier one: the stretched motion first)."""


@dataclass(frozen=True, eq=False)
class Scored:
    """One candidate run: its reference, measures, violation v of eq. 19 (0: feasible) and
    smallest margin."""

    trajectory: Trajectory
    measures: Measures
    violation: float
    min_margin: float
    margin: np.ndarray | None = None
    """The run's margins of eq. 19 (kinds x 6, :class:`~dualarm.sim.Margins` rows)."""

    @property
    def feasible(self) -> bool:
        return self.violation == 0.0


def spline_along_path(scenario: Scenario, free: np.ndarray, duration: float) -> Trajectory:
    """The spline time law with interior control points ``free`` along the straight path."""
    breaks, coefs = spline_time_law(free, duration)
    return along_path("spline", scenario.task.start, scenario.task.goal, breaks, coefs)


def fit_time_law(
    reference: Trajectory, start: ArrayLike, goal: ArrayLike, n_free: int
) -> np.ndarray:
    """Interior control points whose S(u) fits the time law s(u T) of a straight-path
    ``reference`` (least squares on ``FIT_SAMPLES`` points, clipped to [0, 1] and sorted)."""
    from scipy.interpolate import BSpline

    u = np.linspace(0.0, 1.0, FIT_SAMPLES)
    z = reference(reference.t0 + u * reference.duration)
    z0 = np.asarray(start, dtype=float)
    d = np.asarray(goal, dtype=float) - z0
    s = (z - z0) @ d / (d @ d)
    basis = BSpline(spline_knots(n_free), np.eye(n_free + 6), SPLINE_DEGREE)(u)
    A, rhs = basis[:, 3:-3], s - basis[:, -3:].sum(axis=1)
    p, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    return np.clip(np.sort(p), 0.0, 1.0)


class FixedDuration:
    """Candidates of one duration -> closed-loop runs -> measures and violations.
    ``rollouts`` counts the closed-loop runs."""

    def __init__(self, scenario: Scenario, loop: ClosedLoop, objective: str, duration: float):
        self.sc, self.loop, self.objective, self.duration = scenario, loop, objective, duration
        self.rollouts = 0

    def run(self, trajectories: Sequence[Trajectory]) -> list[Scored]:
        trs = list(trajectories)
        bm, rec = self.loop.run(trs, record=True)
        assert rec is not None
        self.rollouts += len(trs)
        tmax = self.loop.model.limits.tau_max
        out = []
        for b, tr in enumerate(trs):
            t_all = self.loop.times(tr.t0, tr.breaks[-1])
            n = int(bm.samples[b])
            m = bm.margin[b]
            fin = m[np.isfinite(m)]
            v = float(np.sum(np.maximum(0.0, -fin)))
            if int(bm.status[b]) != 0 or n < len(t_all):
                v += 10.0
            meas = measures_from_arrays(
                t_all[:n], rec["qd"][b, :n], rec["tau"][b, :n], tmax, tr.duration
            )
            if not np.isfinite(meas.value(self.objective)):
                v = max(v, 10.0)
            mm = float(np.min(fin)) if fin.size else float("nan")
            out.append(Scored(tr, meas, v, mm, np.array(m, dtype=float)))
        return out

    def splines(self, X: Sequence[np.ndarray]) -> list[Scored]:
        return self.run([spline_along_path(self.sc, x, self.duration) for x in X])


@dataclass(frozen=True, eq=False)
class Best:
    """The best feasible run found at one duration (None: nothing feasible), the naive
    alternative's run, the control points of the best (None when it is a given reference),
    which candidate won, and the closed-loop runs spent."""

    best: Scored | None
    naive: Scored
    control_points: np.ndarray | None
    method: str
    rollouts: int

    def details(self) -> dict[str, Any]:
        cp = self.control_points
        return {"control_points": None if cp is None else cp.tolist(), "rollouts": self.rollouts}


def minimise_at_duration(
    problem: FixedDuration,
    naive: Trajectory,
    starts: Sequence[np.ndarray],
    *,
    budget: int,
    seed: int,
    popsize: int | None = None,
) -> Best:
    """The feasible motion of ``problem.duration`` with the smallest measure: the ``naive``
    reference and the spline ``starts`` (control points), then CMA-ES from the best of them for
    ``budget`` more closed-loop runs (module docstring)."""
    obj = problem.objective
    first = problem.run(
        [naive, *[spline_along_path(problem.sc, p, problem.duration) for p in starts]]
    )
    base = first[0]
    J_ref = base.measures.value(obj)
    if not (np.isfinite(J_ref) and J_ref > 0):
        J_ref = 1.0

    def score(s: Scored) -> float:
        J = s.measures.value(obj)
        return (J / J_ref if np.isfinite(J) else 1e3) + PENALTY * s.violation

    best: tuple[float, Scored | None, np.ndarray | None, str] = (np.inf, None, None, "stretched")
    for k, s in enumerate(first):
        if s.feasible and s.measures.value(obj) < best[0] * (1 - IMPROVEMENT):
            cp = None if k == 0 else np.sort(np.clip(starts[k - 1], 0, 1))
            best = (s.measures.value(obj), s, cp, "stretched" if k == 0 else "start")
    scores = [score(s) for s in first[1:]]
    if starts and budget > 0:
        import cma

        x0 = np.asarray(starts[int(np.argmin(scores))], dtype=float)
        n = len(x0)
        rng = np.random.default_rng(seed)
        opts: dict[str, Any] = {
            "bounds": [[0.0] * n, [1.0] * n],
            "maxfevals": int(budget),
            "randn": lambda *shape: rng.standard_normal(shape),
            "seed": np.nan,
            "verbose": -9,
            "verb_log": 0,
            "verb_disp": 0,
        }
        if popsize is not None:
            opts["popsize"] = int(popsize)
        es = cma.CMAEvolutionStrategy(x0, SIGMA0, opts)
        spent = 0
        while not es.stop() and spent < budget:
            X = es.ask()
            runs = problem.splines(X)
            spent += len(X)
            es.tell(X, [score(s) for s in runs])
            for x, s in zip(X, runs, strict=True):
                if s.feasible and s.measures.value(obj) < best[0] * (1 - IMPROVEMENT):
                    best = (s.measures.value(obj), s, np.sort(np.clip(x, 0, 1)), "cmaes")
    return Best(best[1], base, best[2], best[3], problem.rollouts)
