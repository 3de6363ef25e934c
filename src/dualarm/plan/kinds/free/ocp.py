"""The free-path minimum-time motion: an open-loop planner over the object motion z(t).

The path is free: the fastest rest-to-rest motion from the task's start to its goal under the
torque limits of the controller's own torque map (the minimum-norm inverse dynamics of eq. 4,
8, as ``exact`` uses it; with ``load_distribution = "optimal"`` plus the internal wrench, free at
every constraint point, and re-checked with the best one per sample,
:func:`~dualarm.plan.kinds.free.ocp_checks.distributed_torque`), the joint velocity and angle limits of eq. 19, and reach (both wrists
inside their annuli, |sin q_i2| >= ``sin_margin``). It is a lower bound for every time law on
every path, in particular for the straight path's time-optimal bound
(:func:`dualarm.plan.path.toppra_bound.time_optimal_bound`).

Algorithm (the NLP is :class:`dualarm.plan.kinds.free.ocp_problem.FreePathProblem`):

1. minimum time T* with jerk piecewise constant on N equal intervals (z(t) piecewise cubic,
   ż and z̈ continuous), constraints at the nodes and at ``subpoints`` points inside every
   interval, from the straight-path bound's own motion sampled at the nodes (or a previous
   solution). The straight-path quintic at the bound's duration, tried first, is far from
   feasible in torque and made IPOPT run off (T to 30 x the optimum, no convergence);
2. the time-optimal answer chatters between saturations of different joints; a second solve at
   the fixed duration (1 + SLACK) T* minimises the integral of the squared jerk, which
   removes the jerk peaks of the switches (the jerk energy halves at N = 100) and leaves a
   reference the controller can track;
3. a fine re-check on ``check_points`` uniform samples (the compiled inverse dynamics of
   :meth:`dualarm.sim.ClosedLoop.inverse_dynamics`); when the torque (or velocity) ratio still
   exceeds 1 + ``TORQUE_TOLERANCE`` between the constraint points, every torque limit given to
   the NLP is shrunk by the measured excess and steps 1-2 are repeated (warm-started), at most
   ``backoffs`` times. The limits scale used is reported.

The answer is the open loop; making it executable on the closed loop (margins learned from
simulation) is the caller's business. Units: s, m, rad, rad/s, N m.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan.kinds.free.ocp_checks import (
    check_torque_max,
    distributed_torque,
    fine_check,
    static_check,
)
from dualarm.plan.kinds.free.ocp_problem import (
    DEFAULT_INTERVALS,
    DEFAULT_SIN_MARGIN,
    DEFAULT_SUBPOINTS,
    FreePathProblem,
    FreePathSolution,
)
from dualarm.plan.path.toppra_bound import TORQUE_TOLERANCE, TimeOptimalBound
from dualarm.sim import ClosedLoop
from dualarm.trajectory.polynomial import Trajectory

__all__ = [
    "FreePathInfo",
    "FreePathProblem",
    "check_torque_max",
    "distributed_torque",
    "fine_check",
    "free_path_trajectory",
    "static_check",
]

SLACK = 1e-4
"""Relative extra duration of the jerk-smoothing solve: T = (1 + SLACK) T*."""


@dataclass(frozen=True, eq=False)
class FreePathInfo:
    """What the free-path planner did, and the fine re-check of its answer.

    duration : T of the returned trajectory [s]; optimum : T* of the minimum-time solve [s]
    intervals, subpoints : N and the constraint points inside each interval
    status, iterations : IPOPT's status and iterations of the returned (last) solve;
    status_time : the status of the last minimum-time solve; total_iterations : all solves
    solve_wall_time : seconds in IPOPT, every solve; build_time : seconds to build the NLP
    (0 when a built problem was passed in); wall_time : the whole call
    max_torque_ratio, max_velocity_ratio : max |τ|/τmax and |q̇|/v_max on the fine re-check,
    against the limits asked for; min_joint_margin : smallest distance to a joint limit [rad];
    min_sin_elbow : smallest |sin q_i2|; check_points : samples of the re-check
    torque_scale : factor on the torque limits given to the NLP (``start_scale``, 1 by default,
    shrunk by each back-off);
    backoffs : how many
    torque_max : the limits asked for [N m]; bound_duration : the straight-path time-optimal
    bound at the scenario's own limits [s] (comparison); smoothed : whether step 2 ran and
    succeeded; solution, time_solution : the returned (smoothed) NLP solution and the
    minimum-time one it came from (pass this info as ``warm_start`` of a later call; neither
    is in :meth:`to_dict`); sin_margin : the reach margin the NLP used
    """

    duration: float
    optimum: float
    intervals: int
    subpoints: int
    status: str
    iterations: int
    status_time: str
    total_iterations: int
    solve_wall_time: float
    build_time: float
    wall_time: float
    max_torque_ratio: float
    max_velocity_ratio: float
    min_joint_margin: float
    min_sin_elbow: float
    check_points: int
    torque_scale: float
    backoffs: int
    torque_max: np.ndarray
    bound_duration: float
    smoothed: bool
    solution: FreePathSolution | None = field(default=None, repr=False)
    time_solution: FreePathSolution | None = field(default=None, repr=False)

    sin_margin: float = DEFAULT_SIN_MARGIN

    @property
    def ratio_to_bound(self) -> float:
        """duration / bound_duration."""
        return self.duration / self.bound_duration

    @property
    def within_limits(self) -> bool:
        """The fine re-check is inside every limit to TORQUE_TOLERANCE: torque and velocity
        ratios, joint margin (>= 0) and |sin q_i2| (>= (1 - tolerance) sin_margin). A joint or
        reach failure would mean a motion more than π from the straight path's joint angles
        (the NLP's unwrapping reference): it is reported, not repaired."""
        tol = TORQUE_TOLERANCE
        return (
            self.max_torque_ratio <= 1.0 + tol
            and self.max_velocity_ratio <= 1.0 + tol
            and self.min_joint_margin >= 0.0
            and self.min_sin_elbow >= (1.0 - tol) * self.sin_margin
        )

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k in self.__dataclass_fields__:
            if k in ("solution", "time_solution"):
                continue
            v = getattr(self, k)
            out[k] = v.tolist() if isinstance(v, np.ndarray) else v
        out["ratio_to_bound"] = self.ratio_to_bound
        out["within_limits"] = self.within_limits
        return out


def _solve_pair(
    prob: FreePathProblem,
    tmax: np.ndarray,
    warm: tuple[FreePathSolution, FreePathSolution] | None,
    smooth: bool,
) -> tuple[FreePathSolution, FreePathSolution, float, int]:
    """Steps 1-2: the minimum-time solve, then (``smooth``) the jerk-smoothing one; each starts
    from its counterpart in ``warm`` (a previous pair) with its multipliers when given."""
    first = prob.solve(tmax, warm_start=warm and warm[0], multipliers=True)
    wall, iters = first.wall_time, first.iterations
    if not first.success and warm is not None:  # a poor warm start: once more from scratch
        first = prob.solve(tmax)
        wall, iters = wall + first.wall_time, iters + first.iterations
    if not first.success:
        raise InfeasibleError(
            f"the free-path NLP found no minimum-time motion ({first.status}, "
            f"{first.iterations} iterations)"
        )
    if not smooth:
        return first, first, wall, iters
    fixed = (1.0 + SLACK) * first.duration
    if warm is not None and warm[1] is not warm[0]:
        second = prob.solve(tmax, duration=fixed, warm_start=warm[1], multipliers=True)
        wall, iters = wall + second.wall_time, iters + second.iterations
    if warm is None or warm[1] is warm[0] or not second.success:
        second = prob.solve(tmax, duration=fixed, warm_start=first)
        wall, iters = wall + second.wall_time, iters + second.iterations
    return first, (second if second.success else first), wall, iters


def free_path_trajectory(
    closed_loop: ClosedLoop,
    torque_max: np.ndarray | None = None,
    *,
    intervals: int | None = None,
    subpoints: int | None = None,
    sin_margin: float | None = None,
    smooth: bool = True,
    check_points: int = 20001,
    backoffs: int = 3,
    problem: FreePathProblem | None = None,
    warm_start: FreePathInfo | None = None,
    bound: TimeOptimalBound | None = None,
    start_scale: float = 1.0,
) -> tuple[Trajectory, FreePathInfo]:
    """The free-path minimum-time motion of the scenario of ``closed_loop`` (open loop).

    Parameters
    ----------
    closed_loop : the scenario's :class:`~dualarm.sim.ClosedLoop` (its ``model``, the
        controller's model, gives the torque map and the limits)
    torque_max : (6,) torque limits [N m] replacing ``model.limits.tau_max`` (a parameter of the
        NLP: other limits need no rebuild)
    intervals, subpoints, sin_margin : see :class:`FreePathProblem` (None: those of
        ``problem``, else DEFAULT_INTERVALS, DEFAULT_SUBPOINTS, DEFAULT_SIN_MARGIN); when given
        with ``problem`` they must match it
    smooth : run the jerk-smoothing solve; check_points : samples of the fine re-check
    backoffs : at most this many shrinks of the limits after a failed re-check
    problem : the :class:`FreePathProblem` of this closed loop (build it once and pass it to
        every later call; built here if None, from ``bound`` when given)
    warm_start : the info of a previous call with the same ``problem``: its solutions and
        multipliers start IPOPT (a re-solve with slightly changed limits then takes about a
        third of the iterations)
    start_scale : the factor on the torque limits of the first solve (step 3's back-offs
        continue from it): a re-plan at slightly changed limits passes the previous call's
        ``torque_scale`` and usually needs no back-off

    Returns (trajectory, info): the piecewise-cubic reference z(t), t ∈ [0, T] (kind "free"),
    and a :class:`FreePathInfo`.

    Raises DualArmError (bad arguments, a task not rest-to-rest, a ``problem`` of another
    closed loop or size), InfeasibleError (no motion found), UnreachableError (start or goal
    out of reach or outside the joint limits).
    """
    t_start = time.perf_counter()
    tmax = check_torque_max(closed_loop, torque_max)
    if int(check_points) < 2 or int(backoffs) < 0:
        raise DualArmError(
            f"need check_points >= 2 and backoffs >= 0, got {check_points}, {backoffs}"
        )
    problem, build = _problem_for(closed_loop, problem, intervals, subpoints, sin_margin, bound)
    static_check(closed_loop, tmax)
    warm = None
    if warm_start is not None and warm_start.solution is not None:
        warm = (warm_start.time_solution or warm_start.solution, warm_start.solution)
    if not 0.0 < float(start_scale) <= 1.0:
        raise DualArmError(f"start_scale must lie in (0, 1], got {start_scale}")
    run = _backoff_loop(
        problem, tmax, warm, smooth, int(check_points), int(backoffs), float(start_scale)
    )
    traj = run.solution.trajectory("free")
    info = _info(problem, run, traj, tmax, build, smooth, int(check_points), t_start)
    return traj, info


def _info(
    problem: FreePathProblem,
    run: _Run,
    traj: Trajectory,
    tmax: np.ndarray,
    build: float,
    smooth: bool,
    check_points: int,
    t_start: float,
) -> FreePathInfo:
    """The report of one :func:`free_path_trajectory` call."""
    first, sol, chk = run.first, run.solution, run.check
    return FreePathInfo(
        duration=traj.duration,
        optimum=first.duration,
        intervals=problem.intervals,
        subpoints=problem.subpoints,
        status=sol.status,
        iterations=sol.iterations,
        status_time=first.status,
        total_iterations=run.iterations,
        solve_wall_time=run.wall,
        build_time=build,
        wall_time=time.perf_counter() - t_start,
        max_torque_ratio=float(np.max(chk["torque"] / tmax)),
        max_velocity_ratio=chk["velocity"],
        min_joint_margin=chk["joint_margin"],
        min_sin_elbow=chk["sin_elbow"],
        check_points=check_points,
        torque_scale=run.scale,
        backoffs=run.backoffs,
        torque_max=tmax,
        bound_duration=problem.bound_duration,
        smoothed=smooth and sol is not first,
        solution=sol,
        time_solution=first,
        sin_margin=problem.sin_margin,
    )


def _problem_for(
    closed_loop: ClosedLoop,
    problem: FreePathProblem | None,
    intervals: int | None,
    subpoints: int | None,
    sin_margin: float | None,
    bound: TimeOptimalBound | None,
) -> tuple[FreePathProblem, float]:
    """``problem`` checked against the arguments, or a new one; with its build time (0 when
    it was passed in)."""
    if problem is None:
        problem = FreePathProblem(
            closed_loop,
            DEFAULT_INTERVALS if intervals is None else intervals,
            subpoints=DEFAULT_SUBPOINTS if subpoints is None else subpoints,
            sin_margin=DEFAULT_SIN_MARGIN if sin_margin is None else sin_margin,
            bound=bound,
        )
        return problem, problem.build_time
    if problem.closed_loop is not closed_loop:
        raise DualArmError("problem was built for another ClosedLoop")
    built = (problem.intervals, problem.subpoints, problem.sin_margin)
    for name, have, want in zip(("intervals", "subpoints", "sin_margin"), built,
                                (intervals, subpoints, sin_margin), strict=True):  # fmt: skip
        if want is not None and type(have)(want) != have:
            raise DualArmError(f"problem was built with {name}={have}, asked for {want}")
    return problem, 0.0


class _Run(NamedTuple):
    first: FreePathSolution
    solution: FreePathSolution
    check: dict[str, Any]
    scale: float
    wall: float
    iterations: int
    backoffs: int


def _backoff_loop(
    problem: FreePathProblem,
    tmax: np.ndarray,
    warm: tuple[FreePathSolution, FreePathSolution] | None,
    smooth: bool,
    check_points: int,
    backoffs: int,
    scale: float = 1.0,
) -> _Run:
    """Steps 1-3 of the module docstring: solve, re-check, shrink the limits and re-solve
    (warm) while the fine re-check exceeds them by more than TORQUE_TOLERANCE."""
    wall, iters, n_back = 0.0, 0, 0
    while True:
        first, sol, w, it = _solve_pair(problem, scale * tmax, warm, smooth)
        wall, iters = wall + w, iters + it
        chk = fine_check(problem.closed_loop, sol.trajectory("free"), check_points, tmax)
        excess = max(float(np.max(chk["torque"] / tmax)), chk["velocity"]) - 1.0
        if excess <= TORQUE_TOLERANCE or n_back >= backoffs:
            return _Run(first, sol, chk, scale, wall, iters, n_back)
        # only the torque limits are a parameter; a (so far never seen) velocity excess is
        # answered the same way, by a slower motion
        scale = scale / (1.0 + excess) * (1.0 - 1e-4)
        n_back += 1
        warm = (first, sol)
