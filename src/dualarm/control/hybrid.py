"""The paper's hybrid position/force controller without force measurement (eq. 5-12).

    ż_r = ż_d + γ e_p,  e_p = z_d - z                                   (5)
    F_z^d = H_z z̈_r + C_z(z, ż_r) ż_r + g_z                              (6)
    s_0 = ż - ż_r                                                         (7)
    F^d = E⁺ F_z^d  (+ (I - E⁺E) F_int, an optional squeeze)              (8)
          (+ R(θ) F_int^o, a planned internal wrench in null(E), DESIGN §13)
    q̇_r = A ż_r,  q̈_r = A z̈_r + B ż_r
    τ = H q̈_r + C(q, q̇) q̇_r + G + J_Bᵀ F^d - K_s A s_0                 (11-12)

and the Lyapunov function V = ½ sᵀ H s + ½ s_0ᵀ H_z s_0 with s = A s_0 (eq. 13).

This is the plain numpy implementation, written for legibility; the simulator's compiled
kernel (:mod:`dualarm.sim.kernels`) is its twin and is tested against it.
Units: m, rad, s, kg, N, N m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualarm.control.distribution import minimax_internal
from dualarm.model.grasp import internal_basis, pseudo_inverse, to_base_frame
from dualarm.model.system import DualArmSystem
from dualarm.scenario import ControllerParams, as_array


@dataclass(frozen=True)
class ControlOutput:
    """Controller output at one instant: τ (6,) [N m], F^d (6,), s_0 (3,), e_p (3,), V [J]."""

    tau: np.ndarray
    desired_wrench: np.ndarray
    s0: np.ndarray
    e_p: np.ndarray
    V: float


class HybridController:
    """Eq. 5-12 on the controller's model ``system``, gains from the scenario's [controller]."""

    def __init__(self, system: DualArmSystem, params: ControllerParams) -> None:
        self.system = system
        self.gamma = as_array(params.gamma)
        self.Ks = as_array(params.Ks)
        self.internal_force = as_array(params.internal_force)
        self.redistribute = bool(params.redistribute_feedback)

    def __call__(
        self,
        z: np.ndarray,
        zd: np.ndarray,
        z_des: np.ndarray,
        zd_des: np.ndarray,
        zdd_des: np.ndarray,
        q: np.ndarray | None = None,
        internal_wrench: np.ndarray | None = None,
    ) -> ControlOutput:
        """Torque command for the (estimated) object state (z, ż) and the reference (z_d, ż_d, z̈_d).

        ``internal_wrench`` (6,): the planned internal wrench of each arm (f_x, f_y, m) in the
        object frame (:mod:`dualarm.control.distribution`), turned by θ and added to F^d.
        """
        sysm = self.system
        z, zd = np.asarray(z, float), np.asarray(zd, float)
        e_p = z_des - z
        zd_r = zd_des + self.gamma * e_p  # eq. 5
        zdd_r = zdd_des + self.gamma * (zd_des - zd)
        s0 = zd - zd_r  # eq. 7
        d = sysm.reduced_dynamics(z, zd, q)
        Hz, gz = d["Hz"], d["gz"]
        Fz_d = Hz @ zdd_r + sysm.object_dynamics(z, zd_r)[1] @ zd_r + gz  # eq. 6
        Ep = pseudo_inverse(d["E"])
        F_d = Ep @ Fz_d  # eq. 8
        if np.any(self.internal_force):
            F_int = sysm.grasp.squeeze_wrench(z, self.internal_force)
            F_d = F_d + F_int - Ep @ (d["E"] @ F_int)
        if internal_wrench is not None:
            F_d = F_d + to_base_frame(np.asarray(internal_wrench, float), float(z[2]))
        A, B, H = d["A"], d["B"], d["H"]
        qd_r = A @ zd_r
        qdd_r = A @ zdd_r + B @ zd_r
        f = H @ qdd_r + d["C"] @ qd_r + d["G"]  # eq. 11
        s = A @ s0  # eq. 10
        tau = f + d["J_B"].T @ F_d - self.Ks * s  # eq. 12
        if self.redistribute:  # the whole command over the internal wrench (DESIGN §13)
            N = to_base_frame(internal_basis(sysm.grasp.points).T, float(z[2])).T  # (6, 3)
            M = d["J_B"].T @ N
            lam, _ = minimax_internal(tau[None], M[None], sysm.limits.tau_max)
            tau = tau + M @ lam[0]
            F_d = F_d + N @ lam[0]
        V = 0.5 * s @ H @ s + 0.5 * s0 @ Hz @ s0  # eq. 13
        return ControlOutput(tau, F_d, s0, e_p, float(V))
