"""Lane versions of the arm dynamics products, the controller (eq. 5-12, V of eq. 13), the
plant's forward dynamics and the contact wrench (eq. 2-4, 8): the scalar kernel's arithmetic
(:mod:`~dualarm.sim.kernels.dynamics`, :mod:`~dualarm.sim.kernels.controller`,
:mod:`~dualarm.sim.kernels.plant`) in the same order, lanes innermost. Rows:
:mod:`~dualarm.sim.kernels.lanes_rows`; kinematics at IN already filled.
"""

from __future__ import annotations

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.lanes_rows import (
    CD,
    CS,
    DC,
    FD,
    IN_Z,
    IN_ZD,
    LANES,
    PHID,
    QDDR,
    QDR,
    RC,
    SD,
    TAU_NEW,
    V_NEW,
    ZR,
    ZRD,
    ZRDD,
    A,
    B,
    J,
    S,
)
from dualarm.sim.kernels.layout import (
    DYN_ARM,
    DYN_GRAVITY,
    DYN_LINK_INERTIA,
    DYN_M00,
    DYN_M01,
    DYN_M02,
    DYN_M11,
    DYN_M12,
    DYN_M22,
    DYN_OBJECT_INERTIA,
    DYN_OBJECT_MASS,
    DYN_OBJECT_WEIGHT,
    DYN_ROTOR,
    GAIN_GAMMA,
    GAIN_KS,
    GAIN_SQUEEZE,
)

L = LANES


@njit(cache=CACHE, error_model="numpy", inline="always")
def at(R, row, n):
    """Row ``row`` of lane n."""
    return R[row * L + n]


@njit(cache=CACHE, error_model="numpy", inline="always")
def hv(R, dyn, i, n, v0, v1, v2):
    """(H_i v)_0..2 of lane n (dynamics rows from ``dyn``): dynamics.arm_Hv."""
    b = dyn + DYN_ARM * i
    y0 = v0
    y1 = v0 + v1
    y2 = y1 + v2
    m00, m01, m02 = at(R, b + DYN_M00, n), at(R, b + DYN_M01, n), at(R, b + DYN_M02, n)
    m11, m12, m22 = at(R, b + DYN_M11, n), at(R, b + DYN_M12, n), at(R, b + DYN_M22, n)
    c01, c02, c12 = at(R, CD + 3 * i, n), at(R, CD + 3 * i + 1, n), at(R, CD + 3 * i + 2, n)
    w0 = (m00 + at(R, b + DYN_LINK_INERTIA, n)) * y0 + m01 * c01 * y1 + m02 * c02 * y2
    w1 = m01 * c01 * y0 + (m11 + at(R, b + DYN_LINK_INERTIA + 1, n)) * y1 + m12 * c12 * y2
    w2 = m02 * c02 * y0 + m12 * c12 * y1 + (m22 + at(R, b + DYN_LINK_INERTIA + 2, n)) * y2
    o2 = w2 + at(R, b + DYN_ROTOR + 2, n) * v2
    o1 = w2 + w1 + at(R, b + DYN_ROTOR + 1, n) * v1
    o0 = w2 + w1 + w0 + at(R, b + DYN_ROTOR, n) * v0
    return o0, o1, o2


@njit(cache=CACHE, error_model="numpy", inline="always")
def cv(R, dyn, i, n, v0, v1, v2):
    """The increments of dynamics.arm_Cv (C_i v) of lane n: (w2 + w1 + w0, w2 + w1, w2)."""
    b = dyn + DYN_ARM * i
    y0 = v0 * at(R, PHID + 3 * i, n)
    y1 = (v0 + v1) * at(R, PHID + 3 * i + 1, n)
    y2 = (v0 + v1 + v2) * at(R, PHID + 3 * i + 2, n)
    m01, m02, m12 = at(R, b + DYN_M01, n), at(R, b + DYN_M02, n), at(R, b + DYN_M12, n)
    s01, s02, s12 = at(R, SD + 3 * i, n), at(R, SD + 3 * i + 1, n), at(R, SD + 3 * i + 2, n)
    w0 = m01 * s01 * y1 + m02 * s02 * y2
    w1 = -m01 * s01 * y0 + m12 * s12 * y2
    w2 = -m02 * s02 * y0 - m12 * s12 * y1
    return w2 + w1 + w0, w2 + w1, w2


