"""Lane versions of the closed-chain kinematics (eq. 1) and of the reference lookup: the scalar
kernel's arithmetic (:mod:`~dualarm.sim.kernels.kinematics`, :mod:`~dualarm.sim.kernels.zref`)
in the same order, one loop over the LANES rollouts of a block with the lane innermost, so that
LLVM vectorises across lanes. Rows: :mod:`~dualarm.sim.kernels.lanes_rows`.

Lanes whose kinematics fail compute on (NaN or clamped values) and carry their status in KST:
nothing branches on a lane, the caller masks.
"""

from __future__ import annotations

import math

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.lanes_rows import (
    CD,
    COEF,
    CS,
    CTH,
    IN_Z,
    IN_ZD,
    JI,
    KMAX,
    KST,
    LANES,
    PHID,
    QD,
    RC,
    RIN,
    RTAU,
    SD,
    STH,
    ZR,
    ZRD,
    ZRDD,
    A,
    B,
    J,
)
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

L = LANES


@njit(cache=CACHE, error_model="numpy")
def trig_lanes(R):
    """CTH, STH = cos θ, sin θ of IN_Z (libm's sincos, one lane at a time)."""
    for n in range(L):
        s, c = sincos(R[(IN_Z + 2) * L + n])
        R[CTH * L + n] = c
        R[STH * L + n] = s


@njit(cache=CACHE, error_model="numpy", inline="always")
def _ik(R, n, i, bx, by, l1, l2, l3, gx, gy, cga, sga, elbow, l11, l22, den, tol):
    """Arm i's inverse kinematics at lane n (kinematics._arm_angles): status into KST (arm 0's
    failure first), RC, CS, CD, SD; returns (rx, ry, c1, s1, cφ2, sφ2, c3, s3)."""
    cs = CS + 6 * i
    ct = R[CTH * L + n]
    st = R[STH * L + n]
    rx = ct * gx - st * gy
    ry = st * gx + ct * gy
    c3 = ct * cga - st * sga
    s3 = st * cga + ct * sga
    wx = R[IN_Z * L + n] + rx - l3 * c3 - bx
    wy = R[(IN_Z + 1) * L + n] + ry - l3 * s3 - by
    w2 = wx * wx + wy * wy
    c2 = (w2 - l11 - l22) / den
    ok = abs(c2) <= 1.0
    code = 0.0 if ok else (float(WORKSPACE) if math.isfinite(c2) else float(DIVERGED))
    s2 = elbow * math.sqrt(1.0 - c2 * c2)
    if ok and abs(s2) < tol:
        code = float(SINGULAR)
    prev = R[KST * L + n]
    R[KST * L + n] = prev if prev != 0.0 else code
    k1 = l1 + l2 * c2
    k2 = l2 * s2
    c1 = (k1 * wx + k2 * wy) / w2
    s1 = (k1 * wy - k2 * wx) / w2
    cphi2 = c1 * c2 - s1 * s2
    sphi2 = s1 * c2 + c1 * s2
    R[(RC + 2 * i) * L + n] = rx
    R[(RC + 2 * i + 1) * L + n] = ry
    R[cs * L + n] = c1
    R[(cs + 1) * L + n] = s1
    R[(cs + 2) * L + n] = cphi2
    R[(cs + 3) * L + n] = sphi2
    R[(cs + 4) * L + n] = c3
    R[(cs + 5) * L + n] = s3
    R[(CD + 3 * i) * L + n] = c1 * cphi2 + s1 * sphi2
    R[(SD + 3 * i) * L + n] = s1 * cphi2 - c1 * sphi2
    R[(CD + 3 * i + 1) * L + n] = c1 * c3 + s1 * s3
    R[(SD + 3 * i + 1) * L + n] = s1 * c3 - c1 * s3
    R[(CD + 3 * i + 2) * L + n] = cphi2 * c3 + sphi2 * s3
    R[(SD + 3 * i + 2) * L + n] = sphi2 * c3 - cphi2 * s3
    return rx, ry, c1, s1, cphi2, sphi2, c3, s3


