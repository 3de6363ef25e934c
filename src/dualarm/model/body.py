"""The rigid carried object in the plane (eq. 3): H_z z̈ + C_z(z, ż) ż + g_z = F_z.

z = [x, y, θ] is the object's centre and rotation in the base frame; F_z the total force and
moment on it, in the base frame. For a planar rigid body the rotational inertia is a scalar, so
C_z is zero (and Ḣ_z - 2C_z = 0 is trivially skew-symmetric). Units: m, rad, kg, kg m², N, N m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualarm.scenario import ObjectParams


@dataclass(frozen=True)
class ObjectModel:
    """Mass [kg], inertia about the centre [kg m²], gravity along -y [m/s²]."""

    mass: float
    inertia: float
    gravity: float

    @classmethod
    def from_params(cls, p: ObjectParams, gravity: float, mass_scale: float = 1.0) -> ObjectModel:
        """Build from scenario values; ``mass_scale`` scales the mass and the inertia."""
        return cls(mass_scale * p.mass, mass_scale * p.inertia, float(gravity))

    def dynamics(self, z: np.ndarray, zd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(H_z (..., 3, 3), C_z (..., 3, 3), g_z (..., 3)) of eq. 3."""
        z = np.asarray(z, dtype=float)
        batch = np.broadcast_shapes(z.shape, np.shape(zd))[:-1]
        Hz = np.broadcast_to(np.diag([self.mass, self.mass, self.inertia]), batch + (3, 3)).copy()
        Cz = np.zeros(batch + (3, 3))
        gz = np.broadcast_to(np.array([0.0, self.mass * self.gravity, 0.0]), batch + (3,)).copy()
        return Hz, Cz, gz
