"""The time-optimal bound along the task's path: toppra under the joint torque and velocity limits.

The polynomial references of the paper (eq. 14-17) fix the *shape* of the time-scaling; along the
same straight path z(s) = z0 + s (zf - z0), s ∈ [0, 1], no time-scaling at all can be faster than
the time-optimal one. This module computes it with toppra (reachability analysis) and so gives a
lower bound on every duration the optimizer can find for a rest-to-rest task.

Along the fixed path ż = Δ ṡ and z̈ = Δ s̈ (Δ = zf - z0, z'' = 0). The minimum-norm inverse
dynamics τ(z, ż, z̈) is affine in z̈ and a quadratic form in ż (Coriolis, centripetal and the
B ż term of q̈ = A z̈ + B ż), so exactly

    τ(s, ṡ, s̈) = a(s) s̈ + b(s) ṡ² + c(s),
    c = ID(z(s), 0, 0),  a = ID(z(s), 0, Δ) - c,  b = ID(z(s), Δ, 0) - c,

and the joint velocities are q̇ = A(z) Δ ṡ = V(s) ṡ. toppra receives a, b, c (six torques on a
three-dof path: F = [I; -I], g = [τmax; τmax]) with its *interpolation* discretization, which
enforces the torque limits at both ends of every segment, and the velocity limits as the bound
ṡ² <= min_j (v_max,j / |V_j(s)|)² at every grid point. All coefficients come from three batched
calls of the compiled inverse dynamics (``ClosedLoop.inverse_dynamics``), in
:mod:`dualarm.plan.path.straight_path`.

Between grid points toppra's answer is a constant s̈ per segment, so s(t) is piecewise quadratic
in t and the reference z(t) = z0 + s(t) Δ is *exactly* a piecewise-quadratic
:class:`~dualarm.trajectory.polynomial.Trajectory` (one piece per segment): what is re-checked is
what is simulated, with no spline fit between them (a cubic spline through samples of a
bang-bang profile would overshoot its accelerations). The re-check evaluates that trajectory on a
fine uniform time grid, and additionally at every segment boundary with the accelerations of both
adjacent segments, where the acceleration jumps. If the torque ratio exceeds 1 + 1e-3 the limits
given to toppra are shrunk by the measured excess and the problem is solved again (at most
``RETRIES`` times; the same applies to the velocity ratio); the factor used is kept in
``limit_scale``. Should the excess persist, the last result is returned with its measured
ratios (it has not happened: on ``paper`` the first solve is within 1 + 3e-7 at 1000 points).
The path's joint angles are checked against their limits (UnreachableError) before toppra.

Units: s, m, rad, rad/s, N m.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan.path.path_checks import check_motion, is_rest_to_rest
from dualarm.plan.path.straight_path import (
    path_coefficients,
    solve_parameterization,
    static_check,
)
from dualarm.scenario import Scenario, as_array, as_scenario
from dualarm.sim import ClosedLoop, simulate
from dualarm.trajectory.trajectory import Trajectory

__all__ = [
    "RETRIES",
    "TORQUE_TOLERANCE",
    "TimeOptimalBound",
    "closed_loop_check",
    "path_coefficients",
    "time_optimal_bound",
]

TORQUE_TOLERANCE = 1e-3
"""Allowed excess of max |τ|/τmax on the fine re-check (0.1 %)."""

RETRIES = 3
"""How often the limits given to toppra are shrunk when the re-check exceeds the tolerance."""


@dataclass(frozen=True, eq=False)
class TimeOptimalBound:
    """The time-optimal time-scaling of the task's straight path, and its open-loop re-check.

    Attributes
    ----------
    duration : the time-optimal duration [s]
    s_grid, sd : (N,) path parameter grid and ṡ [1/s] there (toppra's answer)
    t : (M,) times of the fine re-check [s], uniform from 0 to ``duration``
    z, zd, zdd : (M, 3) the time-optimal reference there
    tau, qd : (M, 6) its inverse-dynamics torques [N m] and joint velocities [rad/s]
    max_torque_ratio, max_velocity_ratio : max |τ|/τmax and |q̇|/v_max on the fine re-check
        (open loop; the torque also at both sides of every segment boundary)
    grid_points : N
    wall_time : seconds to compute the bound (coefficients, toppra and re-check; the first
        call of a process also imports toppra, about 0.8 s)
    limit_scale : factor on the limits given to toppra (1 unless the re-check needed a shrink)
    """

    duration: float
    s_grid: np.ndarray
    sd: np.ndarray
    t: np.ndarray
    z: np.ndarray
    zd: np.ndarray
    zdd: np.ndarray
    tau: np.ndarray
    qd: np.ndarray
    max_torque_ratio: float
    max_velocity_ratio: float
    grid_points: int
    wall_time: float
    limit_scale: float = 1.0
    distribution: str = "min_norm"
    z0: np.ndarray = field(default_factory=lambda: np.zeros(3), repr=False)
    delta: np.ndarray = field(default_factory=lambda: np.zeros(3), repr=False)

    @property
    def sdd(self) -> np.ndarray:
        """(N-1,) the constant s̈ [1/s²] of each segment, consistent with ``sd``."""
        return np.diff(self.sd**2) / (2.0 * np.diff(self.s_grid))

    @property
    def breaks(self) -> np.ndarray:
        """(N,) times [s] at which the path passes the grid points."""
        dt = 2.0 * np.diff(self.s_grid) / (self.sd[:-1] + self.sd[1:])
        return np.concatenate([[0.0], np.cumsum(dt)])

    def reference(self) -> Trajectory:
        """z(t) as a piecewise-quadratic Trajectory, exact for toppra's constant-s̈ segments.

        On segment k: s = s_k + ṡ_k τ + s̈_k τ²/2, so z = z_k + Δ ṡ_k τ + Δ s̈_k τ²/2.
        """
        breaks = self.breaks
        breaks[-1] = self.duration
        zk = self.z0 + self.s_grid[:-1, None] * self.delta
        coefs = np.stack(
            [zk, self.sd[:-1, None] * self.delta, 0.5 * self.sdd[:, None] * self.delta], axis=-1
        )  # (N-1, 3, 3) ascending powers
        return Trajectory("time_optimal", breaks, coefs)

    def to_dict(self) -> dict[str, Any]:
        return {
            "duration": self.duration,
            "load_distribution": self.distribution,
            "max_torque_ratio": self.max_torque_ratio,
            "max_velocity_ratio": self.max_velocity_ratio,
            "grid_points": self.grid_points,
            "check_points": len(self.t),
            "limit_scale": self.limit_scale,
            "wall_time": self.wall_time,
        }


def time_optimal_bound(
    scenario: Scenario | str,
    grid_points: int = 1000,
    check_points: int = 20001,
    *,
    closed_loop: ClosedLoop | None = None,
) -> TimeOptimalBound:
    """The time-optimal rest-to-rest motion along the task's straight path (toppra).

    Parameters
    ----------
    grid_points : points of the uniform s grid given to toppra
    check_points : uniform time samples of the open-loop re-check
    closed_loop : the scenario's :class:`ClosedLoop` when the caller already built it (its
        model gives the inverse dynamics)

    Raises
    ------
    InfeasibleError : no time-scaling meets the limits (for instance gravity alone exceeds a
        torque limit); UnreachableError : the path leaves the workspace, a joint limit, or is
        singular;
    DualArmError : the task is not rest-to-rest, or bad arguments.
    """
    scenario = as_scenario(scenario)
    _check_request(scenario, grid_points, check_points)
    t_start = time.perf_counter()
    loop = closed_loop if closed_loop is not None else ClosedLoop(scenario)
    return bound_on_loop(scenario, loop, grid_points, check_points, started=t_start)


def _check_request(scenario: Scenario, grid_points: int, check_points: int) -> None:
    if not is_rest_to_rest(scenario):
        raise DualArmError(
            "the time-optimal bound needs a rest-to-rest task "
            "(zero boundary velocities and accelerations)"
        )
    if int(grid_points) < 3 or int(check_points) < 2:
        raise DualArmError(
            f"need grid_points >= 3 and check_points >= 2, got {grid_points}, {check_points}"
        )


def bound_on_loop(
    scenario: Scenario,
    loop: ClosedLoop,
    grid_points: int = 1000,
    check_points: int = 20001,
    *,
    started: float | None = None,
) -> TimeOptimalBound:
    """:func:`time_optimal_bound` of ``scenario``'s task with the model of ``loop``, a closed
    loop already built (the planners' entry: they hold one). ``started``: the
    :func:`time.perf_counter` its ``wall_time`` counts from (default now)."""
    _check_request(scenario, grid_points, check_points)
    check_motion(scenario)
    t_start = time.perf_counter() if started is None else started
    if loop.distribution != "min_norm" or scenario.grasp is not None:
        return _distributed_bound(scenario, loop, check_points, t_start)
    limits = loop.model.limits
    tmax, vmax = limits.tau_max, limits.qd_max
    z0 = as_array(scenario.task.start)
    delta = as_array(scenario.task.goal) - z0
    s = np.linspace(0.0, 1.0, int(grid_points))
    coeffs = path_coefficients(loop, s, check_limits=True)
    static_check(s, coeffs[2], tmax)

    scale = 1.0
    for attempt in range(RETRIES + 1):
        sd = solve_parameterization(scenario, s, coeffs, limits.rates_scaled(scale))
        bound = _recheck(loop, s, sd, z0, delta, tmax, vmax, int(check_points), scale)
        excess = max(bound.max_torque_ratio, bound.max_velocity_ratio) - 1.0
        if excess <= TORQUE_TOLERANCE or attempt == RETRIES:
            break
        scale = scale / (1.0 + excess) * (1.0 - 1e-4)
    return dataclasses.replace(bound, wall_time=time.perf_counter() - t_start)


DISTRIBUTED_INTERVALS = 400
"""Grid intervals of the bound with the internal wrench free or grasp limits (TOPP-RA with
HiGHS, :mod:`dualarm.plan.path.distributed_path`): within 0.1 % of 1000 on ``paper``, in a third
of the time."""
GRASP_CHECK_POINTS = 2001
"""Re-check samples with grasp limits (the distribution is then one LP over all samples)."""


def _distributed_bound(
    scenario: Scenario, loop: ClosedLoop, check_points: int, t_start: float
) -> TimeOptimalBound:
    """The bound with the scenario's load distribution and grasp limits (DESIGN §13), its
    torques re-checked on a fine time grid with the controller's own distribution."""
    from dualarm.plan.path.distributed_path import distributed_time_optimal, grasp_limits_of

    limits = loop.model.limits
    tmax, vmax = limits.tau_max, limits.qd_max
    z0 = as_array(scenario.task.start)
    delta = as_array(scenario.task.goal) - z0
    n_check = int(check_points) if scenario.grasp is None else GRASP_CHECK_POINTS
    scale = 1.0
    for attempt in range(RETRIES + 1):
        prof = distributed_time_optimal(
            scenario, loop.distribution, grasp_limits_of(scenario), DISTRIBUTED_INTERVALS,
            upper=tmax * scale, lower=-tmax * scale, system=loop.model,
        )  # fmt: skip
        bound = _recheck(loop, prof.s, prof.sd, z0, delta, tmax, vmax, n_check, scale)
        excess = max(bound.max_torque_ratio, bound.max_velocity_ratio) - 1.0
        if excess <= TORQUE_TOLERANCE or attempt == RETRIES:
            break
        scale = scale / (1.0 + excess) * (1.0 - 1e-4)
    return dataclasses.replace(
        bound, wall_time=time.perf_counter() - t_start, distribution=loop.distribution
    )


def _recheck(
    loop: ClosedLoop,
    s: np.ndarray,
    sd: np.ndarray,
    z0: np.ndarray,
    delta: np.ndarray,
    tmax: np.ndarray,
    vmax: np.ndarray,
    check_points: int,
    scale: float,
) -> TimeOptimalBound:
    """Evaluate the parameterization on a fine time grid with the inverse dynamics."""
    proto = TimeOptimalBound(
        duration=0.0,
        s_grid=s,
        sd=sd,
        t=np.zeros(0),
        z=np.zeros((0, 3)),
        zd=np.zeros((0, 3)),
        zdd=np.zeros((0, 3)),
        tau=np.zeros((0, 6)),
        qd=np.zeros((0, 6)),
        max_torque_ratio=np.nan,
        max_velocity_ratio=np.nan,
        grid_points=len(s),
        wall_time=0.0,
        limit_scale=scale,
        z0=z0,
        delta=delta,
    )
    T = float(proto.breaks[-1])
    if not (np.isfinite(T) and T > 0):
        raise InfeasibleError(f"toppra returned an invalid duration {T}")
    proto = dataclasses.replace(proto, duration=T)
    ref = proto.reference()
    t = np.linspace(0.0, T, check_points)
    z, zd, zdd = ref.evaluate(t)
    _, qd, tau = loop.planned_inverse_dynamics(z, zd, zdd, ideal=True)
    # Both sides of every segment boundary (the acceleration jumps there).
    sdd = proto.sdd
    zk = z0 + s[1:-1, None] * delta
    zdk = sd[1:-1, None] * delta
    _, _, tau_l = loop.planned_inverse_dynamics(zk, zdk, sdd[:-1, None] * delta, ideal=True)
    _, _, tau_r = loop.planned_inverse_dynamics(zk, zdk, sdd[1:, None] * delta, ideal=True)
    tau_ratio = max(
        float(np.max(np.abs(tau) / tmax)),
        float(np.max(np.abs(tau_l) / tmax)),
        float(np.max(np.abs(tau_r) / tmax)),
    )
    vel_ratio = float(np.max(np.abs(qd) / vmax))
    return dataclasses.replace(
        proto,
        t=t,
        z=z,
        zd=zd,
        zdd=zdd,
        tau=tau,
        qd=qd,
        max_torque_ratio=tau_ratio,
        max_velocity_ratio=vel_ratio,
    )


def closed_loop_check(
    scenario: Scenario, bound: TimeOptimalBound, *, closed_loop: ClosedLoop | None = None
) -> dict[str, Any]:
    """Simulate ``bound.reference()`` on the scenario's closed loop (controller and plant).

    Returns
    -------
    dict with ``max_torque_ratio`` (max |τ_controller|/τmax over the rollout: the controller's
    command, before any actuator saturation), ``max_excess_percent`` (100 (ratio - 1), signed:
    negative is slack), ``binding`` (the constraint of eq. 19 with the smallest margin, as
    :meth:`Binding.to_dict`, None when the rollout did not complete), ``tracking_error_max``
    (max |z_ref - z| over samples and components, m or rad), ``tracking_error_position_max`` [m]
    and ``tracking_error_angle_max`` [rad], ``status`` and ``duration`` [s].
    """
    ro = simulate(scenario, bound.reference(), closed_loop=closed_loop)
    tmax = ro.limits["torque_max"]
    if len(ro.t) == 0:
        raise DualArmError(f"the closed loop produced no sample ({ro.status})")
    ratios = np.abs(ro.tau) / tmax
    ratio = float(np.nanmax(ratios)) if np.any(np.isfinite(ratios)) else float("nan")
    m = ro.margins
    e = np.abs(ro.e_p)
    return {
        "max_torque_ratio": ratio,
        "max_excess_percent": 100.0 * (ratio - 1.0),
        "binding": m.binding.to_dict() if m.completed else None,
        "tracking_error_max": float(np.nanmax(e)),
        "tracking_error_position_max": float(np.nanmax(np.linalg.norm(ro.e_p[:, :2], axis=1))),
        "tracking_error_angle_max": float(np.nanmax(e[:, 2])),
        "status": ro.status,
        "duration": bound.duration,
    }
