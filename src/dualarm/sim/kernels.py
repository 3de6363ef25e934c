"""Compiled hot loop: the closed loop (controller eq. 5-12 driving the reduced closed-chain plant)
integrated by fixed-step RK4, for a batch of references in parallel.

This is the written-out twin of :mod:`dualarm.model` + :mod:`dualarm.control.hybrid`: the same
equations with the 3x3 algebra unrolled and no allocation inside the time loop. It never calls
a trigonometric function in the right-hand side: the joint-angle cosines and sines follow
algebraically from the closed-form inverse kinematics. Tests compare it with the numpy model
integrated by scipy.

Array layouts (all float64):
- ``geo`` (2, 11): per arm base x, base y, l1, l2, l3, grasp x, grasp y, cos and sin of the
  grasp angle, elbow sign, and 2π times the whole turns of φ_3 - grasp angle - θ at the start.
- ``dyn`` (39,): per arm (offset 18 i) the 3x3 coupling M row-major, link inertias (3), rotor
  inertias (3), g·μ (3); then object mass, inertia, mass·g. One for the controller's model,
  one for the plant.
- ``gains`` (11,): γ (3), K_s (6), desired squeeze normal force per contact (2).
- ``lim`` (4, 6): joint min, joint max, velocity max, torque max.
- ``opts`` (8,): dt, steps per control sample (0 = continuous), saturate (0/1), stop at first
  violation (0/1), noise on (0/1), record (0/1), singular tolerance, t_end.

Units: m, rad, s, kg, N, N m.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

OK, VIOLATION, DIVERGED, WORKSPACE, SINGULAR = 0, 1, 2, 3, 4
DIVERGENCE_SPEED = 1e3
"""Object speed [m/s or rad/s] taken as a diverged integration."""
STATUS_TEXT = {
    OK: "ok",
    VIOLATION: "stopped at the first limit violation",
    DIVERGED: "the simulation diverged (non-finite state or an object speed above 1000 m/s)",
    WORKSPACE: "the object left an arm's workspace (inverse kinematics has no solution)",
    SINGULAR: "an arm reached a singular configuration",
}


@njit(cache=True)
def _ref_eval(breaks, coefs, t, zr, zrd, zrdd):
    """Reference z_d, ż_d, z̈_d at time t (piecewise polynomial, held at rest outside)."""
    P = coefs.shape[0]
    K = coefs.shape[2]
    t0 = breaks[0]
    tf = breaks[P]
    inside = t >= t0 and t <= tf
    tc = min(max(t, t0), tf)
    # the piece holding tc: bisection on the breaks (references may have many pieces)
    k = 0
    hi = P - 1
    while k < hi:
        mid = (k + hi + 1) // 2
        if tc >= breaks[mid]:
            k = mid
        else:
            hi = mid - 1
    tau = tc - breaks[k]
    for a in range(3):
        v = 0.0
        d1 = 0.0
        d2 = 0.0
        for j in range(K - 1, -1, -1):
            d2 = d2 * tau + 2.0 * d1
            d1 = d1 * tau + v
            v = v * tau + coefs[k, a, j]
        zr[a] = v
        if inside:
            zrd[a] = d1
            zrdd[a] = d2
        else:
            zrd[a] = 0.0
            zrdd[a] = 0.0


@njit(cache=True)
def _kinematics_buffers():
    """Work arrays filled by :func:`_kinematics`: cs, cd, sd, J, Ji, A, B, q̇, φ̇, r."""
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


@njit(cache=True)
def _kinematics(z, zd, geo, sing_tol, cs, cd, sd, J, Ji, A, B, qd, phid, r):
    """Closed-chain kinematics at object state (z, ż).

    Fills per arm: cs (2,3,2) cos/sin of absolute link angles; cd, sd (2,3) cos/sin of the
    angle differences (φ1-φ2, φ1-φ3, φ2-φ3); J, Ji (2,3,3) Jacobian and its inverse; A, B (6,3) of eq. 1;
    qd (6,) = A ż; phid (2,3) absolute angle rates; r (2,2) contact offsets.
    Returns a status code.
    """
    ct = math.cos(z[2])
    st = math.sin(z[2])
    thd = zd[2]
    for i in range(2):
        bx, by, l1, l2, l3 = geo[i, 0], geo[i, 1], geo[i, 2], geo[i, 3], geo[i, 4]
        gx, gy, cga, sga, elbow = geo[i, 5], geo[i, 6], geo[i, 7], geo[i, 8], geo[i, 9]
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
            return 3 if math.isfinite(c2) else 2
        s2 = elbow * math.sqrt(1.0 - c2 * c2)
        if abs(s2) < sing_tol:
            return 4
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
        # Jacobian columns: J_x,k = -Σ_{j>=k} l_j s_j, J_y,k = Σ_{j>=k} l_j c_j, J_ω,k = 1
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
        # A_i = J⁻¹ Eᵀ, Eᵀ = [[1,0,-ry],[0,1,rx],[0,0,1]]
        for a in range(3):
            A[3 * i + a, 0] = Ji[i, a, 0]
            A[3 * i + a, 1] = Ji[i, a, 1]
            A[3 * i + a, 2] = -ry * Ji[i, a, 0] + rx * Ji[i, a, 1] + Ji[i, a, 2]
        for a in range(3):
            qd[3 * i + a] = (
                A[3 * i + a, 0] * zd[0] + A[3 * i + a, 1] * zd[1] + A[3 * i + a, 2] * zd[2]
            )
        p0 = qd[3 * i]
        p1 = p0 + qd[3 * i + 1]
        p2 = p1 + qd[3 * i + 2]
        phid[i, 0] = p0
        phid[i, 1] = p1
        phid[i, 2] = p2
        # J̇ columns: J̇_x,k = -Σ_{j>=k} l_j c_j φ̇_j, J̇_y,k = -Σ l_j s_j φ̇_j
        dx2 = -l3 * c3 * p2
        dy2 = -l3 * s3 * p2
        dx1 = dx2 - l2 * cphi2 * p1
        dy1 = dy2 - l2 * sphi2 * p1
        dx0 = dx1 - l1 * c1 * p0
        dy0 = dy1 - l1 * s1 * p0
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
    return 0


@njit(cache=True)
def _arm_Hv(dyn, i, cd, v0, v1, v2, out, off):
    """out[off:off+3] = H_i v = Sᵀ D S v + diag(rotor) v."""
    b = 18 * i
    y0 = v0
    y1 = v0 + v1
    y2 = y1 + v2
    m00, m01, m02 = dyn[b + 0], dyn[b + 1], dyn[b + 2]
    m11, m12, m22 = dyn[b + 4], dyn[b + 5], dyn[b + 8]
    c01, c02, c12 = cd[i, 0], cd[i, 1], cd[i, 2]
    w0 = (m00 + dyn[b + 9]) * y0 + m01 * c01 * y1 + m02 * c02 * y2
    w1 = m01 * c01 * y0 + (m11 + dyn[b + 10]) * y1 + m12 * c12 * y2
    w2 = m02 * c02 * y0 + m12 * c12 * y1 + (m22 + dyn[b + 11]) * y2
    out[off + 2] = w2 + dyn[b + 14] * v2
    out[off + 1] = w2 + w1 + dyn[b + 13] * v1
    out[off + 0] = w2 + w1 + w0 + dyn[b + 12] * v0


@njit(cache=True)
def _arm_Cv(dyn, i, sd, phid, v0, v1, v2, out, off):
    """out[off:off+3] += C_i(q, q̇) v = Sᵀ C_φ S v with (C_φ)_ab = M_ab sin(φa-φb) φ̇_b."""
    b = 18 * i
    y0 = v0 * phid[i, 0]
    y1 = (v0 + v1) * phid[i, 1]
    y2 = (v0 + v1 + v2) * phid[i, 2]
    m01, m02, m12 = dyn[b + 1], dyn[b + 2], dyn[b + 5]
    s01, s02, s12 = sd[i, 0], sd[i, 1], sd[i, 2]
    w0 = m01 * s01 * y1 + m02 * s02 * y2
    w1 = -m01 * s01 * y0 + m12 * s12 * y2
    w2 = -m02 * s02 * y0 - m12 * s12 * y1
    out[off + 2] += w2
    out[off + 1] += w2 + w1
    out[off + 0] += w2 + w1 + w0


@njit(cache=True)
def _arm_G(dyn, i, cs, out, off):
    """out[off:off+3] += G_i = Sᵀ (g μ_a cos φ_a)."""
    b = 18 * i
    g0 = dyn[b + 15] * cs[i, 0, 0]
    g1 = dyn[b + 16] * cs[i, 1, 0]
    g2 = dyn[b + 17] * cs[i, 2, 0]
    out[off + 2] += g2
    out[off + 1] += g2 + g1
    out[off + 0] += g2 + g1 + g0


@njit(cache=True)
def _grasp_solve(Rx, Ry, c, f0, f1, f2):
    """λ with (E Eᵀ) λ = f, E Eᵀ = [[2, 0, -Ry], [0, 2, Rx], [-Ry, Rx, c]], by elimination."""
    l2 = (f2 + 0.5 * (Ry * f0 - Rx * f1)) / (c - 0.5 * (Rx * Rx + Ry * Ry))
    return 0.5 * (f0 + Ry * l2), 0.5 * (f1 - Rx * l2), l2


@njit(cache=True)
def _controller(z, zd, zr, zrd, zrdd, dyn, gains, cs, cd, sd, J, A, B, phid, r, tau, w, with_V):
    """Eq. 5-12 at the (estimated) state, kinematics already filled. Writes τ (6,).

    Returns V of eq. 13 when ``with_V`` (else 0). ``w`` is a scratch array of 64 entries.
    """
    m = dyn[36]
    inertia = dyn[37]
    mg = dyn[38]
    # eq. 5, 7: reference velocity and its derivative, sliding variable s0
    zdr0 = zrd[0] + gains[0] * (zr[0] - z[0])
    zdr1 = zrd[1] + gains[1] * (zr[1] - z[1])
    zdr2 = zrd[2] + gains[2] * (zr[2] - z[2])
    zddr0 = zrdd[0] + gains[0] * (zrd[0] - zd[0])
    zddr1 = zrdd[1] + gains[1] * (zrd[1] - zd[1])
    zddr2 = zrdd[2] + gains[2] * (zrd[2] - zd[2])
    s00 = zd[0] - zdr0
    s01 = zd[1] - zdr1
    s02 = zd[2] - zdr2
    # eq. 6 (C_z = 0 for a planar rigid body)
    f0 = m * zddr0
    f1 = m * zddr1 + mg
    f2 = inertia * zddr2
    # eq. 8: F^d = Eᵀ λ with (E Eᵀ) λ = F_z^d; E Eᵀ = Σ_i [[1,0,-ry],[0,1,rx],[-ry,rx,1+r²]]
    Rx = r[0, 0] + r[1, 0]
    Ry = r[0, 1] + r[1, 1]
    c = 2.0 + r[0, 0] ** 2 + r[0, 1] ** 2 + r[1, 0] ** 2 + r[1, 1] ** 2
    l0, l1, l2 = _grasp_solve(Rx, Ry, c, f0, f1, f2)
    Fd = w[15:21]
    for i in range(2):
        Fd[3 * i] = l0 - r[i, 1] * l2
        Fd[3 * i + 1] = l1 + r[i, 0] * l2
        Fd[3 * i + 2] = l2
    if gains[9] != 0.0 or gains[10] != 0.0:
        # squeeze: F_int along each contact normal (the last link's direction), projected
        # onto the null space of E: F^d += F_int - Eᵀ (E Eᵀ)⁻¹ (E F_int)
        e0 = 0.0
        e1 = 0.0
        e2 = 0.0
        for i in range(2):
            fx = gains[9 + i] * cs[i, 2, 0]
            fy = gains[9 + i] * cs[i, 2, 1]
            Fd[3 * i] += fx
            Fd[3 * i + 1] += fy
            e0 += fx
            e1 += fy
            e2 += -r[i, 1] * fx + r[i, 0] * fy
        l0, l1, l2 = _grasp_solve(Rx, Ry, c, e0, e1, e2)
        for i in range(2):
            Fd[3 * i] -= l0 - r[i, 1] * l2
            Fd[3 * i + 1] -= l1 + r[i, 0] * l2
            Fd[3 * i + 2] -= l2
    # q̇_r = A ż_r, q̈_r = A z̈_r + B ż_r, s = A s0
    qdr = w[27:33]
    qddr = w[33:39]
    s = w[39:45]
    for k in range(6):
        qdr[k] = A[k, 0] * zdr0 + A[k, 1] * zdr1 + A[k, 2] * zdr2
        qddr[k] = (
            A[k, 0] * zddr0
            + A[k, 1] * zddr1
            + A[k, 2] * zddr2
            + B[k, 0] * zdr0
            + B[k, 1] * zdr1
            + B[k, 2] * zdr2
        )
        s[k] = A[k, 0] * s00 + A[k, 1] * s01 + A[k, 2] * s02
    Hs = w[45:51]
    for k in range(6):
        tau[k] = 0.0
    for i in range(2):
        o = 3 * i
        _arm_Hv(dyn, i, cd, qddr[o], qddr[o + 1], qddr[o + 2], tau, o)
        _arm_Cv(dyn, i, sd, phid, qdr[o], qdr[o + 1], qdr[o + 2], tau, o)
        _arm_G(dyn, i, cs, tau, o)
        for a in range(3):  # J_iᵀ F_i^d
            tau[o + a] += J[i, 0, a] * Fd[o] + J[i, 1, a] * Fd[o + 1] + J[i, 2, a] * Fd[o + 2]
    for k in range(6):
        tau[k] -= gains[3 + k] * s[k]
    if not with_V:
        return 0.0
    V = 0.5 * (m * (s00 * s00 + s01 * s01) + inertia * s02 * s02)
    for i in range(2):
        o = 3 * i
        _arm_Hv(dyn, i, cd, s[o], s[o + 1], s[o + 2], Hs, o)
    for k in range(6):
        V += 0.5 * s[k] * Hs[k]
    return V


@njit(cache=True)
def _plant_accel(zd, tau_app, dyn, fric, cs, cd, sd, A, B, qd, phid, zdd, w):
    """Reduced closed-chain dynamics: (Aᵀ H A + H_z) z̈ = Aᵀ (τ - F_v q̇) - Aᵀ(H B ż + C q̇ + G) - g_z.

    Writes z̈ (3,). Returns the determinant of the reduced inertia (non-positive: broken).
    ``w`` scratch of at least 40 entries (w[0:6] holds B ż afterwards).
    """
    bz = w[0:6]
    u = w[6:12]
    for k in range(6):
        bz[k] = B[k, 0] * zd[0] + B[k, 1] * zd[1] + B[k, 2] * zd[2]
        u[k] = 0.0
    for i in range(2):
        o = 3 * i
        _arm_Hv(dyn, i, cd, bz[o], bz[o + 1], bz[o + 2], u, o)
        _arm_Cv(dyn, i, sd, phid, qd[o], qd[o + 1], qd[o + 2], u, o)
        _arm_G(dyn, i, cs, u, o)
    for k in range(6):
        u[k] += fric[k] * qd[k] - tau_app[k]
    r0 = 0.0
    r1 = -dyn[38]
    r2 = 0.0
    for k in range(6):
        r0 -= A[k, 0] * u[k]
        r1 -= A[k, 1] * u[k]
        r2 -= A[k, 2] * u[k]
    # reduced inertia M = Aᵀ H A + H_z (symmetric), column by column through H A
    HA = w[24:30]
    m00 = m01 = m02 = m11 = m12 = m22 = 0.0
    for c in range(3):
        for i in range(2):
            o = 3 * i
            _arm_Hv(dyn, i, cd, A[o, c], A[o + 1, c], A[o + 2, c], HA, o)
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for k in range(6):
            a0 += A[k, 0] * HA[k]
            a1 += A[k, 1] * HA[k]
            a2 += A[k, 2] * HA[k]
        if c == 0:
            m00, m01, m02 = a0, a1, a2
        elif c == 1:
            m11, m12 = a1, a2
        else:
            m22 = a2
    m00 += dyn[36]
    m11 += dyn[36]
    m22 += dyn[37]
    # symmetric 3x3 solve by cofactors
    c00 = m11 * m22 - m12 * m12
    c01 = m12 * m02 - m01 * m22
    c02 = m01 * m12 - m11 * m02
    det = m00 * c00 + m01 * c01 + m02 * c02
    inv = 1.0 / det
    c11 = m00 * m22 - m02 * m02
    c12 = m02 * m01 - m00 * m12
    c22 = m00 * m11 - m01 * m01
    zdd[0] = (c00 * r0 + c01 * r1 + c02 * r2) * inv
    zdd[1] = (c01 * r0 + c11 * r1 + c12 * r2) * inv
    zdd[2] = (c02 * r0 + c12 * r1 + c22 * r2) * inv
    return det


@njit(cache=True)
def _contact_wrench(tau_app, zd, zdd, dyn, fric, cs, cd, sd, Ji, A, B, qd, phid, F, w):
    """F (6,) = J_B⁻ᵀ (τ - F_v q̇ - H q̈ - C q̇ - G) with q̈ = A z̈ + B ż (eq. 2)."""
    qdd = w[0:6]
    u = w[6:12]
    for k in range(6):
        qdd[k] = (
            A[k, 0] * zdd[0]
            + A[k, 1] * zdd[1]
            + A[k, 2] * zdd[2]
            + B[k, 0] * zd[0]
            + B[k, 1] * zd[1]
            + B[k, 2] * zd[2]
        )
        u[k] = 0.0
    for i in range(2):
        o = 3 * i
        _arm_Hv(dyn, i, cd, qdd[o], qdd[o + 1], qdd[o + 2], u, o)
        _arm_Cv(dyn, i, sd, phid, qd[o], qd[o + 1], qd[o + 2], u, o)
        _arm_G(dyn, i, cs, u, o)
    for i in range(2):
        o = 3 * i
        for a in range(3):
            acc = 0.0
            for c in range(3):
                acc += Ji[i, c, a] * (tau_app[o + c] - fric[o + c] * qd[o + c] - u[o + c])
            F[o + a] = acc


@njit(cache=True)
def _estimate(qm, qdm, geo, zh, zdh):
    """Object state from measured joints: forward kinematics of each arm, averaged."""
    for k in range(3):
        zh[k] = 0.0
        zdh[k] = 0.0
    for i in range(2):
        bx, by, l1, l2, l3 = geo[i, 0], geo[i, 1], geo[i, 2], geo[i, 3], geo[i, 4]
        gx, gy, cga, sga = geo[i, 5], geo[i, 6], geo[i, 7], geo[i, 8]
        p1 = qm[3 * i]
        p2 = p1 + qm[3 * i + 1]
        p3 = p2 + qm[3 * i + 2]
        w1 = qdm[3 * i]
        w2 = w1 + qdm[3 * i + 1]
        w3 = w2 + qdm[3 * i + 2]
        c1, s1 = math.cos(p1), math.sin(p1)
        c2, s2 = math.cos(p2), math.sin(p2)
        c3, s3 = math.cos(p3), math.sin(p3)
        ex = bx + l1 * c1 + l2 * c2 + l3 * c3
        ey = by + l1 * s1 + l2 * s2 + l3 * s3
        vx = -(l1 * s1 * w1 + l2 * s2 * w2 + l3 * s3 * w3)
        vy = l1 * c1 * w1 + l2 * c2 * w2 + l3 * c3 * w3
        # θ = φ3 - grasp angle - the whole turns the joint angles carried at the start: the
        # measured angles are multi-turn, so θ is too (never re-wrapped)
        ct = c3 * cga + s3 * sga
        st = s3 * cga - c3 * sga
        th = p3 - math.atan2(sga, cga) - geo[i, 10]
        rx = ct * gx - st * gy
        ry = st * gx + ct * gy
        zh[0] += 0.5 * (ex - rx)
        zh[1] += 0.5 * (ey - ry)
        zh[2] += 0.5 * th
        zdh[0] += 0.5 * (vx + w3 * ry)
        zdh[1] += 0.5 * (vy - w3 * rx)
        zdh[2] += 0.5 * w3


@njit(cache=True)
def _wrap(a):
    """a wrapped into [-π, π]."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


