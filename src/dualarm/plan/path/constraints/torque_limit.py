"""The torque limit lower_j <= τ_j <= upper_j along the path, τ linear in the LP's variables:
two rows per joint, normalised by max(|upper|, |lower|)."""

from __future__ import annotations

import numpy as np

from dualarm.errors import DualArmError
from dualarm.plan.path.constraints.row_block import Label, RowBlock

__all__ = ["limit_arrays", "torque_block"]


def limit_arrays(
    n: int, tmax: np.ndarray, upper: np.ndarray | None, lower: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """(upper, lower) (n, 6) each [N m]: the given bounds ((6,) or (n, 6); None: ±``tmax``),
    checked finite and ordered (DualArmError)."""
    up = tmax if upper is None else np.asarray(upper, dtype=float)
    lo = -tmax if lower is None else np.asarray(lower, dtype=float)
    try:
        up = np.broadcast_to(up, (n, 6))
        lo = np.broadcast_to(lo, (n, 6))
    except ValueError:
        shapes = [() if a is None else np.shape(a) for a in (upper, lower)]
        raise DualArmError(
            f"torque limits must have shape (6,) or ({n}, 6), got {shapes[0]} and {shapes[1]}"
        ) from None
    if not (np.all(np.isfinite(up)) and np.all(np.isfinite(lo))):
        raise DualArmError("torque limits must be finite")
    if np.any(lo > up):
        k, j = np.argwhere(lo > up)[0]
        raise DualArmError(
            f"torque lower limit above the upper one at grid point {k}, joint {j}: "
            f"{lo[k, j]:g} > {up[k, j]:g} N m"
        )
    return up, lo


def torque_block(
    tau_lin: np.ndarray, tau_const: np.ndarray, upper: np.ndarray, lower: np.ndarray
) -> RowBlock:
    """The rows τ <= upper, then -τ <= -lower, of τ = tau_lin v + tau_const ((n, 6, k), (n, 6));
    upper, lower (n, 6) [N m]."""
    tscale = np.maximum(np.maximum(np.abs(upper), np.abs(lower)), 1e-9)
    labels: list[Label] = []
    for side in ("upper", "lower"):
        labels += [("torque", j // 3 + 1, str(j % 3 + 1), side) for j in range(6)]
    return RowBlock(
        np.concatenate([tau_lin, -tau_lin], axis=1),
        np.concatenate([upper - tau_const, tau_const - lower], axis=1),
        np.concatenate([tscale, tscale], axis=1),
        tuple(labels),
    )