@njit(cache=CACHE, error_model="numpy", inline="always")
def _jacobian(R, n, i, l1, l2, l3, c1, s1, cphi2, sphi2, c3, s3):
    """J and J⁻¹ of arm i at lane n (kinematics._arm_jacobian); returns J⁻¹ row-major."""
    jj = J + 9 * i
    ji = JI + 9 * i
    # Jacobian and its inverse by cofactors
    jx2 = -l3 * s3
    jy2 = l3 * c3
    jx1 = jx2 - l2 * sphi2
    jy1 = jy2 + l2 * cphi2
    jx0 = jx1 - l1 * s1
    jy0 = jy1 + l1 * c1
    R[jj * L + n] = jx0
    R[(jj + 1) * L + n] = jx1
    R[(jj + 2) * L + n] = jx2
    R[(jj + 3) * L + n] = jy0
    R[(jj + 4) * L + n] = jy1
    R[(jj + 5) * L + n] = jy2
    R[(jj + 6) * L + n] = 1.0
    R[(jj + 7) * L + n] = 1.0
    R[(jj + 8) * L + n] = 1.0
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
    i00 = m00 * inv
    i01 = m01 * inv
    i02 = m02 * inv
    i10 = m10 * inv
    i11 = m11 * inv
    i12 = m12 * inv
    i20 = m20 * inv
    i21 = m21 * inv
    i22 = m22 * inv
    R[ji * L + n] = i00
    R[(ji + 1) * L + n] = i01
    R[(ji + 2) * L + n] = i02
    R[(ji + 3) * L + n] = i10
    R[(ji + 4) * L + n] = i11
    R[(ji + 5) * L + n] = i12
    R[(ji + 6) * L + n] = i20
    R[(ji + 7) * L + n] = i21
    R[(ji + 8) * L + n] = i22
    return i00, i01, i02, i10, i11, i12, i20, i21, i22


@njit(cache=CACHE, error_model="numpy", inline="always")
def _maps(R, n, i, l1, l2, ml3, rx, ry, c1, s1, cphi2, sphi2, c3, s3, inv):
    """A, B rows, q̇ and φ̇ of arm i at lane n (kinematics._arm_velocity_maps); ``inv`` = J⁻¹."""
    i00, i01, i02, i10, i11, i12, i20, i21, i22 = inv
    aa = A + 9 * i
    bb = B + 9 * i
    # A_i = J⁻¹ Eᵀ
    a02 = -ry * i00 + rx * i01 + i02
    a12 = -ry * i10 + rx * i11 + i12
    a22 = -ry * i20 + rx * i21 + i22
    R[aa * L + n] = i00
    R[(aa + 1) * L + n] = i01
    R[(aa + 2) * L + n] = a02
    R[(aa + 3) * L + n] = i10
    R[(aa + 4) * L + n] = i11
    R[(aa + 5) * L + n] = a12
    R[(aa + 6) * L + n] = i20
    R[(aa + 7) * L + n] = i21
    R[(aa + 8) * L + n] = a22
    zd0 = R[IN_ZD * L + n]
    zd1 = R[(IN_ZD + 1) * L + n]
    zd2 = R[(IN_ZD + 2) * L + n]
    q0 = i00 * zd0 + i01 * zd1 + a02 * zd2
    q1 = i10 * zd0 + i11 * zd1 + a12 * zd2
    q2 = i20 * zd0 + i21 * zd1 + a22 * zd2
    R[(QD + 3 * i) * L + n] = q0
    R[(QD + 3 * i + 1) * L + n] = q1
    R[(QD + 3 * i + 2) * L + n] = q2
    p0 = q0
    p1 = p0 + q1
    p2 = p1 + q2
    R[(PHID + 3 * i) * L + n] = p0
    R[(PHID + 3 * i + 1) * L + n] = p1
    R[(PHID + 3 * i + 2) * L + n] = p2
    # B_i = J⁻¹ (Ėᵀ - J̇ A_i)
    dx2 = ml3 * c3 * p2
    dy2 = ml3 * s3 * p2
    dx1 = dx2 - l2 * cphi2 * p1
    dy1 = dy2 - l2 * sphi2 * p1
    dx0 = dx1 - l1 * c1 * p0
    dy0 = dy1 - l1 * s1 * p0
    vx = -(dx0 * i00 + dx1 * i10 + dx2 * i20)
    vy = -(dy0 * i00 + dy1 * i10 + dy2 * i20)
    R[bb * L + n] = i00 * vx + i01 * vy
    R[(bb + 3) * L + n] = i10 * vx + i11 * vy
    R[(bb + 6) * L + n] = i20 * vx + i21 * vy
    vx = -(dx0 * i01 + dx1 * i11 + dx2 * i21)
    vy = -(dy0 * i01 + dy1 * i11 + dy2 * i21)
    R[(bb + 1) * L + n] = i00 * vx + i01 * vy
    R[(bb + 4) * L + n] = i10 * vx + i11 * vy
    R[(bb + 7) * L + n] = i20 * vx + i21 * vy
    vx = -(dx0 * a02 + dx1 * a12 + dx2 * a22)
    vy = -(dy0 * a02 + dy1 * a12 + dy2 * a22)
    vx -= zd2 * rx
    vy -= zd2 * ry
    R[(bb + 2) * L + n] = i00 * vx + i01 * vy
    R[(bb + 5) * L + n] = i10 * vx + i11 * vy
    R[(bb + 8) * L + n] = i20 * vx + i21 * vy


