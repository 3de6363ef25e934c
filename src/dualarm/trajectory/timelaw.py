"""Time laws along the straight path, and exact time stretches of any reference.

Along the task's straight path z(s) = z0 + s Δ (Δ = zf - z0, s ∈ [0, 1]) a reference is a time
law s(t): when s(t) is a piecewise polynomial, so is z(t), exactly (:func:`along_path`). Two time
laws are built here:

- :func:`hermite_time_law`: from samples of s, ṡ, s̈ on a grid of s, one quintic per segment
  matching (s, ṡ, s̈) at both ends, so s(t) is C² (continuous acceleration). The segment
  durations are given (the ``topp`` kind integrates Δt = ∫ ds / ṡ of its smooth ṡ²(s) profile
  on 1001 points) or come from the constant-acceleration rule Δt = 2 Δs / (ṡ_k + ṡ_{k+1}),
  exact where ṡ² is linear in s. It starts and ends at rest (ṡ = 0) with the path
  acceleration the samples give there.
- :func:`spline_time_law`: s(u), u = t / T, a clamped B-spline of degree 5 whose first and last
  three control points are 0 and 1 (so s, s' and s'' vanish at both ends) and whose interior
  control points are free; converted to its polynomial pieces (the ``spline`` kind).

:func:`time_scaled` stretches a piecewise polynomial z(t) in time to another duration, exactly:
z_λ(t) = z(t0 + (t - t0) / λ) with λ = T_new / T has the same pieces, its breaks scaled by λ and
the coefficient of power j divided by λ^j. Units: m, rad, s.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from dualarm.errors import SimulationError
from dualarm.trajectory.trajectory import Trajectory

SPLINE_DEGREE = 5
"""Degree of the ``spline`` time law: C⁴, so the jerk is continuous."""
SPLINE_FIXED = 3
"""Control points fixed at each end of the spline time law (0 at the start, 1 at the goal)."""


def along_path(
    kind: str, start: ArrayLike, goal: ArrayLike, breaks: ArrayLike, s_coefs: ArrayLike
) -> Trajectory:
    """z(t) = start + s(t) (goal - start) for a piecewise-polynomial time law s(t).

    breaks : (P+1,) [s]; s_coefs : (P, K) coefficients of s on piece k in ascending powers of
    (t - breaks[k]).
    """
    z0 = np.asarray(start, dtype=float)
    delta = np.asarray(goal, dtype=float) - z0
    c = np.asarray(s_coefs, dtype=float)
    coefs = c[:, None, :] * delta[None, :, None]  # (P, 3, K)
    coefs[:, :, 0] += z0
    return Trajectory(kind, np.asarray(breaks, dtype=float).copy(), coefs)


def time_scaled(trajectory: Trajectory, duration: float) -> Trajectory:
    """The same motion stretched in time to ``duration`` [s] (exact; the start time is kept)."""
    T = float(duration)
    if not (np.isfinite(T) and T > 0):
        raise SimulationError(f"duration must be a finite number > 0 s, got {duration}")
    lam = T / trajectory.duration
    K = trajectory.coefs.shape[-1]
    t0 = trajectory.t0
    breaks = t0 + lam * (trajectory.breaks - t0)
    breaks[-1] = t0 + T
    coefs = trajectory.coefs / lam ** np.arange(K)
    return Trajectory(trajectory.kind, breaks, coefs)


def hermite_time_law(
    s: np.ndarray, sd: np.ndarray, sdd: np.ndarray, h: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Quintic pieces of s(t) through (s_k, ṡ_k, s̈_k): (breaks (P+1,) [s], coefs (P, 6)).

    ``s`` increasing from 0; ``sd`` >= 0 and positive inside (a zero ṡ on both ends of a
    segment would take forever); ``h`` (P,) the segment durations [s] when known more exactly
    than the constant-acceleration rule 2 Δs / (ṡ_k + ṡ_{k+1}) (the default).
    """
    s, sd, sdd = (np.asarray(a, dtype=float) for a in (s, sd, sdd))
    den = sd[:-1] + sd[1:]
    if np.any(np.diff(s) <= 0) or np.any(den <= 0) or np.any(sd < 0):
        raise SimulationError("a time law needs increasing s and ṡ > 0 inside the path")
    h = 2.0 * np.diff(s) / den if h is None else np.asarray(h, dtype=float)
    if h.shape != (len(s) - 1,) or not np.all(np.isfinite(h) & (h > 0)):
        raise SimulationError("segment durations must be finite and > 0, one per segment")
    c0, c1, c2 = s[:-1], sd[:-1], 0.5 * sdd[:-1]
    d = s[1:] - (c0 + c1 * h + c2 * h**2)  # what the cubic part must still cover
    dv = sd[1:] - (c1 + 2.0 * c2 * h)
    da = sdd[1:] - 2.0 * c2
    c3 = (10.0 * d - 4.0 * dv * h + 0.5 * da * h**2) / h**3
    c4 = (-15.0 * d + 7.0 * dv * h - da * h**2) / h**4
    c5 = (6.0 * d - 3.0 * dv * h + 0.5 * da * h**2) / h**5
    breaks = np.concatenate([[0.0], np.cumsum(h)])
    return breaks, np.stack([c0, c1, c2, c3, c4, c5], axis=-1)


