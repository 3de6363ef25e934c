"""The joint limits of eq. 19 by name (:class:`Limits`), and the packed array the kernels read.

``DualArmSystem.limits`` is a :class:`Limits`: the range ``q_min``, ``q_max`` [rad], the speed
``qd_max`` [rad/s] and the torque ``tau_max`` [N m] of each of the six joints (arm 1's three,
then arm 2's), each a (6,) float array. The compiled kernels take the four as one (4, 6) array,
rows in that order (:meth:`Limits.packed`; ``sim/kernels/`` index it by row); everything else
uses the names. Indexing a Limits (``limits[3]``) and ``np.asarray(limits)`` read the packed
array, as code written before the names did.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

__all__ = ["LIMIT_ROWS", "Limits", "as_limits"]

LIMIT_ROWS = ("q_min", "q_max", "qd_max", "tau_max")
"""The rows of the packed (4, 6) array, in order."""


@dataclass(frozen=True, eq=False)
class Limits:
    """The limits of the six joints (each (6,) float) [rad, rad, rad/s, N m]."""

    q_min: np.ndarray
    q_max: np.ndarray
    qd_max: np.ndarray
    tau_max: np.ndarray
    _packed: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        packed = np.stack([self.q_min, self.q_max, self.qd_max, self.tau_max]).astype(float)
        if packed.shape != (4, 6):
            raise ValueError(f"Limits: each row must have 6 joints, got shape {packed.shape}")
        object.__setattr__(self, "_packed", packed)
        for i, name in enumerate(LIMIT_ROWS):  # the rows are views of the packed array
            object.__setattr__(self, name, packed[i])

    def __getitem__(self, key: int | slice | tuple) -> np.ndarray:
        """The packed array indexed, as ``limits[3]`` read the torque limits before the names
        (code written against the (4, 6) array keeps working)."""
        return self._packed[key]

    def __array__(self, dtype: npt.DTypeLike | None = None, copy: bool | None = None) -> np.ndarray:
        """``np.asarray(limits)``: the packed (4, 6) array (a copy when asked)."""
        a = self._packed if dtype is None else self._packed.astype(dtype)
        return a.copy() if copy else a

    def packed(self) -> np.ndarray:
        """The (4, 6) array of the kernels: rows q_min, q_max, qd_max, tau_max (the same
        array every call, its rows the fields' arrays)."""
        return self._packed

    @classmethod
    def from_packed(cls, packed: np.ndarray) -> Limits:
        """The limits of a packed (4, 6) array (rows q_min, q_max, qd_max, tau_max)."""
        a = np.asarray(packed, dtype=float)
        return cls(a[0], a[1], a[2], a[3])

    def rates_scaled(self, scale: float) -> Limits:
        """These limits with ``qd_max`` and ``tau_max`` times ``scale`` (the range kept)."""
        return Limits(self.q_min, self.q_max, self.qd_max * scale, self.tau_max * scale)

    def equals(self, other: Limits) -> bool:
        """Whether every limit is the same (to the bit)."""
        return bool(np.array_equal(self._packed, other._packed))


def as_limits(limits: Limits | np.ndarray) -> Limits:
    """``limits`` as :class:`Limits` (a packed (4, 6) array is unpacked)."""
    return limits if isinstance(limits, Limits) else Limits.from_packed(limits)
