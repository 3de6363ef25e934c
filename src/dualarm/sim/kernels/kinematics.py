"""Closed-chain kinematics of the two arms at an object state (eq. 1), written out for 3 links.

No trigonometric function of a joint angle: the cosines and sines follow algebraically from the
closed-form inverse kinematics (one cos and sin of θ per call). Twin: :mod:`dualarm.model`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.layout import (
    DIVERGED,
    GEO_BASE_X,
    GEO_BASE_Y,
    GEO_COS_GRASP,
    GEO_ELBOW,
    GEO_GRASP_X,
    GEO_GRASP_Y,
    GEO_L1,
    GEO_L2,
    GEO_L3,
    GEO_SIN_GRASP,
    SINGULAR,
    WORKSPACE,
)
from dualarm.sim.kernels.libm import sincos


@njit(cache=CACHE, error_model="numpy")
def kinematics_buffers():
    """Work arrays filled by :func:`kinematics`: cs, cd, sd, J, Ji, A, B, q̇, φ̇, r."""
    return (
        np.empty((2, 3, 2)),
        np.empty((2, 3)),
        np.empty((2, 3)),
        np.empty((2, 3, 3)),
        np.empty((2, 3, 3)),
        np.empty((6, 3)),
        np.empty((6, 3)),
        np.empty(6),
        np.empty((2, 3)),
        np.empty((2, 2)),
    )


@njit(cache=CACHE, error_model="numpy", inline="always")
def _arm_angles(z, geo, i, sing_tol, cs, cd, sd, r, ct, st):
    """Inverse kinematics of arm i: fills cs[i], cd[i], sd[i], r[i]; returns a status code."""
    bx, by = geo[i, GEO_BASE_X], geo[i, GEO_BASE_Y]
    l1, l2, l3 = geo[i, GEO_L1], geo[i, GEO_L2], geo[i, GEO_L3]
    gx, gy = geo[i, GEO_GRASP_X], geo[i, GEO_GRASP_Y]
    cga, sga, elbow = geo[i, GEO_COS_GRASP], geo[i, GEO_SIN_GRASP], geo[i, GEO_ELBOW]
    rx = ct * gx - st * gy
    ry = st * gx + ct * gy
    r[i, 0] = rx
    r[i, 1] = ry
    c3 = ct * cga - st * sga
    s3 = st * cga + ct * sga
    wx = z[0] + rx - l3 * c3 - bx
    wy = z[1] + ry - l3 * s3 - by
    w2 = wx * wx + wy * wy
    c2 = (w2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    if not (abs(c2) <= 1.0):
        return WORKSPACE if math.isfinite(c2) else DIVERGED
    s2 = elbow * math.sqrt(1.0 - c2 * c2)
    if abs(s2) < sing_tol:
        return SINGULAR
    k1 = l1 + l2 * c2
    k2 = l2 * s2
    c1 = (k1 * wx + k2 * wy) / w2
    s1 = (k1 * wy - k2 * wx) / w2
    cphi2 = c1 * c2 - s1 * s2
    sphi2 = s1 * c2 + c1 * s2
    cs[i, 0, 0] = c1
    cs[i, 0, 1] = s1
    cs[i, 1, 0] = cphi2
    cs[i, 1, 1] = sphi2
    cs[i, 2, 0] = c3
    cs[i, 2, 1] = s3
    # differences φa - φb for (0,1), (0,2), (1,2)
    cd[i, 0] = c1 * cphi2 + s1 * sphi2
    sd[i, 0] = s1 * cphi2 - c1 * sphi2
    cd[i, 1] = c1 * c3 + s1 * s3
    sd[i, 1] = s1 * c3 - c1 * s3
    cd[i, 2] = cphi2 * c3 + sphi2 * s3
    sd[i, 2] = sphi2 * c3 - cphi2 * s3
    return 0


@njit(cache=CACHE, error_model="numpy", inline="always")
def _arm_jacobian(geo, i, cs, J, Ji):
    """Jacobian J[i] of arm i's last link (x, y, φ_3) in its joint angles, and its inverse."""
    l1, l2, l3 = geo[i, GEO_L1], geo[i, GEO_L2], geo[i, GEO_L3]
    c1, s1 = cs[i, 0, 0], cs[i, 0, 1]
    cphi2, sphi2 = cs[i, 1, 0], cs[i, 1, 1]
    c3, s3 = cs[i, 2, 0], cs[i, 2, 1]
    # columns: J_x,k = -Σ_{j>=k} l_j s_j, J_y,k = Σ_{j>=k} l_j c_j, J_ω,k = 1
    jx2 = -l3 * s3
    jy2 = l3 * c3
    jx1 = jx2 - l2 * sphi2
    jy1 = jy2 + l2 * cphi2
    jx0 = jx1 - l1 * s1
    jy0 = jy1 + l1 * c1
    J[i, 0, 0] = jx0
    J[i, 0, 1] = jx1
    J[i, 0, 2] = jx2
    J[i, 1, 0] = jy0
    J[i, 1, 1] = jy1
    J[i, 1, 2] = jy2
    J[i, 2, 0] = 1.0
    J[i, 2, 1] = 1.0
    J[i, 2, 2] = 1.0
    # inverse of [[jx0 jx1 jx2],[jy0 jy1 jy2],[1 1 1]] by cofactors
    m00 = jy1 - jy2
    m01 = jx2 - jx1
    m02 = jx1 * jy2 - jx2 * jy1
    m10 = jy2 - jy0
    m11 = jx0 - jx2
    m12 = jx2 * jy0 - jx0 * jy2
    m20 = jy0 - jy1
    m21 = jx1 - jx0
    m22 = jx0 * jy1 - jx1 * jy0
    det = jx0 * m00 + jy0 * m01 + m02
    inv = 1.0 / det
    Ji[i, 0, 0] = m00 * inv
    Ji[i, 0, 1] = m01 * inv
    Ji[i, 0, 2] = m02 * inv
    Ji[i, 1, 0] = m10 * inv
    Ji[i, 1, 1] = m11 * inv
    Ji[i, 1, 2] = m12 * inv
    Ji[i, 2, 0] = m20 * inv
    Ji[i, 2, 1] = m21 * inv
    Ji[i, 2, 2] = m22 * inv


