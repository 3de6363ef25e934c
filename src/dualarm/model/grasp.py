"""The rigid grasp: contact points, grasp matrix E and minimum-norm force distribution (eq. 4).

Each end-effector keeps its position and orientation in the object frame. Arm i's wrench on
the object, F_i = (f_x, f_y, m) in the base frame, stacks into F ∈ R⁶; the total wrench at the
object's centre is F_z = E F with E = [E_1, E_2], E_i = [[1, 0, 0], [0, 1, 0], [-r_y, r_x, 1]]
and r_i = R(θ) p_i the contact point's offset from the centre. The end-effector velocity is
v_i = E_iᵀ ż. The contact frame of arm i has its normal n_i along the last link (pointing into
the object) and its tangent t_i = n_i rotated by +90°.

Units: m, rad, N, N m. Leading batch shapes ``...`` are accepted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Grasp:
    """Contact points (2, 2) in the object frame [m] and last-link angles (2,) relative to x_v [rad]."""

    points: np.ndarray
    angles: np.ndarray

    def offsets(self, z: np.ndarray) -> np.ndarray:
        """r : (..., 2, 2) contact offsets from the object's centre in the base frame [m]."""
        th = np.asarray(z, dtype=float)[..., 2]
        c, s = np.cos(th)[..., None], np.sin(th)[..., None]
        px, py = self.points[:, 0], self.points[:, 1]
        return np.stack([c * px - s * py, s * px + c * py], axis=-1)

    def end_effector_poses(self, z: np.ndarray) -> np.ndarray:
        """(..., 2, 3) pose [x, y, φ] of each end-effector for object pose z."""
        z = np.asarray(z, dtype=float)
        r = self.offsets(z)
        pos = z[..., None, :2] + r
        phi = z[..., None, 2] + self.angles
        return np.concatenate([pos, phi[..., None]], axis=-1)

    def grasp_matrix(self, z: np.ndarray) -> np.ndarray:
        """E : (..., 3, 6) maps contact wrenches F to the object wrench F_z = E F."""
        r = self.offsets(z)
        batch = r.shape[:-2]
        E = np.zeros(batch + (3, 6))
        for i in range(2):
            E[..., 0, 3 * i] = 1.0
            E[..., 1, 3 * i + 1] = 1.0
            E[..., 2, 3 * i] = -r[..., i, 1]
            E[..., 2, 3 * i + 1] = r[..., i, 0]
            E[..., 2, 3 * i + 2] = 1.0
        return E

    def normals(self, z: np.ndarray) -> np.ndarray:
        """(..., 2, 2) unit normal n_i of each contact, pointing into the object."""
        phi = np.asarray(z, dtype=float)[..., None, 2] + self.angles
        return np.stack([np.cos(phi), np.sin(phi)], axis=-1)

    def contact_frame(self, z: np.ndarray, F: np.ndarray) -> np.ndarray:
        """(..., 2, 3) each arm's wrench as (f normal, λ tangential, m moment) [N, N, N m].

        f > 0 pushes into the object.
        """
        F = np.asarray(F, dtype=float).reshape(np.shape(F)[:-1] + (2, 3))
        n = self.normals(z)
        t = np.stack([-n[..., 1], n[..., 0]], axis=-1)
        f = np.sum(F[..., :2] * n, axis=-1)
        lam = np.sum(F[..., :2] * t, axis=-1)
        return np.stack([f, lam, F[..., 2]], axis=-1)

    def squeeze_wrench(self, z: np.ndarray, normal_force: np.ndarray) -> np.ndarray:
        """(..., 6) contact wrenches that push with ``normal_force`` (2,) [N] along each normal."""
        n = self.normals(z) * np.asarray(normal_force, dtype=float)[:, None]
        zeros = np.zeros(n.shape[:-1] + (1,))
        return np.concatenate([n, zeros], axis=-1).reshape(n.shape[:-2] + (6,))


def pseudo_inverse(E: np.ndarray) -> np.ndarray:
    """E⁺ = Eᵀ (E Eᵀ)⁻¹ : (..., 6, 3), the minimum-norm right inverse of eq. 4 and 8."""
    Et = np.swapaxes(E, -1, -2)
    return Et @ np.linalg.inv(E @ Et)


def to_base_frame(F_obj: np.ndarray, theta: np.ndarray | float) -> np.ndarray:
    """(..., 6) arm wrenches (f_x, f_y, m) given in the object frame, turned into the base frame
    by the object's angle θ (..., ) [rad]: forces rotate, moments do not."""
    F_obj = np.asarray(F_obj, dtype=float)
    th = np.asarray(theta, dtype=float)[..., None]
    c, s = np.cos(th), np.sin(th)
    out = np.array(np.broadcast_to(F_obj, np.broadcast_shapes(F_obj.shape, th.shape)))
    for i in range(2):
        fx, fy = F_obj[..., 3 * i], F_obj[..., 3 * i + 1]
        out[..., 3 * i] = c[..., 0] * fx - s[..., 0] * fy
        out[..., 3 * i + 1] = s[..., 0] * fx + c[..., 0] * fy
    return out


def internal_basis(points: np.ndarray) -> np.ndarray:
    """N (6, 3): an orthonormal basis of the internal wrenches null(E) in the object frame, for
    contact points ``points`` (2, 2) [m] (E at θ = 0; it turns with the object)."""
    E = np.zeros((3, 6))
    for i in range(2):
        E[0, 3 * i] = 1.0
        E[1, 3 * i + 1] = 1.0
        E[2, 3 * i] = -points[i, 1]
        E[2, 3 * i + 1] = points[i, 0]
        E[2, 3 * i + 2] = 1.0
    _, _, vt = np.linalg.svd(E)
    return vt[3:].T.copy()


def e_transpose(r: np.ndarray) -> np.ndarray:
    """E_iᵀ (..., 3, 3) for offset r (..., 2): v_i = E_iᵀ ż."""
    Et = np.zeros(r.shape[:-1] + (3, 3))
    Et[..., 0, 0] = Et[..., 1, 1] = Et[..., 2, 2] = 1.0
    Et[..., 0, 2] = -r[..., 1]
    Et[..., 1, 2] = r[..., 0]
    return Et