@njit(cache=True)
def _angles(cs, q_prev, q):
    """Relative joint angles from the absolute cosines/sines, unwrapped next to q_prev."""
    for i in range(2):
        prev_phi = 0.0
        for j in range(3):
            phi = math.atan2(cs[i, j, 1], cs[i, j, 0])
            raw = phi - prev_phi
            prev_phi = phi
            k = 3 * i + j
            q[k] = q_prev[k] + _wrap(raw - q_prev[k])


@njit(cache=True)
def rollout_one(
    geo,
    dyn_c,
    dyn_p,
    fric,
    gains,
    lim,
    opts,
    breaks,
    coefs,
    z0,
    zd0,
    q_ref,
    noise,
    rec_z,
    rec_zd,
    rec_q,
    rec_qd,
    rec_tau,
    rec_tapp,
    rec_F,
    rec_V,
    marg,
    marg_idx,
    marg_val,
    info,
):
    """Simulate one closed-loop rollout from t = breaks[0] to opts[7] (see module docstring).

    Records sample k at t0 + k dt (the last sample at t_end) when opts[5] is set; always tracks,
    per constraint kind (angle, velocity, torque) and joint, the smallest margin, its sample index
    and the value there. info = (status, number of samples evaluated).
    """
    dt = opts[0]
    every = int(opts[1])
    saturate = opts[2] != 0.0
    stop_first = opts[3] != 0.0
    noisy = opts[4] != 0.0
    record = opts[5] != 0.0
    tol = opts[6]
    t0 = breaks[0]
    t_end = opts[7]
    span = t_end - t0
    n_full = int(math.floor(span / dt + 1e-9))
    last = span - n_full * dt
    n_steps = n_full + (1 if last > 1e-12 * max(1.0, span) else 0)

    cs, cd, sd, J, Ji, A, B, qd, phid, r = _kinematics_buffers()
    # the controller's own kinematics when it sees a noisy estimate
    cs2, cd2, sd2, J2, Ji2, A2, B2, qd2, phid2, r2 = _kinematics_buffers()
    w = np.empty(64)
    wc = np.empty(64)
    zr = np.empty(3)
    zrd = np.empty(3)
    zrdd = np.empty(3)
    z = z0.copy()
    zd = zd0.copy()
    zs = np.empty(3)
    zds = np.empty(3)
    zh = np.empty(3)
    zdh = np.empty(3)
    kz = np.empty((4, 3))
    kzd = np.empty((4, 3))
    zdd = np.empty(3)
    q = q_ref.copy()
    q_prev = q_ref.copy()
    qm = np.empty(6)
    qdm = np.empty(6)
    tau = np.zeros(6)
    tau_app = np.empty(6)
    F = np.empty(6)
    V = 0.0
    for a in range(3):
        for j in range(6):
            marg[a, j] = np.inf
            marg_idx[a, j] = -1
            marg_val[a, j] = 0.0
    status = 0
    n_done = 0
    t = t0
    for k in range(n_steps + 1):
        # ---- evaluate the sample point
        for a in range(3):
            # non-finite, or an object speed no robot reaches: the integration diverged
            if not (math.isfinite(z[a]) and abs(zd[a]) < DIVERGENCE_SPEED):
                status = 2
        if status != 0:
            break
        status = _kinematics(z, zd, geo, tol, cs, cd, sd, J, Ji, A, B, qd, phid, r)
        if status != 0:
            break
        _angles(cs, q_prev, q)
        for j in range(6):
            q_prev[j] = q[j]
        new_sample = every == 0 or k % every == 0
        if new_sample:
            _ref_eval(breaks, coefs, t, zr, zrd, zrdd)
            if noisy:
                row = k // every if every > 0 else k
                for j in range(6):
                    qm[j] = q[j] + noise[row, j]
                    qdm[j] = qd[j] + noise[row, 6 + j]
                _estimate(qm, qdm, geo, zh, zdh)
                status = _kinematics(
                    zh, zdh, geo, tol, cs2, cd2, sd2, J2, Ji2, A2, B2, qd2, phid2, r2
                )
                if status != 0:
                    break
                V = _controller(
                    zh,
                    zdh,
                    zr,
                    zrd,
                    zrdd,
                    dyn_c,
                    gains,
                    cs2,
                    cd2,
                    sd2,
                    J2,
                    A2,
                    B2,
                    phid2,
                    r2,
                    tau,
                    wc,
                    record,
                )
            else:
                V = _controller(
                    z,
                    zd,
                    zr,
                    zrd,
                    zrdd,
                    dyn_c,
                    gains,
                    cs,
                    cd,
                    sd,
                    J,
                    A,
                    B,
                    phid,
                    r,
                    tau,
                    wc,
                    record,
                )
        for j in range(6):
            ta = tau[j]
            if saturate:
                ta = min(max(ta, -lim[3, j]), lim[3, j])
            tau_app[j] = ta
        det = _plant_accel(zd, tau_app, dyn_p, fric, cs, cd, sd, A, B, qd, phid, zdd, w)
        if not (det > 0.0):
            status = 4
            break
        # ---- constraints (eq. 19) and recording
        violated = False
        for j in range(6):
            m0 = min(q[j] - lim[0, j], lim[1, j] - q[j])
            m1 = 1.0 - abs(qd[j]) / lim[2, j]
            m2 = 1.0 - abs(tau[j]) / lim[3, j]
            if m0 < marg[0, j]:
                marg[0, j] = m0
                marg_idx[0, j] = k
                marg_val[0, j] = q[j]
            if m1 < marg[1, j]:
                marg[1, j] = m1
                marg_idx[1, j] = k
                marg_val[1, j] = qd[j]
            if m2 < marg[2, j]:
                marg[2, j] = m2
                marg_idx[2, j] = k
                marg_val[2, j] = tau[j]
            if m0 < 0.0 or m1 < 0.0 or m2 < 0.0:
                violated = True
        if record:
            _contact_wrench(
                tau_app, zd, zdd, dyn_p, fric, cs, cd, sd, Ji, A, B, qd, phid, F, w[32:]
            )
            for a in range(3):
                rec_z[k, a] = z[a]
                rec_zd[k, a] = zd[a]
            for j in range(6):
                rec_q[k, j] = q[j]
                rec_qd[k, j] = qd[j]
                rec_tau[k, j] = tau[j]
                rec_tapp[k, j] = tau_app[j]
                rec_F[k, j] = F[j]
            rec_V[k] = V
        n_done = k + 1
        if violated and stop_first:
            status = 1
            break
        if k == n_steps:
            break
        # ---- one RK4 step of length h
        h = dt if k < n_full else last
        for a in range(3):
            kz[0, a] = zd[a]
            kzd[0, a] = zdd[a]
        for st in range(1, 4):
            c = 0.5 * h if st < 3 else h
            for a in range(3):
                zs[a] = z[a] + c * kz[st - 1, a]
                zds[a] = zd[a] + c * kzd[st - 1, a]
            status = _kinematics(zs, zds, geo, tol, cs, cd, sd, J, Ji, A, B, qd, phid, r)
            if status != 0:
                break
            if every == 0:
                # the same command as at the sample point, written out again on purpose: a
                # shared helper taking the work arrays as tuples doubled the rollout time
                _ref_eval(breaks, coefs, t + c, zr, zrd, zrdd)
                if noisy:
                    # noise held over the step; the controller sees the estimate of the stage
                    _angles(cs, q_prev, qm)
                    for j in range(6):
                        qm[j] += noise[k, j]
                        qdm[j] = qd[j] + noise[k, 6 + j]
                    _estimate(qm, qdm, geo, zh, zdh)
                    status = _kinematics(
                        zh, zdh, geo, tol, cs2, cd2, sd2, J2, Ji2, A2, B2, qd2, phid2, r2
                    )
                    if status != 0:
                        break
                    _controller(
                        zh,
                        zdh,
                        zr,
                        zrd,
                        zrdd,
                        dyn_c,
                        gains,
                        cs2,
                        cd2,
                        sd2,
                        J2,
                        A2,
                        B2,
                        phid2,
                        r2,
                        tau,
                        wc,
                        False,
                    )
                else:
                    _controller(
                        zs,
                        zds,
                        zr,
                        zrd,
                        zrdd,
                        dyn_c,
                        gains,
                        cs,
                        cd,
                        sd,
                        J,
                        A,
                        B,
                        phid,
                        r,
                        tau,
                        wc,
                        False,
                    )
                for j in range(6):
                    ta = tau[j]
                    if saturate:
                        ta = min(max(ta, -lim[3, j]), lim[3, j])
                    tau_app[j] = ta
            det = _plant_accel(zds, tau_app, dyn_p, fric, cs, cd, sd, A, B, qd, phid, zdd, w)
            if not (det > 0.0):
                status = 4
                break
            for a in range(3):
                kz[st, a] = zds[a]
                kzd[st, a] = zdd[a]
        if status != 0:
            break
        for a in range(3):
            z[a] += h / 6.0 * (kz[0, a] + 2.0 * kz[1, a] + 2.0 * kz[2, a] + kz[3, a])
            zd[a] += h / 6.0 * (kzd[0, a] + 2.0 * kzd[1, a] + 2.0 * kzd[2, a] + kzd[3, a])
        t = t0 + (k + 1) * dt if k + 1 <= n_full else t_end
    info[0] = status
    info[1] = n_done


