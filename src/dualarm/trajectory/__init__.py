"""Object reference trajectories (eq. 14-17)."""

from dualarm.trajectory.polynomial import (
    KINDS,
    Trajectory,
    from_samples,
    polynomial_coefficients,
    polynomial_trajectory,
    task_trajectory,
)

__all__ = [
    "KINDS",
    "Trajectory",
    "from_samples",
    "polynomial_coefficients",
    "polynomial_trajectory",
    "task_trajectory",
]
