"""Reference trajectories of the object pose z(t) (eq. 14-17).

A :class:`Trajectory` is a piecewise polynomial in time: on piece k, z(t) = Σ_j c_kj (t - t_k)^j
with ascending powers. The paper's cubic (eq. 14-15) and quintic (eq. 16-17) are one piece in
powers of (t - t0), exactly as the paper prints them; other references (for instance the
time-optimal one) use many pieces. Before t0 and after t_f the reference holds its end pose at
rest. Units: m, rad, s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualarm.errors import SimulationError
from dualarm.scenario import Scenario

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
    start: np.ndarray,
    goal: np.ndarray,
    duration: float,
    start_velocity: np.ndarray | None = None,
    goal_velocity: np.ndarray | None = None,
    start_acceleration: np.ndarray | None = None,
    goal_acceleration: np.ndarray | None = None,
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


def _vec(v: np.ndarray | None, name: str) -> np.ndarray:
    if v is None:
        return np.zeros(3)
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise SimulationError(f"{name} must be 3 finite numbers [x, y, θ], got {v!r}")
    return a


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Piecewise-polynomial object reference z_d(t).

    Attributes
    ----------
    kind : "cubic", "quintic", or a free label for other references
    breaks : (P+1,) piece boundaries [s], increasing; breaks[0] = t0, breaks[-1] = t_f
    coefs : (P, 3, K) coefficients of piece k in ascending powers of (t - breaks[k])
    """

    kind: str
    breaks: np.ndarray
    coefs: np.ndarray

    def __post_init__(self) -> None:
        breaks, coefs = _checked_pieces(self.breaks, self.coefs)
        object.__setattr__(self, "breaks", breaks)
        object.__setattr__(self, "coefs", coefs)

    @property
    def t0(self) -> float:
        return float(self.breaks[0])

    @property
    def duration(self) -> float:
        """T_f = t_f - t0 [s] (eq. 18)."""
        return float(self.breaks[-1] - self.breaks[0])

    @property
    def coefficients(self) -> np.ndarray:
        """(3, K) coefficients in powers of (t - t0), for a one-piece (polynomial) trajectory."""
        if len(self.coefs) != 1:
            raise ValueError("a piecewise trajectory has no single coefficient set")
        return self.coefs[0]

    def evaluate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """z_d, ż_d, z̈_d : (..., 3) at times t (...,) [s]."""
        t = np.asarray(t, dtype=float)
        tc = np.clip(t, self.breaks[0], self.breaks[-1])
        k = np.clip(np.searchsorted(self.breaks, tc, side="right") - 1, 0, len(self.coefs) - 1)
        tau = (tc - self.breaks[k])[..., None]
        c = self.coefs[k]  # (..., 3, K)
        K = c.shape[-1]
        z = np.zeros(tau.shape[:-1] + (3,))
        zd = np.zeros_like(z)
        zdd = np.zeros_like(z)
        for j in range(K - 1, -1, -1):  # Horner for the value and both derivatives
            zdd = zdd * tau + 2.0 * zd
            zd = zd * tau + z
            z = z * tau + c[..., j]
        inside = ((t >= self.breaks[0]) & (t <= self.breaks[-1]))[..., None]
        return z, np.where(inside, zd, 0.0), np.where(inside, zdd, 0.0)

    def __call__(self, t: np.ndarray | float) -> np.ndarray:
        return self.evaluate(t)[0]


def _checked_pieces(breaks: object, coefs: object) -> tuple[np.ndarray, np.ndarray]:
    """Breaks (P+1,) finite and strictly increasing, coefficients (P, 3, K) finite, as float
    arrays; ValueError naming the argument otherwise."""
    try:
        b = np.asarray(breaks, dtype=float)
        c = np.asarray(coefs, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("Trajectory breaks and coefs must be numeric arrays") from None
    if b.ndim != 1 or len(b) < 2:
        raise ValueError(f"Trajectory breaks must have shape (P+1,) with P >= 1, got {b.shape}")
    if not np.all(np.isfinite(b)) or not np.all(np.diff(b) > 0):
        raise ValueError(f"Trajectory breaks must be finite and strictly increasing, got {b}")
    if c.ndim != 3 or c.shape[0] != len(b) - 1 or c.shape[1] != 3 or c.shape[2] < 1:
        raise ValueError(
            f"Trajectory coefs must have shape (P, 3, K) = ({len(b) - 1}, 3, K >= 1) for "
            f"{len(b)} breaks, got {c.shape}"
        )
    if not np.all(np.isfinite(c)):
        raise ValueError("Trajectory coefs must be finite")
    return b, c


def polynomial_trajectory(
    kind: str,
    start: np.ndarray,
    goal: np.ndarray,
    duration: float,
    *,
    start_velocity: np.ndarray | None = None,
    goal_velocity: np.ndarray | None = None,
    start_acceleration: np.ndarray | None = None,
    goal_acceleration: np.ndarray | None = None,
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
