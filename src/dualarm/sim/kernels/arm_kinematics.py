"""One arm's closed-chain kinematics at an object state (eq. 1), written out for 3 links: the one
source of this arithmetic for both kernels (:mod:`~.kinematics` per rollout, :mod:`~.lanes_kin`
per lane, see docs/architecture.md).

Pure functions: scalars (and tuples of them) in, a tuple out, nothing written, no branch (a
failure is a status in the result), so that the lane loop still vectorises across lanes. No
trigonometric function of a joint angle: the cosines and sines follow algebraically from the
closed-form inverse kinematics, given cos θ and sin θ. Units: m, rad, s.
"""

from __future__ import annotations

import math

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


@njit(cache=CACHE, error_model="numpy", inline="always")
def arm_geometry(geo, i):
    """Arm i's (base x, base y, l1, l2, l3, grasp x, grasp y, cos, sin of the grasp angle,
    elbow sign) from the geometry array."""
    return (
        geo[i, GEO_BASE_X], geo[i, GEO_BASE_Y], geo[i, GEO_L1], geo[i, GEO_L2], geo[i, GEO_L3],
        geo[i, GEO_GRASP_X], geo[i, GEO_GRASP_Y], geo[i, GEO_COS_GRASP], geo[i, GEO_SIN_GRASP],
        geo[i, GEO_ELBOW],
    )  # fmt: skip


