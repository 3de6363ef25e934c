"""The closed chain: two planar arms rigidly holding one object (eq. 1-4).

Stacked 6-vectors are [arm 1 joints 1-3, arm 2 joints 1-3]. With the rigid grasp the object pose
z determines the joint angles (inverse kinematics on the scenario's elbow branch, unwrapped by
continuity from the start configuration), and

    q̇ = A ż,  q̈ = A z̈ + B ż,          A_i = J_i⁻¹ E_iᵀ,  B_i = Ȧ_i = J_i⁻¹ (Ė_iᵀ - J̇_i A_i)   (eq. 1)
    H q̈ + C q̇ + G + J_Bᵀ F = τ                                                             (eq. 2)
    H_z z̈ + C_z ż + g_z = E F                                                               (eq. 3)

Multiplying eq. 2 by Aᵀ and using Aᵀ J_Bᵀ = E (Lemma 1) gives the reduced dynamics in z:

    (Aᵀ H A + H_z) z̈ + (Aᵀ H B + Aᵀ C A + C_z) ż + Aᵀ G + g_z = Aᵀ τ.

Units: m, rad, s, kg, N, N m. Functions accept a leading batch shape ``...``; an argument of
the wrong shape raises ValueError naming it and the expected shape (:mod:`dualarm.model.shapes`).
"""

from __future__ import annotations

from typing import Any, Literal, overload

import numpy as np

from dualarm.errors import UnreachableError, distinct
from dualarm.model.arm import SINGULAR_TOL, ArmModel
from dualarm.model.body import ObjectModel
from dualarm.model.grasp import Grasp, e_transpose, pseudo_inverse
from dualarm.model.limits import Limits
from dualarm.model.shapes import batch, block_diag, vec
from dualarm.scenario import Scenario, as_array, as_scenario

TWO_PI = 2.0 * np.pi


