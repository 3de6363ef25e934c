"""Object reference trajectories (eq. 14-17)."""

from dualarm.trajectory.polynomial import (
    POLYNOMIAL_KINDS,
    check_polynomial_kind,
    from_samples,
    polynomial_coefficients,
    polynomial_trajectory,
    task_trajectory,
)
from dualarm.trajectory.reference_file import reference_trajectory
from dualarm.trajectory.trajectory import Trajectory

__all__ = [
    "POLYNOMIAL_KINDS",
    "Trajectory",
    "check_polynomial_kind",
    "from_samples",
    "polynomial_coefficients",
    "polynomial_trajectory",
    "reference_trajectory",
    "task_trajectory",
]
