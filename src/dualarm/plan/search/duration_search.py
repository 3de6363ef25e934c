"""Deterministic searches for the shortest feasible duration T_f.

- :func:`bisect`: bisection on T_f (closed or open loop), with a check that feasibility is
  monotone around the answer.
- :func:`exact`: the open-loop optimum in closed form along the fixed path (docs/architecture.md, "The exact optimum").
Units: s.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from dualarm.errors import InfeasibleError
from dualarm.plan.search.duration_problem import DurationProblem, Evaluation

POINTS_PER_ROUND = 3
"""Interior points evaluated per bisection round, as one batch (parallel in the closed loop)."""


class SearchProblem(Protocol):
    """What :func:`bisect` needs of a problem: ``evaluate`` (a batch of durations [s] -> their
    evaluations), the count ``evaluations``, and the ``kind`` and ``loop`` its messages name.
    :class:`DurationProblem` has it, and so do the robust problem over sampled plants and the
    time stretch of a reference on the closed loop
    (:class:`~dualarm.plan.kinds.verify.StretchProblem`)."""

    kind: str
    loop: str
    evaluations: int

    def evaluate(
        self, durations: np.ndarray | list[float], *, stop_on_violation: bool = False
    ) -> list[Evaluation]: ...


@dataclass(frozen=True)
class BisectRound:
    """Progress of a bisection: the bracket [lo, hi] [s] after ``round`` rounds, and
    ``rounds`` the number of rounds it needs in all to reach its tolerance."""

    round: int
    rounds: int
    lo: float
    hi: float
    evaluations: int


def bisect_rounds(lo: float, hi: float, tol: float) -> int:
    """Rounds a bisection of [lo, hi] needs to reach ``tol`` (each divides the bracket by
    POINTS_PER_ROUND + 1)."""
    if hi - lo <= tol:
        return 0
    return int(np.ceil(np.log((hi - lo) / tol) / np.log(POINTS_PER_ROUND + 1)))


@dataclass(frozen=True)
class SearchResult:
    """Shortest feasible duration found, its evaluation and how the search went."""

    duration: float
    evaluation: Evaluation
    evaluations: int
    monotone: bool
    notes: tuple[str, ...]


def bisect(
    problem: SearchProblem,
    bounds: tuple[float, float],
    tol: float = 1e-6,
    callback: Callable[[BisectRound], None] | None = None,
    *,
    check_monotone: bool = True,
) -> SearchResult:
    """Shortest feasible T_f in ``bounds`` to within ``tol`` seconds.

    Each round evaluates POINTS_PER_ROUND interior points of the bracket [infeasible, feasible]
    as one batch; ``callback`` gets a :class:`BisectRound` after each. Raises InfeasibleError
    when the upper bound is infeasible. ``check_monotone`` False skips the check above and
    below the answer (a caller that checks it itself). ``problem`` is a
    :class:`SearchProblem`: anything with DurationProblem's ``evaluate``, ``evaluations``,
    ``kind`` and ``loop`` (the robust problem over sampled plants is one).
    """
    lo, hi = float(bounds[0]), float(bounds[1])
    start = problem.evaluations
    e_lo, e_hi = problem.evaluate([lo, hi])
    if not e_hi.feasible:
        m = e_hi.margins
        why = m.reason or f"binding: {m.binding.describe()}"
        raise InfeasibleError(
            f"no feasible duration in [{lo:g}, {hi:g}] s for the {problem.kind} "
            f"({problem.loop} loop): at the upper bound {hi:g} s, {why}"
        )
    notes: list[str] = []
    if e_lo.feasible:
        notes.append(f"the lower bound {lo:g} s is already feasible: the optimum may lie below it")
        return SearchResult(lo, e_lo, problem.evaluations - start, True, tuple(notes))
    best = e_hi
    total, done = bisect_rounds(lo, hi, tol), 0
    while hi - lo > tol:
        pts = lo + (hi - lo) * np.arange(1, POINTS_PER_ROUND + 1) / (POINTS_PER_ROUND + 1)
        evs = problem.evaluate(pts, stop_on_violation=True)
        feas = [e.feasible for e in evs]
        # the bracket: the last infeasible point before the first feasible one
        first = next((i for i, f in enumerate(feas) if f), None)
        if first is None:
            lo = float(pts[-1])
        else:
            hi = float(pts[first])
            best = evs[first]
            if first > 0:
                lo = float(pts[first - 1])
            if any(not f for f in feas[first:]):
                notes.append(f"feasibility is not monotone inside [{pts[0]:.6g}, {pts[-1]:.6g}] s")
        done += 1
        if callback is not None:
            callback(BisectRound(done, max(total, done), lo, hi, problem.evaluations - start))
    monotone = True
    if check_monotone:
        monotone = _check_monotone(problem, best.duration, float(bounds[1]), tol, notes)
    return SearchResult(best.duration, best, problem.evaluations - start, monotone, tuple(notes))


def _check_monotone(
    problem: SearchProblem, T: float, upper: float, tol: float, notes: list[str]
) -> bool:
    """Feasible above T (a geometric ladder up to the upper bound) and infeasible just below."""
    above = T + (upper - T) * np.array([1e-4, 1e-3, 1e-2, 0.1, 0.3, 1.0])
    below = [max(T - 10 * tol, 1e-9)]
    evs = problem.evaluate(np.concatenate([above, below]))
    bad_above = [e.duration for e in evs[:-1] if not e.feasible]
    ok = not bad_above and not evs[-1].feasible
    if bad_above:
        notes.append(
            "feasibility is not monotone: infeasible again at "
            + ", ".join(f"{d:.6g}" for d in bad_above)
            + " s"
        )
    if evs[-1].feasible:
        notes.append(f"feasible also just below the answer, at {evs[-1].duration:.8g} s")
    return ok


def exact(problem: DurationProblem) -> SearchResult:
    """The open-loop optimum in closed form: T* = max over the path of the duration each
    torque and velocity limit requires (rest-to-rest tasks)."""
    start = problem.evaluations
    prof = problem.profile
    if problem.closed_loop.distribution != "min_norm":
        return _exact_distributed(problem, start)
    T, kind, joint, u = prof.required_duration()
    T, margins = prof.smallest_feasible(T)  # its own margins decide: never contradicted
    evaluation = Evaluation(T, margins)
    notes = (
        f"binding {kind.replace('_', ' ')} of arm {joint // 3 + 1} joint {joint % 3 + 1} "
        f"at u = {u:.6f} (t = {u * T:.6f} s)",
    )
    problem.evaluations = start + 1
    return SearchResult(T, evaluation, 1, True, notes)


def _exact_distributed(problem: DurationProblem, start: int) -> SearchResult:
    """The open-loop optimum with the internal wrench free (DESIGN §13): the smallest T for
    which every point of the path has a distribution inside the limits (one LP per point,
    :func:`~dualarm.plan.path.distributed_path.distributed_polynomial_optimum`), then stepped up
    until the sampled open loop with the controller's own distribution is feasible."""
    from dualarm.plan.path.distributed_path import distributed_polynomial_optimum, grasp_limits_of

    loop = problem.closed_loop
    opt = distributed_polynomial_optimum(
        problem.profile, "optimal", grasp_limits_of(problem.scenario), system=loop.model
    )
    T = float(opt.duration)
    for k in range(60):
        ev = problem.evaluate([T])[0]
        if ev.margins.feasible:
            break
        T *= 1.0 + 1e-9 * 2.0**k
    else:
        raise InfeasibleError(f"no feasible open-loop duration near {opt.duration:.9g} s")
    notes = (
        f"optimal load distribution: LP optimum {opt.duration:.9g} s ({opt.binding}); "
        f"feasible at the controller's samples from {T:.9g} s",
    )
    problem.evaluations = start + 1
    return SearchResult(T, ev, 1, True, notes)