@njit(cache=CACHE, error_model="numpy", inline="always")
def arm_angles(g, x, y, ct, st, tol):
    """Inverse kinematics of one arm (geometry ``g``) at the object position (x, y) with
    cos θ = ct, sin θ = st: (status, r, cs, cd, sd) with the status as a float (layout's OK,
    WORKSPACE, DIVERGED or SINGULAR; the values are NaN or meaningless then), r = (r_x, r_y) the
    contact offset, cs = (cos, sin) of the absolute link angles φ1, φ2, φ3 interleaved, cd, sd the
    cos, sin of the differences φ1-φ2, φ1-φ3, φ2-φ3."""
    bx, by, l1, l2, l3, gx, gy, cga, sga, elbow = g
    rx = ct * gx - st * gy
    ry = st * gx + ct * gy
    c3 = ct * cga - st * sga
    s3 = st * cga + ct * sga
    wx = x + rx - l3 * c3 - bx
    wy = y + ry - l3 * s3 - by
    w2 = wx * wx + wy * wy
    c2 = (w2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    ok = abs(c2) <= 1.0
    s2 = elbow * math.sqrt(1.0 - c2 * c2)
    bad = float(WORKSPACE) if math.isfinite(c2) else float(DIVERGED)
    code = (float(SINGULAR) if abs(s2) < tol else 0.0) if ok else bad
    k1 = l1 + l2 * c2
    k2 = l2 * s2
    c1 = (k1 * wx + k2 * wy) / w2
    s1 = (k1 * wy - k2 * wx) / w2
    cp = c1 * c2 - s1 * s2
    sp = s1 * c2 + c1 * s2
    cd = (c1 * cp + s1 * sp, c1 * c3 + s1 * s3, cp * c3 + sp * s3)
    sd = (s1 * cp - c1 * sp, s1 * c3 - c1 * s3, sp * c3 - cp * s3)
    return code, (rx, ry), (c1, s1, cp, sp, c3, s3), cd, sd


@njit(cache=CACHE, error_model="numpy", inline="always")
def arm_jacobian(g, cs):
    """(J, J⁻¹) of the arm's last link (x, y, φ_3) in its joint angles, both 3x3 row-major."""
    l1, l2, l3 = g[2], g[3], g[4]
    c1, s1, cp, sp, c3, s3 = cs
    # columns: J_x,k = -Σ_{j>=k} l_j s_j, J_y,k = Σ_{j>=k} l_j c_j, J_ω,k = 1
    jx2 = -l3 * s3
    jy2 = l3 * c3
    jx1 = jx2 - l2 * sp
    jy1 = jy2 + l2 * cp
    jx0 = jx1 - l1 * s1
    jy0 = jy1 + l1 * c1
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
    J = (jx0, jx1, jx2, jy0, jy1, jy2, 1.0, 1.0, 1.0)
    Ji = (m00 * inv, m01 * inv, m02 * inv, m10 * inv, m11 * inv, m12 * inv, m20 * inv,
          m21 * inv, m22 * inv)  # fmt: skip
    return J, Ji


@njit(cache=CACHE, error_model="numpy", inline="always")
def arm_rates(r, Ji, zd0, zd1, zd2):
    """The arm's rows of A of eq. 1 (q̇ = A ż; 3x3 row-major), q̇ = A ż and the absolute angle
    rates φ̇: (A, q̇, φ̇)."""
    rx, ry = r
    i00, i01, i02, i10, i11, i12, i20, i21, i22 = Ji
    # A_i = J⁻¹ Eᵀ, Eᵀ = [[1,0,-ry],[0,1,rx],[0,0,1]]
    a02 = -ry * i00 + rx * i01 + i02
    a12 = -ry * i10 + rx * i11 + i12
    a22 = -ry * i20 + rx * i21 + i22
    q0 = i00 * zd0 + i01 * zd1 + a02 * zd2
    q1 = i10 * zd0 + i11 * zd1 + a12 * zd2
    q2 = i20 * zd0 + i21 * zd1 + a22 * zd2
    p1 = q0 + q1
    return (i00, i01, a02, i10, i11, a12, i20, i21, a22), (q0, q1, q2), (q0, p1, p1 + q2)


@njit(cache=CACHE, error_model="numpy", inline="always")
def arm_bmap(g, r, cs, Ji, A, phid, thd):
    """The arm's rows of B of eq. 1 (q̈ = A z̈ + B ż; 3x3 row-major) from its A and φ̇ rows
    (:func:`arm_rates`), θ̇ = thd. Separate from :func:`arm_rates` so that a caller stores A
    first (fewer live values: the lane loop keeps its speed)."""
    l1, l2, l3 = g[2], g[3], g[4]
    rx, ry = r
    c1, s1, cp, sp, c3, s3 = cs
    i00, i01, _, i10, i11, _, i20, i21, _ = Ji
    a02, a12, a22 = A[2], A[5], A[8]
    p0, p1, p2 = phid
    # J̇ columns: J̇_x,k = -Σ_{j>=k} l_j c_j φ̇_j, J̇_y,k = -Σ l_j s_j φ̇_j
    dx2 = -l3 * c3 * p2
    dy2 = -l3 * s3 * p2
    dx1 = dx2 - l2 * cp * p1
    dy1 = dy2 - l2 * sp * p1
    dx0 = dx1 - l1 * c1 * p0
    dy0 = dy1 - l1 * s1 * p0
    # B_i = J⁻¹ (Ėᵀ - J̇ A_i); Ėᵀ has column 3 = (-θ̇ r_x, -θ̇ r_y, 0)
    ux = -(dx0 * i00 + dx1 * i10 + dx2 * i20)
    uy = -(dy0 * i00 + dy1 * i10 + dy2 * i20)
    vx = -(dx0 * i01 + dx1 * i11 + dx2 * i21)
    vy = -(dy0 * i01 + dy1 * i11 + dy2 * i21)
    wx = -(dx0 * a02 + dx1 * a12 + dx2 * a22)
    wy = -(dy0 * a02 + dy1 * a12 + dy2 * a22)
    wx -= thd * rx
    wy -= thd * ry
    return (i00 * ux + i01 * uy, i00 * vx + i01 * vy, i00 * wx + i01 * wy,
            i10 * ux + i11 * uy, i10 * vx + i11 * vy, i10 * wx + i11 * wy,
            i20 * ux + i21 * uy, i20 * vx + i21 * vy, i20 * wx + i21 * wy)  # fmt: skip