@njit(cache=CACHE, error_model="numpy", inline="always")
def _arm_velocity_maps(zd, geo, i, cs, Ji, A, B, qd, phid, r):
    """Rows 3i..3i+2 of A and B (eq. 1), q̇ = A ż and the absolute angle rates of arm i."""
    l1, l2, l3 = geo[i, GEO_L1], geo[i, GEO_L2], geo[i, GEO_L3]
    rx, ry = r[i, 0], r[i, 1]
    thd = zd[2]
    # A_i = J⁻¹ Eᵀ, Eᵀ = [[1,0,-ry],[0,1,rx],[0,0,1]]
    for a in range(3):
        A[3 * i + a, 0] = Ji[i, a, 0]
        A[3 * i + a, 1] = Ji[i, a, 1]
        A[3 * i + a, 2] = -ry * Ji[i, a, 0] + rx * Ji[i, a, 1] + Ji[i, a, 2]
    for a in range(3):
        qd[3 * i + a] = A[3 * i + a, 0] * zd[0] + A[3 * i + a, 1] * zd[1] + A[3 * i + a, 2] * zd[2]
    p0 = qd[3 * i]
    p1 = p0 + qd[3 * i + 1]
    p2 = p1 + qd[3 * i + 2]
    phid[i, 0] = p0
    phid[i, 1] = p1
    phid[i, 2] = p2
    # J̇ columns: J̇_x,k = -Σ_{j>=k} l_j c_j φ̇_j, J̇_y,k = -Σ l_j s_j φ̇_j
    dx2 = -l3 * cs[i, 2, 0] * p2
    dy2 = -l3 * cs[i, 2, 1] * p2
    dx1 = dx2 - l2 * cs[i, 1, 0] * p1
    dy1 = dy2 - l2 * cs[i, 1, 1] * p1
    dx0 = dx1 - l1 * cs[i, 0, 0] * p0
    dy0 = dy1 - l1 * cs[i, 0, 1] * p0
    # B_i = J⁻¹ (Ėᵀ - J̇ A_i); Ėᵀ has column 3 = (-θ̇ r_x, -θ̇ r_y, 0)
    for c in range(3):
        ja = A[3 * i, c]
        jb = A[3 * i + 1, c]
        jc = A[3 * i + 2, c]
        vx = -(dx0 * ja + dx1 * jb + dx2 * jc)
        vy = -(dy0 * ja + dy1 * jb + dy2 * jc)
        if c == 2:
            vx -= thd * rx
            vy -= thd * ry
        for a in range(3):
            B[3 * i + a, c] = Ji[i, a, 0] * vx + Ji[i, a, 1] * vy


@njit(cache=CACHE, error_model="numpy")
def kinematics(z, zd, geo, sing_tol, cs, cd, sd, J, Ji, A, B, qd, phid, r):
    """Closed-chain kinematics at object state (z, ż) (eq. 1).

    Fills per arm: cs (2,3,2) cos/sin of absolute link angles; cd, sd (2,3) cos/sin of the
    angle differences (φ1-φ2, φ1-φ3, φ2-φ3); J, Ji (2,3,3) Jacobian and its inverse; A, B (6,3)
    of eq. 1; qd (6,) = A ż; phid (2,3) absolute angle rates; r (2,2) contact offsets.
    Returns a status code (layout's OK, WORKSPACE, SINGULAR or DIVERGED).
    """
    st, ct = sincos(z[2])  # libm's sin and cos, bit for bit
    for i in range(2):
        status = _arm_angles(z, geo, i, sing_tol, cs, cd, sd, r, ct, st)
        if status != 0:
            return status
        _arm_jacobian(geo, i, cs, J, Ji)
        _arm_velocity_maps(zd, geo, i, cs, Ji, A, B, qd, phid, r)
    return 0


@njit(cache=CACHE, error_model="numpy")
def wrap(a):
    """a wrapped into [-π, π]."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


@njit(cache=CACHE, error_model="numpy")
def angles(cs, q_prev, q):
    """Relative joint angles from the absolute cosines/sines, unwrapped next to q_prev."""
    for i in range(2):
        prev_phi = 0.0
        for j in range(3):
            phi = math.atan2(cs[i, j, 1], cs[i, j, 0])
            raw = phi - prev_phi
            prev_phi = phi
            k = 3 * i + j
            q[k] = q_prev[k] + wrap(raw - q_prev[k])