@njit(cache=CACHE, error_model="numpy", inline="always")
def gv(R, dyn, i, n):
    """The increments of dynamics.arm_G (G_i) of lane n: (g2 + g1 + g0, g2 + g1, g2)."""
    b = dyn + DYN_ARM * i
    g0 = at(R, b + DYN_GRAVITY, n) * at(R, CS + 6 * i, n)
    g1 = at(R, b + DYN_GRAVITY + 1, n) * at(R, CS + 6 * i + 2, n)
    g2 = at(R, b + DYN_GRAVITY + 2, n) * at(R, CS + 6 * i + 4, n)
    return g2 + g1 + g0, g2 + g1, g2


@njit(cache=CACHE, error_model="numpy", inline="always")
def hcg(R, dyn, i, n, h0, h1, h2, c0, c1, c2, out):
    """Rows out + 3 i .. + 2 of lane n = H_i h + C_i c + G_i, summed as the scalar kernel."""
    o0, o1, o2 = hv(R, dyn, i, n, h0, h1, h2)
    x0, x1, x2 = cv(R, dyn, i, n, c0, c1, c2)
    o0 += x0
    o1 += x1
    o2 += x2
    x0, x1, x2 = gv(R, dyn, i, n)
    R[(out + 3 * i) * L + n] = o0 + x0
    R[(out + 3 * i + 1) * L + n] = o1 + x1
    R[(out + 3 * i + 2) * L + n] = o2 + x2


@njit(cache=CACHE, error_model="numpy", inline="always")
def _grasp(Rx, Ry, c, f0, f1, f2):
    l2 = (f2 + 0.5 * (Ry * f0 - Rx * f1)) / (c - 0.5 * (Rx * Rx + Ry * Ry))
    return 0.5 * (f0 + Ry * l2), 0.5 * (f1 - Rx * l2), l2


@njit(cache=CACHE, error_model="numpy", inline="always")
def _desired(R, n, f0, f1, f2, q0, q1, squeeze):
    """FD rows of lane n: controller.desired_wrenches with squeeze forces q0, q1 [N] (``squeeze``:
    a literal, whether any is non-zero)."""
    r00, r01 = at(R, RC, n), at(R, RC + 1, n)
    r10, r11 = at(R, RC + 2, n), at(R, RC + 3, n)
    Rx = r00 + r10
    Ry = r01 + r11
    c = 2.0 + r00 * r00 + r01 * r01 + r10 * r10 + r11 * r11  # x**2 is x*x exactly
    l0, l1, l2 = _grasp(Rx, Ry, c, f0, f1, f2)
    d0 = l0 - r01 * l2
    d1 = l1 + r00 * l2
    d3 = l0 - r11 * l2
    d4 = l1 + r10 * l2
    d2 = l2
    d5 = l2
    if squeeze:
        fx0 = q0 * at(R, CS + 4, n)
        fy0 = q0 * at(R, CS + 5, n)
        fx1 = q1 * at(R, CS + 10, n)
        fy1 = q1 * at(R, CS + 11, n)
        d0 += fx0
        d1 += fy0
        d3 += fx1
        d4 += fy1
        e0 = 0.0
        e1 = 0.0
        e2 = 0.0
        e0 += fx0
        e1 += fy0
        e2 += -r01 * fx0 + r00 * fy0
        e0 += fx1
        e1 += fy1
        e2 += -r11 * fx1 + r10 * fy1
        l0, l1, l2 = _grasp(Rx, Ry, c, e0, e1, e2)
        d0 -= l0 - r01 * l2
        d1 -= l1 + r00 * l2
        d2 -= l2
        d3 -= l0 - r11 * l2
        d4 -= l1 + r10 * l2
        d5 -= l2
    R[FD * L + n] = d0
    R[(FD + 1) * L + n] = d1
    R[(FD + 2) * L + n] = d2
    R[(FD + 3) * L + n] = d3
    R[(FD + 4) * L + n] = d4
    R[(FD + 5) * L + n] = d5