class DualArmSystem:
    """Model of the dual-arm robot and its object, built from a scenario.

    Parameters
    ----------
    scenario : the study's scenario (a :class:`Scenario`, a built-in name or a TOML path)
    object_mass_scale, link_mass_scale : scale the object's mass and inertia, and every link's
        mass and inertia (the plant may differ from the controller's model this way)
    """

    def __init__(
        self,
        scenario: Scenario | str,
        *,
        object_mass_scale: float = 1.0,
        link_mass_scale: float = 1.0,
    ) -> None:
        scenario = as_scenario(scenario)
        self.scenario = scenario
        g = scenario.gravity
        self.arms = tuple(ArmModel.from_params(a, g, link_mass_scale) for a in scenario.arms)
        self.body = ObjectModel.from_params(scenario.object, g, object_mass_scale)
        self.grasp = Grasp(
            points=np.array([a.grasp_point for a in scenario.arms], dtype=float),
            angles=np.array([a.grasp_angle for a in scenario.arms], dtype=float),
        )
        self.elbows = tuple(int(a.elbow) for a in scenario.arms)
        self.joint_min = np.concatenate([as_array(a.joint_min) for a in scenario.arms])
        self.joint_max = np.concatenate([as_array(a.joint_max) for a in scenario.arms])
        self.velocity_max = np.concatenate([as_array(a.velocity_max) for a in scenario.arms])
        self.torque_max = np.concatenate([as_array(a.torque_max) for a in scenario.arms])
        self.limits = Limits(self.joint_min, self.joint_max, self.velocity_max, self.torque_max)
        """The limits of eq. 19 by name: q_min, q_max [rad], qd_max [rad/s], tau_max [N m]
        (``limits.packed()``: the (4, 6) array the kernels read)."""
        self._start_q: np.ndarray | None = None

    @classmethod
    def plant(cls, scenario: Scenario) -> DualArmSystem:
        """The simulated robot: the model with the scenario's plant mass scales."""
        return cls(
            scenario,
            object_mass_scale=scenario.plant.object_mass_scale,
            link_mass_scale=scenario.plant.link_mass_scale,
        )

    # ---- kinematics -------------------------------------------------------------------------
    def end_effector_poses(self, z: np.ndarray) -> np.ndarray:
        """(..., 2, 3) end-effector poses [x, y, φ] for object pose z."""
        return self.grasp.end_effector_poses(vec("z", z, 3))

    def object_pose(self, q: np.ndarray, arm: int = 0) -> np.ndarray:
        """(..., 3) object pose implied by arm ``arm``'s (0 or 1) forward kinematics."""
        q = vec("q", q, 6)
        if arm not in (0, 1):
            raise ValueError(f"arm must be 0 or 1, got {arm!r}")
        pose = self.arms[arm].forward_kinematics(q[..., 3 * arm : 3 * arm + 3])
        th = pose[..., 2] - self.grasp.angles[arm]
        px, py = self.grasp.points[arm]
        c, s = np.cos(th), np.sin(th)
        x = pose[..., 0] - (c * px - s * py)
        y = pose[..., 1] - (s * px + c * py)
        return np.stack([x, y, th], axis=-1)

    def raw_joint_angles(self, z: np.ndarray) -> np.ndarray:
        """(..., 6) inverse kinematics on each arm's elbow branch, angles in (-2π, 2π].

        Raises
        ------
        UnreachableError : an arm cannot reach the pose, or reaches it only at a singularity.
        """
        z = vec("z", z, 3)
        ee = self.end_effector_poses(z)
        parts = []
        for i, arm in enumerate(self.arms):
            q, c2 = arm.inverse_kinematics(ee[..., i, :], self.elbows[i])
            bad = ~(np.abs(c2) <= 1.0)
            if np.any(bad):
                k = _first(bad)
                l1, l2 = arm.lengths[:2]
                raise UnreachableError(
                    i + 1,
                    _pose_at(z, k),
                    f"out of reach: its wrist point would need cos θ_{i + 1}2 = {c2[k]:.6f} "
                    f"(reach of links 1-2 is {abs(l1 - l2):.3g} to {l1 + l2:.3g} m)",
                )
            s2 = np.sqrt(np.maximum(0.0, 1.0 - c2**2))
            sing = s2 < SINGULAR_TOL
            if np.any(sing):
                k = _first(sing)
                raise UnreachableError(
                    i + 1,
                    _pose_at(z, k),
                    f"singular configuration: |sin θ_{i + 1}2| = {s2[k]:.2e} < {SINGULAR_TOL:g} "
                    "(arm fully stretched or folded)",
                )
            parts.append(q)
        return np.concatenate(parts, axis=-1)

    @property
    def start_configuration(self) -> np.ndarray:
        """(6,) joint angles at the task's start pose, each in the representation (mod 2π)
        inside the joint limits with the largest margin."""
        if self._start_q is None:
            z0 = as_array(self.scenario.task.start)
            q_raw = self.raw_joint_angles(z0)
            q = np.empty(6)
            for j in range(6):
                cands = q_raw[j] + TWO_PI * np.arange(-3, 4)
                margin = np.minimum(cands - self.joint_min[j], self.joint_max[j] - cands)
                best = int(np.argmax(margin))
                if margin[best] < 0:
                    arm, jj = divmod(j, 3)
                    near = cands[int(np.argmin(np.abs(cands - self.joint_min[j])))]
                    _, lo, hi = distinct(near, self.joint_min[j], self.joint_max[j])
                    raise UnreachableError(
                        arm + 1,
                        z0,
                        f"start pose outside the joint limits: θ_{arm + 1}{jj + 1} = "
                        f"{q_raw[j]:.6g} rad (mod 2π) has no value in [{lo}, {hi}]",
                    )
                q[j] = cands[best]
            self._start_q = q
        return self._start_q.copy()

    def joint_angles(
        self, z: np.ndarray, reference: np.ndarray | None = None, check_limits: bool = False
    ) -> np.ndarray:
        """Joint angles q [rad] for object pose(s) z, unwrapped by continuity.

        Parameters
        ----------
        z : (3,) one pose, (N, 3) a path (unwrapped sample to sample along axis 0, starting
            nearest ``reference``), or (..., 3) poses each taken nearest ``reference``
        reference : (6,) joint angles to stay close to; default the start configuration
        check_limits : raise UnreachableError when a joint leaves its Table 1 range

        Returns
        -------
        q : (..., 6)
        """
        z = vec("z", z, 3)
        q = self.raw_joint_angles(z)
        ref = self.start_configuration if reference is None else vec("reference", reference, 6)
        if z.ndim == 2 and len(z):
            q[0] = _nearest(q[0], ref)
            q = np.unwrap(q, axis=0)
        else:
            q = _nearest(q, ref)
        if check_limits:
            self.check_joint_limits(z, q)
        return q

    def check_joint_limits(self, z: np.ndarray, q: np.ndarray) -> None:
        """Raise UnreachableError for the first pose whose joint angles leave Table 1."""
        out = (q < self.joint_min) | (q > self.joint_max)
        if np.any(out):
            k = _first(out.any(axis=-1))
            j = int(np.argmax(out[k] if out.ndim > 1 else out))
            arm, jj = divmod(j, 3)
            qk = q[k] if q.ndim > 1 else q
            v, lo, hi = distinct(qk[j], self.joint_min[j], self.joint_max[j])
            raise UnreachableError(
                arm + 1,
                _pose_at(z, k),
                f"joint limit: θ_{arm + 1}{jj + 1} = {v} rad outside [{lo}, {hi}]",
            )

    def jacobians(self, q: np.ndarray) -> np.ndarray:
        """(..., 2, 3, 3) end-effector Jacobian J_i of each arm."""
        q = vec("q", q, 6)
        return np.stack([self.arms[i].jacobian(q[..., 3 * i : 3 * i + 3]) for i in range(2)], -3)

    def jacobian_B(self, q: np.ndarray) -> np.ndarray:
        """J_B : (..., 6, 6) = blockdiag(J_1, J_2)."""
        return block_diag(self.jacobians(q))

    def velocity_maps(
        self, z: np.ndarray, zd: np.ndarray, q: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """A, B : (..., 6, 3) with q̇ = A ż and q̈ = A z̈ + B ż (eq. 1).

        ``q`` (joint angles at z) is computed by inverse kinematics when not given.
        """
        z, zd = vec("z", z, 3), vec("zd", zd, 3)
        if q is None:
            batch(z=z, zd=zd)
            q = self.joint_angles(z)
        else:
            q = vec("q", q, 6)
            batch(z=z, zd=zd, q=q)
        J = self.jacobians(q)
        r = self.grasp.offsets(z)
        thd = zd[..., 2]
        A_blocks, B_blocks = [], []
        for i in range(2):
            Et = e_transpose(r[..., i, :])
            Ai = np.linalg.solve(J[..., i, :, :], Et)
            qdi = Ai @ zd[..., :, None]
            Jd = self.arms[i].jacobian_dot(q[..., 3 * i : 3 * i + 3], qdi[..., 0])
            # Ė_iᵀ: ṙ = θ̇ (-r_y, r_x)
            Edt = np.zeros(Et.shape)
            Edt[..., 0, 2] = -thd * r[..., i, 0]
            Edt[..., 1, 2] = -thd * r[..., i, 1]
            Bi = np.linalg.solve(J[..., i, :, :], Edt - Jd @ Ai)
            A_blocks.append(Ai)
            B_blocks.append(Bi)
        return np.concatenate(A_blocks, axis=-2), np.concatenate(B_blocks, axis=-2)

    # ---- dynamics ---------------------------------------------------------------------------
    def arm_dynamics(
        self, q: np.ndarray, qd: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """H (..., 6, 6), C (..., 6, 6), G (..., 6) of both arms (eq. 2), block-diagonal."""
        q, qd = vec("q", q, 6), vec("qd", qd, 6)
        batch(q=q, qd=qd)
        Hs, Cs, Gs = [], [], []
        for i, arm in enumerate(self.arms):
            qi, qdi = q[..., 3 * i : 3 * i + 3], qd[..., 3 * i : 3 * i + 3]
            Hs.append(arm.mass_matrix(qi))
            Cs.append(arm.coriolis_matrix(qi, qdi))
            Gs.append(arm.gravity_vector(qi))
        return block_diag(np.stack(Hs, -3)), block_diag(np.stack(Cs, -3)), np.concatenate(Gs, -1)

    def object_dynamics(
        self, z: np.ndarray, zd: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """H_z (..., 3, 3), C_z (..., 3, 3), g_z (..., 3) of eq. 3."""
        z, zd = vec("z", z, 3), vec("zd", zd, 3)
        batch(z=z, zd=zd)
        return self.body.dynamics(z, zd)

    def grasp_matrix(self, z: np.ndarray) -> np.ndarray:
        """E : (..., 3, 6), F_z = E F."""
        return self.grasp.grasp_matrix(vec("z", z, 3))

    def reduced_dynamics(
        self, z: np.ndarray, zd: np.ndarray, q: np.ndarray | None = None
    ) -> dict[str, np.ndarray]:
        """Everything of the closed chain at one state.

        Returns a dict with q, qd, A, B, H, C, G, J_B, E, Hz, Cz, gz and the reduced
        ``M`` (..., 3, 3) and ``h`` (..., 3) such that M z̈ + h = Aᵀ τ.
        """
        z, zd = vec("z", z, 3), vec("zd", zd, 3)
        if q is None:
            q = self.joint_angles(z)
        A, B = self.velocity_maps(z, zd, q)
        qd = (A @ zd[..., None])[..., 0]
        H, C, G = self.arm_dynamics(q, qd)
        Hz, Cz, gz = self.object_dynamics(z, zd)
        At = np.swapaxes(A, -1, -2)
        M = At @ H @ A + Hz
        h = (At @ (H @ B + C @ A) @ zd[..., None])[..., 0] + (At @ G[..., None])[..., 0]
        h = h + (Cz @ zd[..., None])[..., 0] + gz
        return dict(
            q=q,
            qd=qd,
            A=A,
            B=B,
            H=H,
            C=C,
            G=G,
            J_B=self.jacobian_B(q),
            E=self.grasp_matrix(z),
            Hz=Hz,
            Cz=Cz,
            gz=gz,
            M=M,
            h=h,
        )

    @overload
    def inverse_dynamics(
        self,
        z: np.ndarray,
        zd: np.ndarray,
        zdd: np.ndarray,
        q: np.ndarray | None = None,
        return_wrench: Literal[False] = False,
    ) -> np.ndarray: ...

    @overload
    def inverse_dynamics(
        self,
        z: np.ndarray,
        zd: np.ndarray,
        zdd: np.ndarray,
        q: np.ndarray | None = None,
        *,
        return_wrench: Literal[True],
    ) -> tuple[np.ndarray, np.ndarray]: ...

    def inverse_dynamics(
        self,
        z: np.ndarray,
        zd: np.ndarray,
        zdd: np.ndarray,
        q: np.ndarray | None = None,
        return_wrench: bool = False,
    ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """Joint torques τ (..., 6) [N m] that move the object along (z, ż, z̈).

        The object wrench F_z = H_z z̈ + C_z ż + g_z is shared by the minimum-norm distribution
        F = E⁺ F_z (eq. 4), then τ = H q̈ + C q̇ + G + J_Bᵀ F (eq. 2). With ``return_wrench``
        also returns F (..., 6).
        """
        z, zd, zdd = vec("z", z, 3), vec("zd", zd, 3), vec("zdd", zdd, 3)
        batch(z=z, zd=zd, zdd=zdd)
        d = self.reduced_dynamics(z, zd, q)
        qdd = (d["A"] @ zdd[..., None] + d["B"] @ np.asarray(zd, float)[..., None])[..., 0]
        Fz = (d["Hz"] @ zdd[..., None] + d["Cz"] @ np.asarray(zd, float)[..., None])[..., 0]
        F = (pseudo_inverse(d["E"]) @ (Fz + d["gz"])[..., None])[..., 0]
        tau = (d["H"] @ qdd[..., None] + d["C"] @ d["qd"][..., None])[..., 0] + d["G"]
        tau = tau + (np.swapaxes(d["J_B"], -1, -2) @ F[..., None])[..., 0]
        return (tau, F) if return_wrench else tau

    def forward_dynamics(
        self,
        z: np.ndarray,
        zd: np.ndarray,
        tau: np.ndarray,
        q: np.ndarray | None = None,
        friction: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Object acceleration z̈ (..., 3) and contact wrenches F (..., 6) under torques τ.

        ``friction`` (6,) viscous joint friction [N m s/rad] adds -friction * q̇ to τ.
        """
        z, zd, tau = vec("z", z, 3), vec("zd", zd, 3), vec("tau", tau, 6)
        batch(z=z, zd=zd, tau=tau)
        if friction is not None:
            friction = vec("friction", friction, 6)
        d = self.reduced_dynamics(z, zd, q)
        if friction is not None:
            tau = tau - np.asarray(friction, float) * d["qd"]
        At = np.swapaxes(d["A"], -1, -2)
        zdd = np.linalg.solve(d["M"], ((At @ tau[..., None])[..., 0] - d["h"])[..., None])[..., 0]
        qdd = (d["A"] @ zdd[..., None] + d["B"] @ np.asarray(zd, float)[..., None])[..., 0]
        rest = tau - (d["H"] @ qdd[..., None] + d["C"] @ d["qd"][..., None])[..., 0] - d["G"]
        F = np.linalg.solve(np.swapaxes(d["J_B"], -1, -2), rest[..., None])[..., 0]
        return zdd, F

    def contact_frame_wrenches(self, z: np.ndarray, F: np.ndarray) -> np.ndarray:
        """(..., 2, 3) each arm's wrench as (normal f, tangential λ, moment m) [N, N, N m]."""
        z, F = vec("z", z, 3), vec("F", F, 6)
        batch(z=z, F=F)
        return self.grasp.contact_frame(z, F)


def _nearest(q: np.ndarray, ref: np.ndarray) -> np.ndarray:
    return q + TWO_PI * np.round((ref - q) / TWO_PI)


def _first(mask: Any) -> int | tuple[int, ...]:
    if mask.ndim == 0:
        return ()
    idx = np.argwhere(mask)[0]
    return tuple(int(i) for i in idx)


def _pose_at(z: np.ndarray, k: int | tuple[int, ...]) -> np.ndarray:
    return z[k] if z.ndim > 1 else z