@njit(cache=True, parallel=True)
def rollout_batch(
    geo,
    dyn_c,
    dyn_p,
    fric,
    gains,
    lim,
    opts,
    n_pieces,
    breaks,
    coefs,
    z0,
    zd0,
    q_ref,
    noise,
    rec_z,
    rec_zd,
    rec_q,
    rec_qd,
    rec_tau,
    rec_tapp,
    rec_F,
    rec_V,
    marg,
    marg_idx,
    marg_val,
    info,
):
    """:func:`rollout_one` for each of a batch of references, in parallel over the batch.

    Per-trajectory arrays carry a leading batch axis; ``opts`` is (B, 8); references are
    padded to the longest, ``n_pieces`` (B,) says how many pieces each has. Record arrays may
    have length 1 along the batch axis when recording is off.
    """
    nb = z0.shape[0]
    rb = rec_z.shape[0]
    for b in prange(nb):
        rbi = np.int64(b) if rb == nb else np.int64(0)
        P = n_pieces[b]
        rollout_one(
            geo,
            dyn_c,
            dyn_p,
            fric,
            gains,
            lim,
            opts[b],
            breaks[b, : P + 1],
            coefs[b, :P],
            z0[b],
            zd0[b],
            q_ref,
            noise,
            rec_z[rbi],
            rec_zd[rbi],
            rec_q[rbi],
            rec_qd[rbi],
            rec_tau[rbi],
            rec_tapp[rbi],
            rec_F[rbi],
            rec_V[rbi],
            marg[b],
            marg_idx[b],
            marg_val[b],
            info[b],
        )


