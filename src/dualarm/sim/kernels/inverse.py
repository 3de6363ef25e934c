"""Open-loop inverse dynamics along a path: the controller of eq. 12 at zero tracking error,
i.e. τ = H q̈ + C q̇ + G + J_Bᵀ E⁺ (H_z z̈ + g_z) with the minimum-norm force split (eq. 4, 8).

Twin: :meth:`dualarm.model.system.DualArmSystem.inverse_dynamics`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.controller import WORK as CONTROLLER_WORK
from dualarm.sim.kernels.controller import controller
from dualarm.sim.kernels.kinematics import angles, kinematics, kinematics_buffers
from dualarm.sim.kernels.layout import GAINS_SIZE


@njit(cache=CACHE, error_model="numpy")
def inverse_dynamics_path(geo, dyn, z, zd, zdd, q_ref, tol, q, qd, tau, status):
    """Inverse dynamics with minimum-norm force distribution along a path (the open loop).

    For each row k of z, ż, z̈ (N, 3): joint angles q (unwrapped sample to sample from q_ref),
    q̇ = A ż and τ = H q̈ + C q̇ + G + J_Bᵀ E⁺ (H_z z̈ + g_z), the controller of eq. 12 at zero
    tracking error. status[0] = first failing row's code, status[1] = that row (-1: none).
    """
    cs, cd, sd, J, Ji, A, B, qdk, phid, r = kinematics_buffers()
    w = np.empty(CONTROLLER_WORK)
    gains = np.zeros(GAINS_SIZE)
    q_prev = q_ref.copy()
    qk = np.empty(6)
    tk = np.empty(6)
    status[0] = 0
    status[1] = -1
    for k in range(z.shape[0]):
        st = kinematics(z[k], zd[k], geo, tol, cs, cd, sd, J, Ji, A, B, qdk, phid, r)
        if st != 0:
            status[0] = st
            status[1] = k
            return
        angles(cs, q_prev, qk)
        controller(
            z[k], zd[k], z[k], zd[k], zdd[k], dyn, gains, cs, cd, sd, J, A, B, phid, r, tk, w,
            False, tk, False,
        )  # fmt: skip
        for j in range(6):
            q_prev[j] = qk[j]
            q[k, j] = qk[j]
            qd[k, j] = qdk[j]
            tau[k, j] = tk[j]