@njit(cache=CACHE, error_model="numpy", inline="always")
def _map_rows(R, n, k, zdr0, zdr1, zdr2, zddr0, zddr1, zddr2, s00, s01, s02):
    """Row k of q̇_r = A ż_r, q̈_r = A z̈_r + B ż_r and s = A s0 (lane n)."""
    a0, a1, a2 = at(R, A + 3 * k, n), at(R, A + 3 * k + 1, n), at(R, A + 3 * k + 2, n)
    R[(QDR + k) * L + n] = a0 * zdr0 + a1 * zdr1 + a2 * zdr2
    R[(QDDR + k) * L + n] = (
        a0 * zddr0
        + a1 * zddr1
        + a2 * zddr2
        + at(R, B + 3 * k, n) * zdr0
        + at(R, B + 3 * k + 1, n) * zdr1
        + at(R, B + 3 * k + 2, n) * zdr2
    )
    R[(S + k) * L + n] = a0 * s00 + a1 * s01 + a2 * s02


@njit(cache=CACHE, error_model="numpy", inline="always")
def _arm_command(R, n, i):
    """TAU_NEW rows of arm i (lane n): H q̈_r + C q̇_r + G + J_iᵀ F_i^d (eq. 12 before K_s s)."""
    o = 3 * i
    hcg(
        R, DC, i, n,
        at(R, QDDR + o, n), at(R, QDDR + o + 1, n), at(R, QDDR + o + 2, n),
        at(R, QDR + o, n), at(R, QDR + o + 1, n), at(R, QDR + o + 2, n),
        TAU_NEW,
    )  # fmt: skip
    f0, f1, f2 = at(R, FD + o, n), at(R, FD + o + 1, n), at(R, FD + o + 2, n)
    for a in range(3):  # J_iᵀ F_i^d
        jf = (
            at(R, J + 9 * i + a, n) * f0
            + at(R, J + 9 * i + 3 + a, n) * f1
            + at(R, J + 9 * i + 6 + a, n) * f2
        )
        R[(TAU_NEW + o + a) * L + n] += jf