@njit(cache=True)
def inverse_dynamics_path(geo, dyn, z, zd, zdd, q_ref, tol, q, qd, tau, status):
    """Inverse dynamics with minimum-norm force distribution along a path (the open loop).

    For each row k of z, ż, z̈ (N, 3): joint angles q (unwrapped sample to sample from q_ref),
    q̇ = A ż and τ = H q̈ + C q̇ + G + J_Bᵀ E⁺ (H_z z̈ + g_z), the controller of eq. 12 at zero
    tracking error. status[0] = first failing row's code, status[1] = that row (-1: none).
    """
    cs, cd, sd, J, Ji, A, B, qdk, phid, r = _kinematics_buffers()
    w = np.empty(64)
    gains = np.zeros(11)
    q_prev = q_ref.copy()
    qk = np.empty(6)
    tk = np.empty(6)
    status[0] = 0
    status[1] = -1
    for k in range(z.shape[0]):
        st = _kinematics(z[k], zd[k], geo, tol, cs, cd, sd, J, Ji, A, B, qdk, phid, r)
        if st != 0:
            status[0] = st
            status[1] = k
            return
        _angles(cs, q_prev, qk)
        _controller(
            z[k], zd[k], z[k], zd[k], zdd[k], dyn, gains, cs, cd, sd, J, A, B, phid, r, tk, w, False
        )
        for j in range(6):
            q_prev[j] = qk[j]
            q[k, j] = qk[j]
            qd[k, j] = qdk[j]
            tau[k, j] = tk[j]
