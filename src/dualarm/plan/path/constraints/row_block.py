"""One block of rows of the path LPs (:class:`RowBlock`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualarm.control.grasp_rows import GraspRow

__all__ = ["Label", "RowBlock"]

Label = tuple[str, int, str, str]
"""(kind, arm, component or joint, side) of a row: ("torque", 1, "2", "upper")."""


@dataclass(frozen=True, eq=False)
class RowBlock:
    """Rows G v <= h at each of n points, not yet normalised: G (n, R, k), h (n, R); ``scale``
    (n, R) what each row is normalised by (its limit), ``labels`` one per row, ``grasp`` the
    grasp limit of each row of a grasp block."""

    G: np.ndarray
    h: np.ndarray
    scale: np.ndarray
    labels: tuple[Label, ...]
    grasp: tuple[GraspRow, ...] = ()
