"""The simulated robot: reduced closed-chain forward dynamics (eq. 2-3 reduced to z), the contact
wrench, and the controller's estimate of the object state from measured joints.

The pure pieces (the 3x3 solve, the wrench map) are the lane kernel's too (:mod:`~.lanes_plant`).
Units: m, rad, s, kg, N, N m. Twins: :meth:`dualarm.model.system.DualArmSystem.forward_dynamics` and
:func:`dualarm.control.estimate.estimate_object_state`.
"""

from __future__ import annotations

import math

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.dynamics import arm_hcg, arm_Hv
from dualarm.sim.kernels.layout import (
    DYN_OBJECT_INERTIA,
    DYN_OBJECT_MASS,
    DYN_OBJECT_WEIGHT,
    GEO_BASE_X,
    GEO_BASE_Y,
    GEO_COS_GRASP,
    GEO_GRASP_X,
    GEO_GRASP_Y,
    GEO_L1,
    GEO_L2,
    GEO_L3,
    GEO_SIN_GRASP,
    GEO_TURNS,
)
from dualarm.sim.kernels.libm import sincos

# offsets into the plant's work array (at least WORK entries)
W_BZ = 0  # (6,) B ż
W_U = 6  # (6,) H B ż + C q̇ + G + F_v q̇ - τ
W_HA = 12  # (6,) H A[:, c]
W_QDD = 18  # (6,) q̈ (contact wrench)
W_V = 24  # (6,) H q̈ + C q̇ + G (contact wrench)
WORK = 30


@njit(cache=CACHE, error_model="numpy", inline="always")
def solve_reduced(m, r):
    """z̈ and det M of M z̈ = r, M symmetric 3x3 from its upper triangle m = (m00, m01, m02,
    m11, m12, m22), by cofactors: (z̈_0, z̈_1, z̈_2, det)."""
    m00, m01, m02, m11, m12, m22 = m
    r0, r1, r2 = r
    c00 = m11 * m22 - m12 * m12
    c01 = m12 * m02 - m01 * m22
    c02 = m01 * m12 - m11 * m02
    det = m00 * c00 + m01 * c01 + m02 * c02
    inv = 1.0 / det
    c11 = m00 * m22 - m02 * m02
    c12 = m02 * m01 - m00 * m12
    c22 = m00 * m11 - m01 * m01
    return (
        (c00 * r0 + c01 * r1 + c02 * r2) * inv,
        (c01 * r0 + c11 * r1 + c12 * r2) * inv,
        (c02 * r0 + c12 * r1 + c22 * r2) * inv,
        det,
    )


@njit(cache=CACHE, error_model="numpy", inline="always")
def arm_wrench(Ji, e):
    """An arm's contact wrench J⁻ᵀ e (eq. 2), J⁻¹ 3x3 row-major, e = τ - F_v q̇ - H q̈ - C q̇ - G."""
    return (
        0.0 + Ji[0] * e[0] + Ji[3] * e[1] + Ji[6] * e[2],
        0.0 + Ji[1] * e[0] + Ji[4] * e[1] + Ji[7] * e[2],
        0.0 + Ji[2] * e[0] + Ji[5] * e[1] + Ji[8] * e[2],
    )


@njit(cache=CACHE, error_model="numpy", inline="always")
def _reduced_inertia(dyn, cd, A, w):
    """Upper triangle of M = Aᵀ H A + H_z (symmetric), column by column through H A."""
    m00 = m01 = m02 = m11 = m12 = m22 = 0.0
    for c in range(3):
        for i in range(2):
            o = 3 * i
            arm_Hv(dyn, i, cd, A[o, c], A[o + 1, c], A[o + 2, c], w, W_HA + o)
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for k in range(6):
            a0 += A[k, 0] * w[W_HA + k]
            a1 += A[k, 1] * w[W_HA + k]
            a2 += A[k, 2] * w[W_HA + k]
        if c == 0:
            m00, m01, m02 = a0, a1, a2
        elif c == 1:
            m11, m12 = a1, a2
        else:
            m22 = a2
    m00 += dyn[DYN_OBJECT_MASS]
    m11 += dyn[DYN_OBJECT_MASS]
    m22 += dyn[DYN_OBJECT_INERTIA]
    return m00, m01, m02, m11, m12, m22