@njit(cache=CACHE, error_model="numpy", inline="always")
def _controller_loop(R, gains, squeeze):
    """The lane loop of :func:`controller_lanes`, ``squeeze`` a literal (no branch inside)."""
    g0, g1, g2 = gains[GAIN_GAMMA], gains[GAIN_GAMMA + 1], gains[GAIN_GAMMA + 2]
    q0, q1 = gains[GAIN_SQUEEZE], gains[GAIN_SQUEEZE + 1]
    ks0, ks1, ks2 = gains[GAIN_KS], gains[GAIN_KS + 1], gains[GAIN_KS + 2]
    ks3, ks4, ks5 = gains[GAIN_KS + 3], gains[GAIN_KS + 4], gains[GAIN_KS + 5]
    for n in range(L):
        m = at(R, DC + DYN_OBJECT_MASS, n)
        inertia = at(R, DC + DYN_OBJECT_INERTIA, n)
        zdr0 = at(R, ZRD, n) + g0 * (at(R, ZR, n) - at(R, IN_Z, n))
        zdr1 = at(R, ZRD + 1, n) + g1 * (at(R, ZR + 1, n) - at(R, IN_Z + 1, n))
        zdr2 = at(R, ZRD + 2, n) + g2 * (at(R, ZR + 2, n) - at(R, IN_Z + 2, n))
        zddr0 = at(R, ZRDD, n) + g0 * (at(R, ZRD, n) - at(R, IN_ZD, n))
        zddr1 = at(R, ZRDD + 1, n) + g1 * (at(R, ZRD + 1, n) - at(R, IN_ZD + 1, n))
        zddr2 = at(R, ZRDD + 2, n) + g2 * (at(R, ZRD + 2, n) - at(R, IN_ZD + 2, n))
        s00 = at(R, IN_ZD, n) - zdr0
        s01 = at(R, IN_ZD + 1, n) - zdr1
        s02 = at(R, IN_ZD + 2, n) - zdr2
        f1 = m * zddr1 + at(R, DC + DYN_OBJECT_WEIGHT, n)
        _desired(R, n, m * zddr0, f1, inertia * zddr2, q0, q1, squeeze)
        _map_rows(R, n, 0, zdr0, zdr1, zdr2, zddr0, zddr1, zddr2, s00, s01, s02)
        _map_rows(R, n, 1, zdr0, zdr1, zdr2, zddr0, zddr1, zddr2, s00, s01, s02)
        _map_rows(R, n, 2, zdr0, zdr1, zdr2, zddr0, zddr1, zddr2, s00, s01, s02)
        _map_rows(R, n, 3, zdr0, zdr1, zdr2, zddr0, zddr1, zddr2, s00, s01, s02)
        _map_rows(R, n, 4, zdr0, zdr1, zdr2, zddr0, zddr1, zddr2, s00, s01, s02)
        _map_rows(R, n, 5, zdr0, zdr1, zdr2, zddr0, zddr1, zddr2, s00, s01, s02)
        _arm_command(R, n, 0)
        _arm_command(R, n, 1)
        R[TAU_NEW * L + n] -= ks0 * at(R, S, n)
        R[(TAU_NEW + 1) * L + n] -= ks1 * at(R, S + 1, n)
        R[(TAU_NEW + 2) * L + n] -= ks2 * at(R, S + 2, n)
        R[(TAU_NEW + 3) * L + n] -= ks3 * at(R, S + 3, n)
        R[(TAU_NEW + 4) * L + n] -= ks4 * at(R, S + 4, n)
        R[(TAU_NEW + 5) * L + n] -= ks5 * at(R, S + 5, n)


@njit(cache=CACHE, error_model="numpy")
def controller_lanes(R, gains, with_V):
    """TAU_NEW (and V_NEW when ``with_V``) of every lane: controller.controller at (IN_Z, IN_ZD)
    tracking (ZR, ZRD, ZRDD) with the controller's dynamics DC."""
    if gains[GAIN_SQUEEZE] != 0.0 or gains[GAIN_SQUEEZE + 1] != 0.0:
        _controller_loop(R, gains, True)
    else:
        _controller_loop(R, gains, False)
    if not with_V:
        return
    g0, g1, g2 = gains[GAIN_GAMMA], gains[GAIN_GAMMA + 1], gains[GAIN_GAMMA + 2]
    for n in range(L):  # eq. 13
        m = at(R, DC + DYN_OBJECT_MASS, n)
        inertia = at(R, DC + DYN_OBJECT_INERTIA, n)
        s00 = at(R, IN_ZD, n) - (at(R, ZRD, n) + g0 * (at(R, ZR, n) - at(R, IN_Z, n)))
        s01 = at(R, IN_ZD + 1, n) - (
            at(R, ZRD + 1, n) + g1 * (at(R, ZR + 1, n) - at(R, IN_Z + 1, n))
        )
        s02 = at(R, IN_ZD + 2, n) - (
            at(R, ZRD + 2, n) + g2 * (at(R, ZR + 2, n) - at(R, IN_Z + 2, n))
        )
        V = 0.5 * (m * (s00 * s00 + s01 * s01) + inertia * s02 * s02)
        h0, h1, h2 = hv(R, DC, 0, n, at(R, S, n), at(R, S + 1, n), at(R, S + 2, n))
        h3, h4, h5 = hv(R, DC, 1, n, at(R, S + 3, n), at(R, S + 4, n), at(R, S + 5, n))
        V += 0.5 * at(R, S, n) * h0
        V += 0.5 * at(R, S + 1, n) * h1
        V += 0.5 * at(R, S + 2, n) * h2
        V += 0.5 * at(R, S + 3, n) * h3
        V += 0.5 * at(R, S + 4, n) * h4
        V += 0.5 * at(R, S + 5, n) * h5
        R[V_NEW * L + n] = V
