"""Array shapes of the model: the per-arm block layout (:func:`block_diag`) and the argument
checks of the model's public functions: each array argument is a stack of vectors
of a fixed length (z: 3, q: 6, ...) with any leading batch shape, and the arguments of one call
share (broadcast to) one batch shape. A mistake raises ValueError naming the argument and the
expected shape; the checks cost a few attribute look-ups, nothing per element.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def vec(name: str, value: Any, size: int) -> np.ndarray:
    """``value`` as a float array of shape (size,) or (..., size); ValueError otherwise."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be numbers of shape ({size},) or (..., {size}), got {value!r}"
        ) from None
    if a.ndim == 0 or a.shape[-1] != size:
        raise ValueError(f"{name} must have shape ({size},) or (..., {size}), got {a.shape}")
    return a


def batch(**arrays: np.ndarray) -> tuple[int, ...]:
    """The common leading (batch) shape of already checked vector stacks; ValueError, naming
    them, when their leading shapes do not broadcast."""
    shapes = {k: a.shape[:-1] for k, a in arrays.items()}
    try:
        return np.broadcast_shapes(*shapes.values())
    except ValueError:
        listed = ", ".join(f"{k} {a.shape}" for k, a in arrays.items())
        raise ValueError(f"leading (batch) shapes do not match: {listed}") from None


def block_diag(J: np.ndarray) -> np.ndarray:
    """(..., 2, 3, 3) per-arm blocks -> (..., 6, 6) block-diagonal matrix."""
    out = np.zeros(J.shape[:-3] + (6, 6))
    out[..., :3, :3] = J[..., 0, :, :]
    out[..., 3:, 3:] = J[..., 1, :, :]
    return out
