"""Planar n-link serial arm with revolute joints: kinematics and dynamics (eq. 2).

Joint angles are relative: q_1 is measured from the base x-axis, q_j from link j-1. The absolute
angle of link j is φ_j = q_1 + ... + q_j, i.e. φ = S q with S the lower-triangular matrix of ones.

The dynamics are written in absolute angles, where the kinetic energy is T = ½ φ̇ᵀ D(φ) φ̇ with
D_ab = M_ab cos(φ_a - φ_b) + δ_ab I_a and the constant matrix M_ab = Σ_{j ≥ max(a,b)} m_j L_ja L_jb
(L_ja = l_a for a < j, c_j for a = j). Mapping back with the constant S gives H = Sᵀ D S + diag(r),
and the Christoffel-symbol Coriolis matrix C = Sᵀ C_φ S with (C_φ)_ab = M_ab sin(φ_a - φ_b) φ̇_b,
for which Ḣ - 2C is skew-symmetric.

Units: m, rad, s, kg, N m. Every function accepts a leading batch shape ``...``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualarm.scenario import ArmParams, as_array

SINGULAR_TOL = 1e-3
"""|sin q_2| below which a 3R arm counts as singular (its Jacobian determinant is l1 l2 sin q2)."""


@dataclass(frozen=True, eq=False)
class ArmModel:
    """Numerical model of one planar arm.

    Parameters
    ----------
    base : (2,) first joint position [m]
    lengths, com, masses, inertias, rotors : (n,) link lengths [m], centre-of-mass distances from
        the link's joint [m], masses [kg], inertias about the centre of mass [kg m²], rotor
        inertias added to diag(H) [kg m²]
    gravity : acceleration of gravity along -y [m/s²]
    """

    base: np.ndarray
    lengths: np.ndarray
    com: np.ndarray
    masses: np.ndarray
    inertias: np.ndarray
    rotors: np.ndarray
    gravity: float

    @classmethod
    def from_params(cls, p: ArmParams, gravity: float, mass_scale: float = 1.0) -> ArmModel:
        """Build from scenario parameters; ``mass_scale`` scales link masses and inertias."""
        return cls(
            base=as_array(p.base),
            lengths=as_array(p.link_lengths),
            com=as_array(p.link_com),
            masses=mass_scale * as_array(p.link_masses),
            inertias=mass_scale * as_array(p.link_inertias),
            rotors=as_array(p.rotor_inertias),
            gravity=float(gravity),
        )

    @property
    def n(self) -> int:
        return len(self.lengths)

    @property
    def S(self) -> np.ndarray:
        """(n, n) map from relative to absolute angles, φ = S q."""
        return np.tril(np.ones((self.n, self.n)))

    @property
    def lever(self) -> np.ndarray:
        """(n, n) L_ja: lever of link a's direction in the centre of mass of link j."""
        n = self.n
        L = np.zeros((n, n))
        for j in range(n):
            L[j, :j] = self.lengths[:j]
            L[j, j] = self.com[j]
        return L

    @property
    def M(self) -> np.ndarray:
        """(n, n) constant inertia coupling M_ab = Σ_j m_j L_ja L_jb."""
        L = self.lever
        return np.einsum("j,ja,jb->ab", self.masses, L, L)

    @property
    def mu(self) -> np.ndarray:
        """(n,) first mass moments: μ_a = Σ_j m_j L_ja, so that the gravity torque is g μ_a cos φ_a."""
        return self.masses @ self.lever

    # ---- kinematics -------------------------------------------------------------------------
    def absolute_angles(self, q: np.ndarray) -> np.ndarray:
        """φ : (..., n) absolute link angles [rad]."""
        return np.cumsum(q, axis=-1)

    def joint_positions(self, q: np.ndarray) -> np.ndarray:
        """(..., n+1, 2) positions of the joints and of the end-effector (last row) [m]."""
        phi = self.absolute_angles(np.asarray(q, dtype=float))
        steps = np.stack([self.lengths * np.cos(phi), self.lengths * np.sin(phi)], axis=-1)
        pts = np.cumsum(steps, axis=-2)
        base = np.broadcast_to(self.base, pts.shape[:-2] + (1, 2))
        return np.concatenate([base, base + pts], axis=-2)

    def forward_kinematics(self, q: np.ndarray) -> np.ndarray:
        """(..., 3) end-effector pose [x, y, φ_n] [m, m, rad]."""
        q = np.asarray(q, dtype=float)
        phi = self.absolute_angles(q)
        x = self.base[0] + np.sum(self.lengths * np.cos(phi), axis=-1)
        y = self.base[1] + np.sum(self.lengths * np.sin(phi), axis=-1)
        return np.stack([x, y, phi[..., -1]], axis=-1)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """(..., 3, n) end-effector Jacobian, rows (v_x, v_y, ω)."""
        phi = self.absolute_angles(np.asarray(q, dtype=float))
        # column k: Σ_{i>=k} l_i (-sin φ_i, cos φ_i): reverse cumulative sums
        jx = np.flip(np.cumsum(np.flip(-self.lengths * np.sin(phi), -1), -1), -1)
        jy = np.flip(np.cumsum(np.flip(self.lengths * np.cos(phi), -1), -1), -1)
        return np.stack([jx, jy, np.ones_like(jx)], axis=-2)

    def jacobian_dot(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """(..., 3, n) time derivative of the Jacobian along q̇ [1/s]."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        phi = self.absolute_angles(q)
        phid = self.absolute_angles(qd)
        jx = np.flip(np.cumsum(np.flip(-self.lengths * np.cos(phi) * phid, -1), -1), -1)
        jy = np.flip(np.cumsum(np.flip(-self.lengths * np.sin(phi) * phid, -1), -1), -1)
        return np.stack([jx, jy, np.zeros_like(jx)], axis=-2)

    def inverse_kinematics(self, pose: np.ndarray, elbow: int) -> tuple[np.ndarray, np.ndarray]:
        """Closed-form 3R inverse kinematics of the end-effector pose.

        Parameters
        ----------
        pose : (..., 3) end-effector [x, y, φ] [m, m, rad]
        elbow : sign of q_2 in the solution (+1 or -1)

        Returns
        -------
        q : (..., 3) joint angles [rad], raw branch (q_1, q_3 from atan2, q_2 from acos);
            NaN where the pose is out of reach
        cos_q2 : (..., ) cos q_2 before clipping; |cos q_2| > 1 means out of reach
        """
        if self.n != 3:
            raise ValueError(f"closed-form inverse kinematics needs a 3-link arm, not {self.n}")
        pose = np.asarray(pose, dtype=float)
        l1, l2, l3 = self.lengths
        phi = pose[..., 2]
        wx = pose[..., 0] - l3 * np.cos(phi) - self.base[0]
        wy = pose[..., 1] - l3 * np.sin(phi) - self.base[1]
        c2 = (wx**2 + wy**2 - l1**2 - l2**2) / (2 * l1 * l2)
        with np.errstate(invalid="ignore"):
            q2 = elbow * np.arccos(np.where(np.abs(c2) <= 1, c2, np.nan))
        q1 = np.arctan2(wy, wx) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
        q3 = phi - q1 - q2
        return np.stack([q1, q2, q3], axis=-1), c2

    # ---- dynamics ---------------------------------------------------------------------------
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """H : (..., n, n) joint-space inertia, rotor inertia on the diagonal [kg m²]."""
        phi = self.absolute_angles(np.asarray(q, dtype=float))
        D = self.M * np.cos(phi[..., :, None] - phi[..., None, :]) + np.diag(self.inertias)
        S = self.S
        return S.T @ D @ S + np.diag(self.rotors)

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """C : (..., n, n) Coriolis/centrifugal matrix (Christoffel symbols, Ḣ - 2C skew) [kg m²/s]."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        phi = self.absolute_angles(q)
        phid = self.absolute_angles(qd)
        Cphi = self.M * np.sin(phi[..., :, None] - phi[..., None, :]) * phid[..., None, :]
        S = self.S
        return S.T @ Cphi @ S

    def gravity_vector(self, q: np.ndarray) -> np.ndarray:
        """G : (..., n) gravity torques [N m]."""
        phi = self.absolute_angles(np.asarray(q, dtype=float))
        g_phi = self.gravity * self.mu * np.cos(phi)
        # G = Sᵀ g_φ: reverse cumulative sum
        return np.flip(np.cumsum(np.flip(g_phi, -1), -1), -1)

    def mass_matrix_dot(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Ḣ : (..., n, n) time derivative of H along q̇."""
        phi = self.absolute_angles(np.asarray(q, dtype=float))
        phid = self.absolute_angles(np.asarray(qd, dtype=float))
        dphi = phi[..., :, None] - phi[..., None, :]
        dphid = phid[..., :, None] - phid[..., None, :]
        Dd = -self.M * np.sin(dphi) * dphid
        S = self.S
        return S.T @ Dd @ S

    def energy(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Total mechanical energy ½ q̇ᵀ H q̇ + potential [J], potential zero at the base height."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        H = self.mass_matrix(q)
        kinetic = 0.5 * np.einsum("...i,...ij,...j->...", qd, H, qd)
        phi = self.absolute_angles(q)
        potential = self.gravity * np.sum(self.mu * np.sin(phi), axis=-1)
        return kinetic + potential