def spline_knots(n_free: int) -> np.ndarray:
    """Clamped, uniform knots of the spline time law with ``n_free`` interior control points."""
    k = SPLINE_DEGREE
    n_ctrl = n_free + 2 * SPLINE_FIXED
    interior = np.linspace(0.0, 1.0, n_ctrl - k + 1)[1:-1]
    return np.concatenate([np.zeros(k + 1), interior, np.ones(k + 1)])


def spline_control_points(free: np.ndarray) -> np.ndarray:
    """All control points: SPLINE_FIXED zeros, the free ones sorted (monotone s), ones."""
    p = np.sort(np.clip(np.asarray(free, dtype=float), 0.0, 1.0))
    return np.concatenate([np.zeros(SPLINE_FIXED), p, np.ones(SPLINE_FIXED)])


def spline_time_law(free: np.ndarray, duration: float) -> tuple[np.ndarray, np.ndarray]:
    """Polynomial pieces of s(t) = S(t / T) for the B-spline S with interior control points
    ``free`` (values in [0, 1], sorted here): (breaks (P+1,) [s], coefs (P, 6))."""
    from scipy.interpolate import BSpline, PPoly

    T = float(duration)
    if not (np.isfinite(T) and T > 0):
        raise SimulationError(f"duration must be a finite number > 0 s, got {duration}")
    free = np.atleast_1d(np.asarray(free, dtype=float))
    spline = BSpline(spline_knots(len(free)), spline_control_points(free), SPLINE_DEGREE)
    pp = PPoly.from_spline(spline)
    keep = np.diff(pp.x) > 0  # the clamped ends repeat knots: drop the empty intervals
    lo = pp.x[:-1][keep]
    breaks = np.concatenate([lo, [pp.x[1:][keep][-1]]]) * T
    coefs = pp.c[::-1, keep].T / T ** np.arange(SPLINE_DEGREE + 1)  # ascending, in t
    return breaks, coefs


def path_phase(
    trajectory: Trajectory, start: np.ndarray, goal: np.ndarray, n: int = 2001
) -> tuple[np.ndarray, np.ndarray]:
    """(s, ṡ) (n,) of a reference along the straight path from ``start`` to ``goal``, at ``n``
    uniform times: s = (z - z0)·Δ / |Δ|², ṡ = ż·Δ / |Δ|² (the phase plane of the time law)."""
    z0 = np.asarray(start, dtype=float)
    delta = np.asarray(goal, dtype=float) - z0
    t = np.linspace(trajectory.t0, trajectory.breaks[-1], int(n))
    z, zd, _ = trajectory.evaluate(t)
    d2 = float(delta @ delta)
    return (z - z0) @ delta / d2, zd @ delta / d2
