"""From an open-loop time-optimal reference to one the closed loop executes inside every limit.

A reference that is time-optimal for the controller's *model* puts the feed-forward torque on
its limit along whole arcs; the controller then adds feedback (tracking transients, a plant that
differs from the model) and exceeds the limit (eq. 19 fails). The machinery here is shared by
the ``topp`` and ``free`` kinds (docs/architecture.md, "Trajectory kinds"):

- :func:`feedback_runs`: simulate a reference on every plant and split the controller's torque
  τ into the feed-forward part τ_ff (the model's inverse dynamics of the reference, eq. 4, 8)
  and the feedback part u = τ - τ_ff, sample by sample.
- :func:`make_executable`: learn margins from the closed loop for a planner
  ``plan(torque_max (6,)) -> Trajectory`` (open loop, time-optimal under those limits): plan
  with the nominal limits, simulate on every plant, measure per joint how far the closed loop's
  peak |τ| goes beyond the limits the plan was given (the worst plant counts), shrink the limits
  by that plus a safety (``SAFETY`` of the limit), re-plan; a few times.
- :func:`tighten`: the final step, always: bisect a time stretch of the last reference (exact for
  a piecewise polynomial, :func:`~dualarm.trajectory.timelaw.time_scaled`) so that the answer is
  feasible on every plant by the same eq. 19 check as every other kind (``ClosedLoop.run``
  margins) and 10 tol faster is not. The answer therefore never rests on the learned margins:
  they only bring the reference close, the closed-loop bisection decides.

Several plants (closed loops of scenarios that share the controller's model and the task, e.g.
sampled plant variants) are handled alike: feasible means feasible on all, margins are the
worst over them. Units: s, N m.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan.search.duration_problem import Evaluation
from dualarm.plan.search.duration_search import bisect
from dualarm.progress import tell
from dualarm.scenario import as_array
from dualarm.sim import ClosedLoop, Margins
from dualarm.trajectory.polynomial import Trajectory
from dualarm.trajectory.timelaw import time_scaled

SAFETY = 0.002
"""Extra margin on every torque limit, as a fraction of the limit, when re-planning."""
ITERATIONS = 4
"""Re-plans after the first (nominal) plan in :func:`make_executable`."""
STRETCH_TOL = 1e-5
"""Relative tolerance of the final time-stretch bisection (of the duration)."""
BRACKET = (0.5, 0.75, 0.9, 0.97, 1.0, 1.02, 1.05, 1.1, 1.25, 1.5, 2.0, 3.0)
"""Stretch factors tried in one batch to bracket the feasible duration before bisecting."""

Planner = Callable[[np.ndarray], Trajectory]
"""An open-loop planner: torque limits (6,) [N m] in, a time-optimal reference out."""


def as_closed_loops(closed_loops: ClosedLoop | Sequence[ClosedLoop]) -> list[ClosedLoop]:
    """The plants as a non-empty list; DualArmError unless they share the controller's limits
    and the task (the first one's model is the controller's)."""
    loops = [closed_loops] if isinstance(closed_loops, ClosedLoop) else list(closed_loops)
    if not loops:
        raise DualArmError("no plant (closed loop) to verify on")
    ref = loops[0]
    task = ref.scenario.task
    for k, cl in enumerate(loops[1:], start=2):
        same_task = np.array_equal(as_array(cl.scenario.task.start), as_array(task.start)) and (
            np.array_equal(as_array(cl.scenario.task.goal), as_array(task.goal))
        )
        if not same_task or not cl.model.limits.equals(ref.model.limits):
            raise DualArmError(
                f"plant {k} ({cl.scenario.name}) has another task or other limits than plant 1"
            )
    return loops


def worst_margins(margins: Sequence[Margins]) -> Margins:
    """Per constraint and joint the smallest margin over plants (with its time and value);
    the status of the first plant that did not complete, else 0."""
    stack = np.stack([m.margin for m in margins])  # (P, 3, 6)
    k = np.argmin(np.where(np.isnan(stack), np.inf, stack), axis=0)

    def pick(attr: str) -> np.ndarray:
        return np.take_along_axis(np.stack([getattr(m, attr) for m in margins]), k[None], 0)[0]

    bad = [m for m in margins if m.status != 0]
    first = bad[0] if bad else margins[0]
    return Margins(
        pick("margin"), pick("time"), pick("value"), margins[0].limits, first.status, first.reason
    )


@dataclass(frozen=True, eq=False)
class FeedbackRun:
    """One plant executing a reference: sample times t (N,) [s], the reference z_ref (N, 3),
    the controller's torque tau (N, 6) and its feedback part u = tau - tau_ff (N, 6) [N m];
    ``status`` 0 when the rollout completed; ``feasible`` when it also met eq. 19."""

    t: np.ndarray
    z_ref: np.ndarray
    tau: np.ndarray
    u: np.ndarray
    status: int
    feasible: bool


def feedback_runs(trajectory: Trajectory, loops: Sequence[ClosedLoop]) -> list[FeedbackRun]:
    """Simulate ``trajectory`` on every plant, recording the controller's torque and the
    feedback part of it (the feed-forward is the first loop's model: the controller's)."""
    tr = trajectory
    runs = []
    for cl in loops:
        bm, rec = cl.run([tr], record=True)
        assert rec is not None
        n = int(bm.samples[0])
        t = cl.times(tr.t0, tr.breaks[-1])[:n]
        z, zd, zdd = tr.evaluate(t)
        _, _, tau_ff = loops[0].planned_inverse_dynamics(z, zd, zdd)
        tau = rec["tau"][0, :n]
        st = int(bm.status[0])
        ok = st == 0 and bool(np.all(bm.margin[0] >= 0.0))
        runs.append(FeedbackRun(t, z, tau, tau - tau_ff, st, ok))
    return runs


class StretchProblem:
    """Durations -> margins of one reference stretched in time, on every plant (the interface
    :func:`~dualarm.plan.search.duration_search.bisect` needs, as
    :class:`~dualarm.plan.search.duration_problem.DurationProblem`). ``evaluations`` counts
    closed-loop rollouts (durations x plants)."""

    loop = "closed"

    def __init__(self, base: Trajectory, loops: Sequence[ClosedLoop], kind: str) -> None:
        self.base = base
        self.loops = list(loops)
        self.kind = kind
        self.scenario = self.loops[0].scenario
        self.evaluations = 0

    def trajectory(self, duration: float) -> Trajectory:
        return time_scaled(self.base, duration)

    def evaluate(
        self, durations: np.ndarray | list[float], *, stop_on_violation: bool = False
    ) -> list[Evaluation]:
        T = np.atleast_1d(np.asarray(durations, dtype=float))
        if not np.all(np.isfinite(T)) or np.any(T <= 0):
            raise DualArmError(f"durations must be finite and > 0 s, got {T}")
        trajs = [self.trajectory(float(d)) for d in T]
        per_plant = []
        for cl in self.loops:
            bm, _ = cl.run(trajs, record=False, stop_on_violation=stop_on_violation)
            per_plant.append(
                [
                    Margins(
                        bm.margin[b],
                        bm.times[b],
                        bm.value[b],
                        cl.model.limits,
                        int(bm.status[b]),
                        cl.status_text(int(bm.status[b])),
                    )
                    for b in range(len(T))
                ]
            )
        self.evaluations += len(T) * len(self.loops)
        return [
            Evaluation(float(d), worst_margins([p[b] for p in per_plant])) for b, d in enumerate(T)
        ]


@dataclass(frozen=True, eq=False)
class Tightened:
    """The shortest feasible stretch of a reference: the stretched ``trajectory``, its
    ``evaluation`` (worst over plants), the factor ``stretch`` = duration / base duration, the
    closed-loop rollouts spent, whether feasibility was monotone around it, and notes."""

    trajectory: Trajectory
    evaluation: Evaluation
    stretch: float
    evaluations: int
    monotone: bool
    notes: tuple[str, ...]


def tighten(
    base: Trajectory, loops: Sequence[ClosedLoop], kind: str, *, tol: float = STRETCH_TOL
) -> Tightened:
    """Bisect the time stretch of ``base`` to the shortest duration feasible on every plant
    (to ``tol`` relative). InfeasibleError when even 3 x its duration is infeasible."""
    problem = StretchProblem(base, loops, kind)
    T = base.duration
    evs = problem.evaluate(T * np.asarray(BRACKET))
    feas = [e.feasible for e in evs]
    if not any(feas):
        m = evs[-1].margins
        why = m.reason or f"binding: {m.binding.describe()}"
        raise InfeasibleError(
            f"the {kind} reference is infeasible on the closed loop even stretched to "
            f"{evs[-1].duration:.4g} s: {why}"
        )
    first = feas.index(True)
    hi = evs[first].duration
    lo = evs[first - 1].duration if first > 0 else 0.5 * hi
    label = f"{kind}: time stretch on the closed loop, round"
    res = bisect(problem, (lo, hi), tol * T, callback=lambda r: tell(label, r.round, r.rounds))
    return Tightened(
        problem.trajectory(res.duration),
        res.evaluation,
        res.duration / T,
        problem.evaluations,
        res.monotone,
        res.notes,
    )


@dataclass(frozen=True, eq=False)
class Executable:
    """A closed-loop-verified reference and how it was found.

    ``open_duration`` is the planner's own optimum under the nominal limits (open loop);
    ``planned_duration`` the last plan's, before the stretch; ``history`` one entry per plan
    (the torque limits it was given, its duration, the closed loop's peak |τ|/τmax per joint).
    """

    trajectory: Trajectory
    evaluation: Evaluation
    open_duration: float
    planned_duration: float
    stretch: float
    evaluations: int
    monotone: bool
    notes: tuple[str, ...]
    history: tuple[dict[str, Any], ...] = field(default=())
    plants: int = 1

    def to_dict(self) -> dict[str, Any]:
        return {
            "open_duration": self.open_duration,
            "planned_duration": self.planned_duration,
            "stretch": self.stretch,
            "plants": self.plants,
            "closed_loop_evaluations": self.evaluations,
            "monotone": self.monotone,
            "plans": list(self.history),
        }


def peak_ratio(runs: Sequence[FeedbackRun], tmax: np.ndarray) -> np.ndarray:
    """(6,) the largest |τ|/τmax of each joint over the plants' rollouts."""
    return np.max([np.nanmax(np.abs(r.tau), axis=0) for r in runs], axis=0) / tmax


def make_executable(
    plan: Planner,
    closed_loops: ClosedLoop | Sequence[ClosedLoop],
    *,
    kind: str = "reference",
    iterations: int = ITERATIONS,
    safety: float = SAFETY,
    settle: float | None = None,
) -> Executable:
    """A reference from ``plan`` that the closed loop of every plant executes within eq. 19.

    Per joint j the limits given to the planner become
    τ_j <- min(τmax_j, τmax_j - (peak_j - τ_j) - safety τmax_j), with peak_j the largest
    |τ_j| of the closed loop over the plants when executing the last plan: the feedback the
    closed loop adds beyond the plan's own limit is taken off the nominal limit. After
    ``iterations`` re-plans (fewer when the limits settle to 1e-4 of τmax, or with ``settle``
    when a plan's duration is within ``settle`` (relative) of the previous plan's) the last plan is
    tightened by the time-stretch bisection (:func:`tighten`). Limits under which the planner
    finds no motion (InfeasibleError after the first plan) are moved back halfway towards the
    last limits that planned.
    """
    loops = as_closed_loops(closed_loops)
    tmax = loops[0].model.limits.tau_max.copy()
    limits = tmax.copy()
    history: list[dict[str, Any]] = []
    evaluations = 0
    tr = None
    planned = limits  # the last limits the planner found a motion under
    previous = None  # the duration of the last plan
    for it in range(int(iterations) + 1):
        tell(f"{kind}: closed-loop verification, re-plan", it + 1, int(iterations) + 1)
        try:
            candidate = plan(limits.copy())
        except InfeasibleError:
            if tr is None:
                raise
            # the shrunk limits leave no motion (e.g. below the static torque of a heavier
            # plant): step back halfway towards the last limits that planned
            history.append({"torque_limits": limits.tolist(), "duration": None})
            limits = 0.5 * (limits + planned)
            continue
        tr, planned = candidate, limits
        runs = feedback_runs(tr, loops)
        evaluations += len(loops)
        peak = peak_ratio(runs, tmax) * tmax
        history.append(
            {
                "torque_limits": limits.tolist(),
                "duration": tr.duration,
                "peak_torque_ratio": (peak / tmax).tolist(),
            }
        )
        new = np.minimum(tmax, tmax - (peak - limits) - safety * tmax)
        settled = (
            settle is not None
            and previous is not None
            and (abs(tr.duration - previous) <= settle * tr.duration)
        )
        if it == iterations or settled or np.all(np.abs(new - limits) <= 1e-4 * tmax):
            break
        previous = tr.duration
        limits = new
    assert tr is not None
    final = tighten(tr, loops, kind)
    return Executable(
        final.trajectory,
        final.evaluation,
        float(history[0]["duration"]),
        tr.duration,
        final.stretch,
        evaluations + final.evaluations,
        final.monotone,
        final.notes,
        tuple(history),
        len(loops),
    )


def check_within_bounds(label: str, duration: float, bounds: tuple[float, float]) -> None:
    """InfeasibleError when a verified kind's answer ``duration`` [s] lies outside the search
    interval ``bounds`` [s] (``label`` names the answer in the message)."""
    lo, hi = bounds
    if not (lo <= duration <= hi):
        raise InfeasibleError(
            f"the {label} optimum {duration:.6g} s lies outside the bounds [{lo:g}, {hi:g}] s"
        )