@njit(cache=CACHE, error_model="numpy", inline="always")
def _arm(R, geo, tol, i):
    """Arm i's inverse kinematics, Jacobian, its inverse, rows of A and B, q̇ and φ̇ (all lanes).
    The status of arm i is combined into KST (arm 0's failure first)."""
    bx, by = geo[i, GEO_BASE_X], geo[i, GEO_BASE_Y]
    l1, l2, l3 = geo[i, GEO_L1], geo[i, GEO_L2], geo[i, GEO_L3]
    gx, gy = geo[i, GEO_GRASP_X], geo[i, GEO_GRASP_Y]
    cga, sga, elbow = geo[i, GEO_COS_GRASP], geo[i, GEO_SIN_GRASP], geo[i, GEO_ELBOW]
    l11 = l1 * l1
    l22 = l2 * l2
    den = 2.0 * l1 * l2
    ml3 = -l3
    for n in range(L):
        rx, ry, c1, s1, cphi2, sphi2, c3, s3 = _ik(
            R, n, i, bx, by, l1, l2, l3, gx, gy, cga, sga, elbow, l11, l22, den, tol
        )
        inv = _jacobian(R, n, i, l1, l2, l3, c1, s1, cphi2, sphi2, c3, s3)
        _maps(R, n, i, l1, l2, ml3, rx, ry, c1, s1, cphi2, sphi2, c3, s3, inv)


@njit(cache=CACHE, error_model="numpy")
def kinematics_lanes(R, geo, tol):
    """:func:`~dualarm.sim.kernels.kinematics.kinematics` at (IN_Z, IN_ZD) of every lane, the
    status in KST; CTH, STH must hold cos θ, sin θ (:func:`trig_lanes`)."""
    for n in range(L):
        R[KST * L + n] = 0.0
    _arm(R, geo, tol, 0)
    _arm(R, geo, tol, 1)


@njit(cache=CACHE, error_model="numpy")
def reference_lanes(R):
    """ZR, ZRD, ZRDD from each lane's piece (COEF), time into it (RTAU) and inside flag (RIN),
    by the scalar kernel's Horner scheme (leading zero coefficients change nothing)."""
    for a in range(3):
        for n in range(L):
            tau = R[RTAU * L + n]
            v = 0.0
            d1 = 0.0
            d2 = 0.0
            for j in range(KMAX - 1, -1, -1):
                d2 = d2 * tau + 2.0 * d1
                d1 = d1 * tau + v
                v = v * tau + R[(COEF + KMAX * a + j) * L + n]
            inside = R[RIN * L + n] != 0.0
            R[(ZR + a) * L + n] = v
            R[(ZRD + a) * L + n] = d1 if inside else 0.0
            R[(ZRDD + a) * L + n] = d2 if inside else 0.0
