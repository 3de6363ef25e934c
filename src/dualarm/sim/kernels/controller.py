"""The hybrid position/force controller, eq. 5-12, at an (estimated) state with its kinematics
already filled (:func:`~dualarm.sim.kernels.kinematics.kinematics`).

Twin: :class:`dualarm.control.hybrid.HybridController`.
"""

from __future__ import annotations

import math

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.dynamics import arm_Cv, arm_G, arm_Hv, grasp_solve
from dualarm.sim.kernels.layout import (
    DYN_OBJECT_INERTIA,
    DYN_OBJECT_MASS,
    DYN_OBJECT_WEIGHT,
    GAIN_GAMMA,
    GAIN_KS,
    GAIN_SQUEEZE,
)

# offsets into the controller's work array (at least WORK entries)
W_FD = 0  # (6,) desired arm wrenches F^d
W_QDR = 6  # (6,) q̇_r
W_QDDR = 12  # (6,) q̈_r
W_S = 18  # (6,) s = A s0
W_HS = 24  # (6,) H s
WORK = 30


@njit(cache=CACHE, error_model="numpy", inline="always")
def desired_wrenches(f0, f1, f2, gains, cs, r, w):
    """w[W_FD:W_FD+6] = F^d, the minimum-norm split of the object wrench (f0, f1, f2) over the
    arms (eq. 8) plus the squeeze along each contact normal, projected onto the null space of E."""
    Rx = r[0, 0] + r[1, 0]
    Ry = r[0, 1] + r[1, 1]
    # E Eᵀ = Σ_i [[1,0,-ry],[0,1,rx],[-ry,rx,1+r²]]
    c = 2.0 + r[0, 0] ** 2 + r[0, 1] ** 2 + r[1, 0] ** 2 + r[1, 1] ** 2
    l0, l1, l2 = grasp_solve(Rx, Ry, c, f0, f1, f2)
    for i in range(2):
        w[W_FD + 3 * i] = l0 - r[i, 1] * l2
        w[W_FD + 3 * i + 1] = l1 + r[i, 0] * l2
        w[W_FD + 3 * i + 2] = l2
    if gains[GAIN_SQUEEZE] != 0.0 or gains[GAIN_SQUEEZE + 1] != 0.0:
        # squeeze: F_int along each contact normal (the last link's direction), projected
        # onto the null space of E: F^d += F_int - Eᵀ (E Eᵀ)⁻¹ (E F_int)
        e0 = 0.0
        e1 = 0.0
        e2 = 0.0
        for i in range(2):
            fx = gains[GAIN_SQUEEZE + i] * cs[i, 2, 0]
            fy = gains[GAIN_SQUEEZE + i] * cs[i, 2, 1]
            w[W_FD + 3 * i] += fx
            w[W_FD + 3 * i + 1] += fy
            e0 += fx
            e1 += fy
            e2 += -r[i, 1] * fx + r[i, 0] * fy
        l0, l1, l2 = grasp_solve(Rx, Ry, c, e0, e1, e2)
        for i in range(2):
            w[W_FD + 3 * i] -= l0 - r[i, 1] * l2
            w[W_FD + 3 * i + 1] -= l1 + r[i, 0] * l2
            w[W_FD + 3 * i + 2] -= l2


@njit(cache=CACHE, error_model="numpy")
def controller(
    z, zd, zr, zrd, zrdd, dyn, gains, cs, cd, sd, J, A, B, phid, r, tau, w, with_V, fo, with_F
):
    """Eq. 5-12 at the (estimated) state, kinematics already filled. Writes τ (6,).

    Returns V of eq. 13 when ``with_V`` (else 0). ``w`` is a work array of at least WORK entries.
    ``with_F``: add the planned internal wrench ``fo`` (6,) (each arm's (f_x, f_y, m) in the
    object frame, in null(E)) turned by the state's θ to F^d: F^d = E⁺ F_z^d + F_int (eq. 8,
    DESIGN §13), so that τ changes by J_Bᵀ F_int and the rigid motion does not.
    """
    m = dyn[DYN_OBJECT_MASS]
    inertia = dyn[DYN_OBJECT_INERTIA]
    g0, g1, g2 = gains[GAIN_GAMMA], gains[GAIN_GAMMA + 1], gains[GAIN_GAMMA + 2]
    # eq. 5, 7: reference velocity and its derivative, sliding variable s0
    zdr0 = zrd[0] + g0 * (zr[0] - z[0])
    zdr1 = zrd[1] + g1 * (zr[1] - z[1])
    zdr2 = zrd[2] + g2 * (zr[2] - z[2])
    zddr0 = zrdd[0] + g0 * (zrd[0] - zd[0])
    zddr1 = zrdd[1] + g1 * (zrd[1] - zd[1])
    zddr2 = zrdd[2] + g2 * (zrd[2] - zd[2])
    s00 = zd[0] - zdr0
    s01 = zd[1] - zdr1
    s02 = zd[2] - zdr2
    # eq. 6 (C_z = 0 for a planar rigid body), eq. 8
    desired_wrenches(
        m * zddr0, m * zddr1 + dyn[DYN_OBJECT_WEIGHT], inertia * zddr2, gains, cs, r, w
    )
    if with_F:
        ct = math.cos(z[2])
        st = math.sin(z[2])
        for i in range(2):
            o = W_FD + 3 * i
            w[o] += ct * fo[3 * i] - st * fo[3 * i + 1]
            w[o + 1] += st * fo[3 * i] + ct * fo[3 * i + 1]
            w[o + 2] += fo[3 * i + 2]
    # q̇_r = A ż_r, q̈_r = A z̈_r + B ż_r, s = A s0
    for k in range(6):
        w[W_QDR + k] = A[k, 0] * zdr0 + A[k, 1] * zdr1 + A[k, 2] * zdr2
        w[W_QDDR + k] = (
            A[k, 0] * zddr0
            + A[k, 1] * zddr1
            + A[k, 2] * zddr2
            + B[k, 0] * zdr0
            + B[k, 1] * zdr1
            + B[k, 2] * zdr2
        )
        w[W_S + k] = A[k, 0] * s00 + A[k, 1] * s01 + A[k, 2] * s02
    for k in range(6):
        tau[k] = 0.0
    for i in range(2):  # eq. 12
        o = 3 * i
        arm_Hv(dyn, i, cd, w[W_QDDR + o], w[W_QDDR + o + 1], w[W_QDDR + o + 2], tau, o)
        arm_Cv(dyn, i, sd, phid, w[W_QDR + o], w[W_QDR + o + 1], w[W_QDR + o + 2], tau, o)
        arm_G(dyn, i, cs, tau, o)
        for a in range(3):  # J_iᵀ F_i^d
            tau[o + a] += (
                J[i, 0, a] * w[W_FD + o]
                + J[i, 1, a] * w[W_FD + o + 1]
                + J[i, 2, a] * w[W_FD + o + 2]
            )
    for k in range(6):
        tau[k] -= gains[GAIN_KS + k] * w[W_S + k]
    if not with_V:
        return 0.0
    # eq. 13
    V = 0.5 * (m * (s00 * s00 + s01 * s01) + inertia * s02 * s02)
    for i in range(2):
        o = 3 * i
        arm_Hv(dyn, i, cd, w[W_S + o], w[W_S + o + 1], w[W_S + o + 2], w, W_HS + o)
    for k in range(6):
        V += 0.5 * w[W_S + k] * w[W_HS + k]
    return V
