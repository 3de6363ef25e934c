"""The ``topp`` kind: the time-optimal motion along the straight path, made trackable.

The toppra bound (:mod:`dualarm.plan.path.toppra_bound`) is time-optimal for the controller's model,
but its bang-bang path acceleration and its torques riding the limits make the closed loop exceed
them (about 1 % on ``paper``, 16 % on ``realistic``, where the plant differs from the model). Here:

1. **Smooth.** The time law is the LP of :mod:`dualarm.plan.kinds.topp.phase_lp`: ṡ²(s) a cubic
B-spline
   with 40 knot intervals, under the torque and velocity limits on 1001 grid points, weighted by
   the bound's profile (the time-optimal LP linearised at the bound). Its path acceleration is
   continuous; its duration is within 0.1 % of the bound on ``paper``.
2. **Learn margins from the closed loop.** The reference is simulated on every plant; the
   controller's torque τ is split into feed-forward (the model's inverse dynamics of the
   reference) and feedback u = τ - τ_ff (:func:`~dualarm.plan.kinds.verify.feedback_runs`). Along
   s, u's running maximum U(s) and minimum L(s) (over the plants, samples binned to the grid and
   a window of ``WINDOW`` grid points, ±0.005 in s) shrink the LP's bounds to
   -τmax - L + σ <= τ_ff <= τmax - U - σ, σ = ``SAFETY`` τmax; then re-plan. The first plan's
   feedback (at nominal limits, the most aggressive) is replaced by the second's; from then on
   the margins only grow (running maximum over the iterations), so the iteration settles.
3. **Tighten.** The shortest plan the closed loop already executed within every limit (the
   last plan when none did) is stretched in time by the closed-loop bisection of
   :func:`~dualarm.plan.kinds.verify.tighten`: feasible on every plant by eq. 19, and 1e-5
   relative faster is not. The margins only bring it close; the closed loop decides.

Several plants (:func:`~dualarm.plan.kinds.verify.as_closed_loops`) are handled alike: the
margins come from the worst of them, feasibility means all. Units: s, N m.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan.kinds.kind_options import kind_options
from dualarm.plan.kinds.topp.phase_lp import GRID, INTERVALS, PathLP, PhaseProfile
from dualarm.plan.kinds.verify import (
    FeedbackRun,
    Tightened,
    as_closed_loops,
    check_within_bounds,
    feedback_runs,
    peak_ratio,
    tighten,
)
from dualarm.plan.path.path_checks import is_rest_to_rest
from dualarm.plan.path.path_rows import grasp_limits_of
from dualarm.plan.path.toppra_bound import bound_on_loop
from dualarm.plan.result import PlanResult, verified_result
from dualarm.progress import tell
from dualarm.scenario import Scenario, as_array
from dualarm.sim import ClosedLoop
from dualarm.trajectory.polynomial import Trajectory

WINDOW = 11
"""Grid points of the running max/min of the feedback along s (±0.005 of the path)."""
ITERATIONS = 4
"""Re-plans with learned margins after the first (nominal) plan."""
SAFETY = 0.002
"""Extra margin on every torque bound, as a fraction of τmax."""


@dataclass(frozen=True)
class ToppOptions:
    """The ``topp`` kind's options (:func:`topp_plan`): the LP's ``grid`` points and
    ``intervals`` of its ṡ² spline, the re-plans with learned margins (``iterations``), the
    extra ``safety`` margin (a fraction of τmax) and the running max/min ``window`` (grid
    points)."""

    grid: int = GRID
    intervals: int = INTERVALS
    iterations: int = ITERATIONS
    safety: float = SAFETY
    window: int = WINDOW


@dataclass(frozen=True, eq=False)
class ToppPlan:
    """A closed-loop-verified ``topp`` reference and how it was found.

    ``bound_duration``: toppra's time-optimal duration along the path (open loop);
    ``open_duration``: the smooth profile's at nominal limits; ``planned_duration``: the
    tightened plan's, before the final ``stretch``; ``profile``: that plan's ṡ²(s);
    ``history``: per plan its duration and the closed loop's peak |τ|/τmax per joint.
    """

    tightened: Tightened
    bound_duration: float
    open_duration: float
    planned_duration: float
    profile: PhaseProfile
    history: tuple[dict[str, Any], ...]
    plants: int

    @property
    def duration(self) -> float:
        return self.tightened.evaluation.duration

    def details(self) -> dict[str, Any]:
        """The kind-specific part of the result's JSON (``details``)."""
        t = self.tightened
        return {
            "bound_duration": self.bound_duration,
            "ratio_to_bound": self.duration / self.bound_duration,
            "open_duration": self.open_duration,
            "planned_duration": self.planned_duration,
            "stretch": t.stretch,
            "plants": self.plants,
            "monotone": t.monotone,
            "sd_squared_spline": self.profile.to_dict(),
            "plans": list(self.history),
        }


