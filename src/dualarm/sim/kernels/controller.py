"""The hybrid position/force controller, eq. 5-12, at an (estimated) state with its kinematics
already filled (:func:`~dualarm.sim.kernels.kinematics.kinematics`). The pure pieces (eq. 5, 7,
8, the rows of A and B) are the lane kernel's too (:mod:`~.lanes_dyn`). Units: m, rad, s, kg,
N, N m.

Twin: :class:`dualarm.control.hybrid.HybridController`.
"""

from __future__ import annotations

import math

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.dynamics import arm_hcg, arm_Hv, grasp_solve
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
def sliding(g, z, zd, zr, zrd, zrdd):
    """One component of eq. 5, 7: (ż_r, z̈_r, s0) with ż_r = ż_d + γ (z_d - z),
    z̈_r = z̈_d + γ (ż_d - ż) and s0 = ż - ż_r."""
    zdr = zrd + g * (zr - z)
    return zdr, zrdd + g * (zrd - zd), zd - zdr


@njit(cache=CACHE, error_model="numpy", inline="always")
def desired_wrenches(f0, f1, f2, r, nrm, q0, q1, squeeze):
    """F^d (6-tuple, each arm's (f_x, f_y, m)): the minimum-norm split of the object wrench
    (f0, f1, f2) over the arms (eq. 8), plus, when ``squeeze``, the squeeze forces q0, q1 [N]
    along the contact normals ``nrm`` = (n0x, n0y, n1x, n1y) (the last links' directions)
    projected onto the null space of E: F^d += F_int - Eᵀ (E Eᵀ)⁻¹ (E F_int). r = (r0x, r0y,
    r1x, r1y) the contact offsets."""
    r00, r01, r10, r11 = r
    Rx = r00 + r10
    Ry = r01 + r11
    # E Eᵀ = Σ_i [[1,0,-ry],[0,1,rx],[-ry,rx,1+r²]]
    c = 2.0 + r00 * r00 + r01 * r01 + r10 * r10 + r11 * r11
    l0, l1, l2 = grasp_solve(Rx, Ry, c, f0, f1, f2)
    d0 = l0 - r01 * l2
    d1 = l1 + r00 * l2
    d3 = l0 - r11 * l2
    d4 = l1 + r10 * l2
    d2 = l2
    d5 = l2
    if squeeze:
        fx0 = q0 * nrm[0]
        fy0 = q0 * nrm[1]
        fx1 = q1 * nrm[2]
        fy1 = q1 * nrm[3]
        d0 += fx0
        d1 += fy0
        d3 += fx1
        d4 += fy1
        e0 = 0.0 + fx0 + fx1
        e1 = 0.0 + fy0 + fy1
        e2 = 0.0 + (-r01 * fx0 + r00 * fy0) + (-r11 * fx1 + r10 * fy1)
        l0, l1, l2 = grasp_solve(Rx, Ry, c, e0, e1, e2)
        d0 -= l0 - r01 * l2
        d1 -= l1 + r00 * l2
        d2 -= l2
        d3 -= l0 - r11 * l2
        d4 -= l1 + r10 * l2
        d5 -= l2
    return d0, d1, d2, d3, d4, d5


@njit(cache=CACHE, error_model="numpy", inline="always")
def map_row(a, b, zdr, zddr, s0):
    """Row k of q̇_r = A ż_r, q̈_r = A z̈_r + B ż_r and s = A s0, from A's and B's rows a, b."""
    qdr = a[0] * zdr[0] + a[1] * zdr[1] + a[2] * zdr[2]
    qddr = (
        a[0] * zddr[0] + a[1] * zddr[1] + a[2] * zddr[2] + b[0] * zdr[0] + b[1] * zdr[1]
        + b[2] * zdr[2]
    )  # fmt: skip
    return qdr, qddr, a[0] * s0[0] + a[1] * s0[1] + a[2] * s0[2]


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
    # eq. 5, 7: reference velocity and its derivative, sliding variable s0
    zdr0, zddr0, s00 = sliding(gains[GAIN_GAMMA], z[0], zd[0], zr[0], zrd[0], zrdd[0])
    zdr1, zddr1, s01 = sliding(gains[GAIN_GAMMA + 1], z[1], zd[1], zr[1], zrd[1], zrdd[1])
    zdr2, zddr2, s02 = sliding(gains[GAIN_GAMMA + 2], z[2], zd[2], zr[2], zrd[2], zrdd[2])
    # eq. 6 (C_z = 0 for a planar rigid body), eq. 8
    q0, q1 = gains[GAIN_SQUEEZE], gains[GAIN_SQUEEZE + 1]
    fd = desired_wrenches(
        m * zddr0, m * zddr1 + dyn[DYN_OBJECT_WEIGHT], inertia * zddr2,
        (r[0, 0], r[0, 1], r[1, 0], r[1, 1]), (cs[0, 2, 0], cs[0, 2, 1], cs[1, 2, 0], cs[1, 2, 1]),
        q0, q1, q0 != 0.0 or q1 != 0.0,
    )  # fmt: skip
    w[W_FD], w[W_FD + 1], w[W_FD + 2], w[W_FD + 3], w[W_FD + 4], w[W_FD + 5] = fd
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
        w[W_QDR + k], w[W_QDDR + k], w[W_S + k] = map_row(
            (A[k, 0], A[k, 1], A[k, 2]), (B[k, 0], B[k, 1], B[k, 2]), (zdr0, zdr1, zdr2),
            (zddr0, zddr1, zddr2), (s00, s01, s02),
        )  # fmt: skip
    for i in range(2):  # eq. 12: H q̈_r + C q̇_r + G + J_iᵀ F_i^d
        o = 3 * i
        arm_hcg(dyn, i, cs, cd, sd, phid, w[W_QDDR + o], w[W_QDDR + o + 1], w[W_QDDR + o + 2],
                w[W_QDR + o], w[W_QDR + o + 1], w[W_QDR + o + 2], tau, o)  # fmt: skip
        for a in range(3):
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
