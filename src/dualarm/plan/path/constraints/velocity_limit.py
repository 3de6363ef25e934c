"""The joint speed limit |q̇_j| <= q̇max_j along the path: with q̇ = V(s) ṡ a bound on x = ṡ²
alone, x <= min_j (q̇max_j / |V_j(s)|)² (no row: the LPs take it as the variable's bound)."""

from __future__ import annotations

import numpy as np

__all__ = ["X_CAP", "velocity_x_max"]

X_CAP = 1e8
"""Upper bound on ṡ² [1/s²] (and on w = 1/T² [1/s²]) where no velocity limit binds."""


def velocity_x_max(V: np.ndarray, qd_max: np.ndarray, cap: float = X_CAP) -> np.ndarray:
    """(n,) the bound on x = ṡ² [1/s²] at each point: min_j (q̇max_j / |V_j|)², at most
    ``cap``; V (n, 6) the joint velocity per unit ṡ [rad], qd_max (6,) [rad/s]."""
    with np.errstate(divide="ignore"):
        return np.minimum(np.min((qd_max / np.abs(V)) ** 2, axis=1), cap)