BACKOFF_STEPS = 6
"""Times the learned margins are moved halfway back when the LP finds no profile under them."""


def feedback_along_s(
    runs: Sequence[FeedbackRun],
    s_grid: np.ndarray,
    start: np.ndarray,
    goal: np.ndarray,
    window: int = WINDOW,
) -> tuple[np.ndarray, np.ndarray]:
    """(U, L), (M, 6) each [N m]: the largest and smallest feedback torque u near each grid
    point s_m over all plants; samples are binned to their nearest grid point, empty bins
    interpolated, then a running max/min over ``window`` grid points."""
    from scipy.ndimage import maximum_filter1d, minimum_filter1d

    z0 = np.asarray(start, dtype=float)
    delta = np.asarray(goal, dtype=float) - z0
    M = len(s_grid)
    hi = np.full((M, 6), -np.inf)
    lo = np.full((M, 6), np.inf)
    for r in runs:
        s = (r.z_ref - z0) @ delta / (delta @ delta)
        k = np.clip(np.rint(s * (M - 1)).astype(int), 0, M - 1)
        ok = np.all(np.isfinite(r.u), axis=1)
        np.maximum.at(hi, k[ok], r.u[ok])
        np.minimum.at(lo, k[ok], r.u[ok])
    for arr in (hi, lo):
        have = np.isfinite(arr[:, 0])
        if not np.any(have):
            raise DualArmError("the closed loop produced no sample to learn margins from")
        for j in range(6):
            arr[:, j] = np.interp(s_grid, s_grid[have], arr[have, j])
    return maximum_filter1d(hi, window, axis=0), minimum_filter1d(lo, window, axis=0)