@njit(cache=CACHE, error_model="numpy")
def plant_accel(zd, tau_app, dyn, fric, cs, cd, sd, A, B, qd, phid, zdd, w):
    """Reduced closed-chain dynamics: (Aᵀ H A + H_z) z̈ = Aᵀ (τ - F_v q̇) - Aᵀ(H B ż + C q̇ + G) - g_z.

    Writes z̈ (3,). Returns the determinant of the reduced inertia (non-positive: broken).
    ``w`` work array of at least WORK entries.
    """
    for k in range(6):
        w[W_BZ + k] = B[k, 0] * zd[0] + B[k, 1] * zd[1] + B[k, 2] * zd[2]
    for i in range(2):
        o = 3 * i
        arm_hcg(dyn, i, cs, cd, sd, phid, w[W_BZ + o], w[W_BZ + o + 1], w[W_BZ + o + 2], qd[o],
                qd[o + 1], qd[o + 2], w, W_U + o)  # fmt: skip
    for k in range(6):
        w[W_U + k] += fric[k] * qd[k] - tau_app[k]
    r0 = 0.0
    r1 = -dyn[DYN_OBJECT_WEIGHT]
    r2 = 0.0
    for k in range(6):
        r0 -= A[k, 0] * w[W_U + k]
        r1 -= A[k, 1] * w[W_U + k]
        r2 -= A[k, 2] * w[W_U + k]
    m = _reduced_inertia(dyn, cd, A, w)
    zdd[0], zdd[1], zdd[2], det = solve_reduced(m, (r0, r1, r2))
    return det


@njit(cache=CACHE, error_model="numpy")
def contact_wrench(tau_app, zd, zdd, dyn, fric, cs, cd, sd, Ji, A, B, qd, phid, F, w):
    """F (6,) = J_B⁻ᵀ (τ - F_v q̇ - H q̈ - C q̇ - G) with q̈ = A z̈ + B ż (eq. 2)."""
    for k in range(6):
        w[W_QDD + k] = (
            A[k, 0] * zdd[0]
            + A[k, 1] * zdd[1]
            + A[k, 2] * zdd[2]
            + B[k, 0] * zd[0]
            + B[k, 1] * zd[1]
            + B[k, 2] * zd[2]
        )
    for i in range(2):
        o = 3 * i
        arm_hcg(dyn, i, cs, cd, sd, phid, w[W_QDD + o], w[W_QDD + o + 1], w[W_QDD + o + 2],
                qd[o], qd[o + 1], qd[o + 2], w, W_V + o)  # fmt: skip
        for c in range(3):
            w[W_V + o + c] = tau_app[o + c] - fric[o + c] * qd[o + c] - w[W_V + o + c]
        Jt = (Ji[i, 0, 0], Ji[i, 0, 1], Ji[i, 0, 2], Ji[i, 1, 0], Ji[i, 1, 1], Ji[i, 1, 2],
              Ji[i, 2, 0], Ji[i, 2, 1], Ji[i, 2, 2])  # fmt: skip
        F[o], F[o + 1], F[o + 2] = arm_wrench(Jt, (w[W_V + o], w[W_V + o + 1], w[W_V + o + 2]))


@njit(cache=CACHE, error_model="numpy")
def estimate(qm, qdm, geo, zh, zdh):
    """Object state from measured joints: forward kinematics of each arm, averaged."""
    for k in range(3):
        zh[k] = 0.0
        zdh[k] = 0.0
    for i in range(2):
        bx, by = geo[i, GEO_BASE_X], geo[i, GEO_BASE_Y]
        l1, l2, l3 = geo[i, GEO_L1], geo[i, GEO_L2], geo[i, GEO_L3]
        gx, gy = geo[i, GEO_GRASP_X], geo[i, GEO_GRASP_Y]
        cga, sga = geo[i, GEO_COS_GRASP], geo[i, GEO_SIN_GRASP]
        p1 = qm[3 * i]
        p2 = p1 + qm[3 * i + 1]
        p3 = p2 + qm[3 * i + 2]
        w1 = qdm[3 * i]
        w2 = w1 + qdm[3 * i + 1]
        w3 = w2 + qdm[3 * i + 2]
        s1, c1 = sincos(p1)  # libm's sin and cos, bit for bit
        s2, c2 = sincos(p2)
        s3, c3 = sincos(p3)
        ex = bx + l1 * c1 + l2 * c2 + l3 * c3
        ey = by + l1 * s1 + l2 * s2 + l3 * s3
        vx = -(l1 * s1 * w1 + l2 * s2 * w2 + l3 * s3 * w3)
        vy = l1 * c1 * w1 + l2 * c2 * w2 + l3 * c3 * w3
        # θ = φ3 - grasp angle - the whole turns the joint angles carried at the start: the
        # measured angles are multi-turn, so θ is too (never re-wrapped)
        ct = c3 * cga + s3 * sga
        st = s3 * cga - c3 * sga
        th = p3 - math.atan2(sga, cga) - geo[i, GEO_TURNS]
        rx = ct * gx - st * gy
        ry = st * gx + ct * gy
        zh[0] += 0.5 * (ex - rx)
        zh[1] += 0.5 * (ey - ry)
        zh[2] += 0.5 * th
        zdh[0] += 0.5 * (vx + w3 * ry)
        zdh[1] += 0.5 * (vy - w3 * rx)
        zdh[2] += 0.5 * w3
