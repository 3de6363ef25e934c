"""The paper's reference polynomials of the object pose z(t) (eq. 14-17) and a spline through
samples, as :class:`~dualarm.trajectory.trajectory.Trajectory` objects.

The paper's cubic (eq. 14-15) and quintic (eq. 16-17) are one piece in powers of (t - t0),
exactly as the paper prints them. Units: m, rad, s.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from dualarm.errors import SimulationError
from dualarm.scenario import Scenario
from dualarm.trajectory.trajectory import Trajectory

POLYNOMIAL_KINDS = ("cubic", "quintic")
"""The paper's reference polynomials: eq. 14-15 (cubic) and eq. 16-17 (quintic)."""


def check_polynomial_kind(kind: str) -> str:
    """``kind`` when it names a reference polynomial; SimulationError (bad input) otherwise."""
    if kind not in POLYNOMIAL_KINDS:
        raise SimulationError(
            f"trajectory kind must be one of {', '.join(POLYNOMIAL_KINDS)}, got {kind!r}"
        )
    return kind


def polynomial_coefficients(
    kind: str,
    start: ArrayLike,
    goal: ArrayLike,
    duration: float,
    start_velocity: ArrayLike | None = None,
    goal_velocity: ArrayLike | None = None,
    start_acceleration: ArrayLike | None = None,
    goal_acceleration: ArrayLike | None = None,
) -> np.ndarray:
    """Coefficients a_k (3, deg+1), ascending powers of (t - t0), of eq. 15 (cubic) or 17 (quintic).

    Accelerations are used by the quintic only (a cubic cannot meet them).
    """
    check_polynomial_kind(kind)
    T = float(duration)
    if not np.isfinite(T) or T <= 0:
        raise SimulationError(f"duration must be a finite number > 0 s, got {duration}")
    z0, zf = _vec(start, "start"), _vec(goal, "goal")
    v0 = _vec(start_velocity, "start_velocity")
    vf = _vec(goal_velocity, "goal_velocity")
    dz = zf - z0
    if kind == "cubic":  # eq. 15
        a2 = 3.0 / T**2 * dz - 2.0 / T * v0 - 1.0 / T * vf
        a3 = -2.0 / T**3 * dz + 1.0 / T**2 * (vf + v0)
        return np.stack([z0, v0, a2, a3], axis=-1)
    acc0 = _vec(start_acceleration, "start_acceleration")
    accf = _vec(goal_acceleration, "goal_acceleration")
    a3 = (20 * dz - (8 * vf + 12 * v0) * T - (3 * acc0 - accf) * T**2) / (2 * T**3)  # eq. 17
    a4 = (-30 * dz + (14 * vf + 16 * v0) * T + (3 * acc0 - 2 * accf) * T**2) / (2 * T**4)
    a5 = (12 * dz - 6 * (vf + v0) * T - (acc0 - accf) * T**2) / (2 * T**5)
    return np.stack([z0, v0, acc0 / 2.0, a3, a4, a5], axis=-1)


def _vec(v: ArrayLike | None, name: str) -> np.ndarray:
    if v is None:
        return np.zeros(3)
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise SimulationError(f"{name} must be 3 finite numbers [x, y, θ], got {v!r}")
    return a


def polynomial_trajectory(
    kind: str,
    start: ArrayLike,
    goal: ArrayLike,
    duration: float,
    *,
    start_velocity: ArrayLike | None = None,
    goal_velocity: ArrayLike | None = None,
    start_acceleration: ArrayLike | None = None,
    goal_acceleration: ArrayLike | None = None,
    t0: float = 0.0,
) -> Trajectory:
    """The paper's cubic (eq. 14-15) or quintic (eq. 16-17) from ``start`` to ``goal`` in
    ``duration`` seconds, with optional boundary velocities and (quintic) accelerations."""
    c = polynomial_coefficients(
        kind,
        start,
        goal,
        duration,
        start_velocity,
        goal_velocity,
        start_acceleration,
        goal_acceleration,
    )
    return Trajectory(kind, np.array([t0, t0 + float(duration)]), c[None])


def task_trajectory(scenario: Scenario, kind: str, duration: float) -> Trajectory:
    """The scenario's task (start, goal and boundary derivatives) as a ``kind`` polynomial."""
    task = scenario.task
    return polynomial_trajectory(
        kind,
        task.start,
        task.goal,
        duration,
        start_velocity=task.start_velocity,
        goal_velocity=task.goal_velocity,
        start_acceleration=task.start_acceleration,
        goal_acceleration=task.goal_acceleration,
    )


def from_samples(t: np.ndarray, z: np.ndarray, kind: str = "sampled") -> Trajectory:
    """A C² cubic-spline reference through samples z (N, 3) at times t (N,), at rest at both ends."""
    from scipy.interpolate import CubicSpline

    t = np.asarray(t, dtype=float)
    spline = CubicSpline(t, np.asarray(z, dtype=float), axis=0, bc_type="clamped")
    c = spline.c  # (4, P, 3) descending powers
    coefs = np.transpose(c[::-1], (1, 2, 0)).copy()  # (P, 3, 4) ascending
    return Trajectory(kind, t.copy(), coefs)