def topp_plan(
    scenario: Scenario,
    *,
    closed_loops: ClosedLoop | Sequence[ClosedLoop] | None = None,
    grid: int = GRID,
    intervals: int = INTERVALS,
    iterations: int = ITERATIONS,
    safety: float = SAFETY,
    window: int = WINDOW,
) -> ToppPlan:
    """The fastest smooth time law of the straight path the closed loop executes (see the
    module docstring). ``closed_loops``: the plants (default the scenario's own); the first
    one's model is the controller's.

    Raises
    ------
    DualArmError : the task is not rest-to-rest, or the plants do not match;
    InfeasibleError : no smooth profile meets the (reduced) limits, or the closed loop is
        infeasible even stretched 3 x; UnreachableError : the path leaves the workspace.
    """
    if not is_rest_to_rest(scenario):
        raise DualArmError(
            "the topp kind needs a rest-to-rest task (zero boundary velocities and accelerations)"
        )
    loops = as_closed_loops(closed_loops if closed_loops is not None else ClosedLoop(scenario))
    if loops[0].scenario.task != scenario.task:
        raise DualArmError("the closed loops were built for another task")
    start, goal = as_array(scenario.task.start), as_array(scenario.task.goal)
    tmax = loops[0].model.limits.tau_max
    lp_s = np.linspace(0.0, 1.0, int(grid))
    bound = bound_on_loop(scenario, loops[0])  # toppra, on the controller's model
    # the LP weights x_bound^(-3/2), x_bound capped below at 5 % of its peak (the gradient of
    # T = ∫ ds / √x at the bound, finite at the ends)
    x = np.interp(lp_s, bound.s_grid, bound.sd**2)
    w = np.maximum(x, 0.05 * x.max()) ** -1.5
    lp = PathLP(
        loops[0],
        grid,
        intervals,
        weights=w,
        distribution=loops[0].distribution,
        grasp=grasp_limits_of(scenario),
    )
    U = L = np.zeros((len(lp_s), 6))
    history: list[dict[str, Any]] = []
    plans: list[tuple[PhaseProfile, Trajectory, bool]] = []
    U_ok, L_ok = U, L  # the last margins under which the LP found a profile
    for it in range(int(iterations) + 1):
        tell("topp: closed-loop margins, re-plan", it + 1, int(iterations) + 1)
        sig = 0.0 if it == 0 else float(safety)
        for attempt in range(BACKOFF_STEPS + 1):
            try:
                prof = lp.solve(tmax - U - sig * tmax, -tmax - L + sig * tmax)
                break
            except InfeasibleError:
                if it == 0 or attempt == BACKOFF_STEPS:
                    raise
                # learned margins too wide for any profile: halfway back to the last that planned
                U, L = 0.5 * (U + U_ok), 0.5 * (L + L_ok)
        U_ok, L_ok = U, L
        tr = prof.reference(start, goal)
        runs = feedback_runs(tr, loops)
        feasible = all(r.feasible for r in runs)
        plans.append((prof, tr, feasible))
        history.append(
            {
                "duration": tr.duration,
                "feasible": feasible,
                "peak_torque_ratio": peak_ratio(runs, tmax).tolist(),
            }
        )
        if it == int(iterations):
            break
        Un, Ln = feedback_along_s(runs, lp_s, start, goal, int(window))
        if it < 2:
            U, L = Un, Ln
        else:
            U, L = np.maximum(U, Un), np.minimum(L, Ln)
    # the shortest plan the closed loop already executes, else the last one, is tightened
    ok = [p for p in plans if p[2]]
    prof, tr, _ = min(ok, key=lambda p: p[1].duration) if ok else plans[-1]
    final = tighten(tr, loops, "topp")
    return ToppPlan(
        final,
        bound.duration,
        float(history[0]["duration"]),
        tr.duration,
        prof,
        tuple(history),
        len(loops),
    )


def plan_topp(
    scenario: Scenario,
    kind: str,
    method: str,
    loop: str,
    seed: int,
    *,
    bounds: tuple[float, float],
    tol: float = 1e-6,
    callback: Callable[[Any], None] | None = None,
    closed_loop: ClosedLoop | None = None,
    plants: Sequence[ClosedLoop] | None = None,
    options: Mapping[str, Any] | None = None,
) -> PlanResult:
    """The registry's planner of the ``topp`` kind (deterministic: no seed; no search to
    report on or bisect to ``tol``: its final stretch is the closed-loop bisection to 1e-5
    relative); ``options``: :class:`ToppOptions` (:func:`topp_plan`)."""
    o = kind_options(ToppOptions, options, kind)
    t0 = time.perf_counter()
    loops = plants if plants is not None else (closed_loop or ClosedLoop(scenario))
    plan = topp_plan(
        scenario,
        closed_loops=loops,
        grid=o.grid,
        intervals=o.intervals,
        iterations=o.iterations,
        safety=o.safety,
        window=o.window,
    )
    t = plan.tightened
    check_within_bounds("topp", t.evaluation.duration, bounds)
    return verified_result(
        scenario.name,
        kind,
        method,
        None,
        t.evaluation,
        t.trajectory,
        t.evaluations + len(plan.history) * plan.plants,
        time.perf_counter() - t0,
        notes=t.notes,
        details=plan.details(),
        loop_scenario=as_closed_loops(loops)[0].scenario,
    )
