"""The object reference z_d(t): a piecewise polynomial in time (eq. 14-17).

A :class:`Trajectory` is a piecewise polynomial in time: on piece k, z(t) = Σ_j c_kj (t - t_k)^j
with ascending powers. The paper's cubic (eq. 14-15) and quintic (eq. 16-17) are one piece in
powers of (t - t0) (:mod:`dualarm.trajectory.polynomial`); other references (for instance the
time-optimal one) use many pieces. Before t0 and after t_f the reference holds its end pose at
rest. Units: m, rad, s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
