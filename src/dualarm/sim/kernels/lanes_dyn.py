"""The controller (eq. 5-12, V of eq. 13) of the lane kernel and the dynamics products of a lane:
the scalar kernel's arithmetic (:mod:`~.dynamics`, :mod:`~.controller`, shared) in one loop over
the lanes of a block, lanes innermost. Rows: :mod:`~.lanes_rows`; kinematics at IN already
filled. Units: m, rad, s, kg, N, N m.
"""

from __future__ import annotations

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.controller import desired_wrenches, map_row, sliding
from dualarm.sim.kernels.dynamics import arm_params, hcg, hv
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
    at,
    get3,
    put3,
    put6,
)
from dualarm.sim.kernels.layout import (
    DYN_ARM,
    DYN_OBJECT_INERTIA,
    DYN_OBJECT_MASS,
    DYN_OBJECT_WEIGHT,
    GAIN_GAMMA,
    GAIN_KS,
    GAIN_SQUEEZE,
)

L = LANES


@njit(cache=CACHE, error_model="numpy", inline="always")
def lane_params(R, dyn, i, n):
    """Arm i's dynamics parameters of lane n from the dynamics rows ``dyn`` (DC or DP)."""
    return arm_params(R, (dyn + DYN_ARM * i) * L + n, L)


@njit(cache=CACHE, error_model="numpy", inline="always")
def lane_hv(R, dyn, i, n, v):
    """H_i v of lane n (:func:`~.dynamics.hv`)."""
    return hv(lane_params(R, dyn, i, n), get3(R, CD + 3 * i, n), v)


@njit(cache=CACHE, error_model="numpy", inline="always")
def lane_hcg(R, dyn, i, n, h, v, out):
    """Rows out + 3 i .. + 2 of lane n = H_i h + C_i v + G_i (:func:`~.dynamics.hcg`)."""
    cphi = (at(R, CS + 6 * i, n), at(R, CS + 6 * i + 2, n), at(R, CS + 6 * i + 4, n))
    d = lane_params(R, dyn, i, n)
    x = hcg(d, get3(R, CD + 3 * i, n), get3(R, SD + 3 * i, n), get3(R, PHID + 3 * i, n), cphi, h, v)
    put3(R, out + 3 * i, n, x)


@njit(cache=CACHE, error_model="numpy", inline="always")
def _sliding(R, n, gains):
    """(ż_r, z̈_r, s0) of lane n, each a triple (eq. 5, 7)."""
    x0, y0, s0 = sliding(gains[0], at(R, IN_Z, n), at(R, IN_ZD, n), at(R, ZR, n), at(R, ZRD, n),
                         at(R, ZRDD, n))  # fmt: skip
    x1, y1, s1 = sliding(gains[1], at(R, IN_Z + 1, n), at(R, IN_ZD + 1, n), at(R, ZR + 1, n),
                         at(R, ZRD + 1, n), at(R, ZRDD + 1, n))  # fmt: skip
    x2, y2, s2 = sliding(gains[2], at(R, IN_Z + 2, n), at(R, IN_ZD + 2, n), at(R, ZR + 2, n),
                         at(R, ZRD + 2, n), at(R, ZRDD + 2, n))  # fmt: skip
    return (x0, x1, x2), (y0, y1, y2), (s0, s1, s2)


@njit(cache=CACHE, error_model="numpy", inline="always")
def _map_rows(R, n, k, zdr, zddr, s0):
    """Row k of q̇_r = A ż_r, q̈_r = A z̈_r + B ż_r and s = A s0 (lane n)."""
    qdr, qddr, s = map_row(get3(R, A + 3 * k, n), get3(R, B + 3 * k, n), zdr, zddr, s0)
    R[(QDR + k) * L + n] = qdr
    R[(QDDR + k) * L + n] = qddr
    R[(S + k) * L + n] = s


@njit(cache=CACHE, error_model="numpy", inline="always")
def _arm_command(R, n, i):
    """TAU_NEW rows of arm i (lane n): H q̈_r + C q̇_r + G + J_iᵀ F_i^d (eq. 12 before K_s s)."""
    o = 3 * i
    lane_hcg(R, DC, i, n, get3(R, QDDR + o, n), get3(R, QDR + o, n), TAU_NEW)
    f0, f1, f2 = get3(R, FD + o, n)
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
    g = (gains[GAIN_GAMMA], gains[GAIN_GAMMA + 1], gains[GAIN_GAMMA + 2])
    q0, q1 = gains[GAIN_SQUEEZE], gains[GAIN_SQUEEZE + 1]
    ks0, ks1, ks2 = gains[GAIN_KS], gains[GAIN_KS + 1], gains[GAIN_KS + 2]
    ks3, ks4, ks5 = gains[GAIN_KS + 3], gains[GAIN_KS + 4], gains[GAIN_KS + 5]
    for n in range(L):
        m = at(R, DC + DYN_OBJECT_MASS, n)
        inertia = at(R, DC + DYN_OBJECT_INERTIA, n)
        zdr, zddr, s0 = _sliding(R, n, g)
        f1 = m * zddr[1] + at(R, DC + DYN_OBJECT_WEIGHT, n)
        r = (at(R, RC, n), at(R, RC + 1, n), at(R, RC + 2, n), at(R, RC + 3, n))
        nrm = (at(R, CS + 4, n), at(R, CS + 5, n), at(R, CS + 10, n), at(R, CS + 11, n))
        fd = desired_wrenches(m * zddr[0], f1, inertia * zddr[2], r, nrm, q0, q1, squeeze)
        put6(R, FD, n, fd)
        _map_rows(R, n, 0, zdr, zddr, s0)
        _map_rows(R, n, 1, zdr, zddr, s0)
        _map_rows(R, n, 2, zdr, zddr, s0)
        _map_rows(R, n, 3, zdr, zddr, s0)
        _map_rows(R, n, 4, zdr, zddr, s0)
        _map_rows(R, n, 5, zdr, zddr, s0)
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
    g = (gains[GAIN_GAMMA], gains[GAIN_GAMMA + 1], gains[GAIN_GAMMA + 2])
    for n in range(L):  # eq. 13
        m = at(R, DC + DYN_OBJECT_MASS, n)
        inertia = at(R, DC + DYN_OBJECT_INERTIA, n)
        _, _, (s00, s01, s02) = _sliding(R, n, g)
        V = 0.5 * (m * (s00 * s00 + s01 * s01) + inertia * s02 * s02)
        h0, h1, h2 = lane_hv(R, DC, 0, n, get3(R, S, n))
        h3, h4, h5 = lane_hv(R, DC, 1, n, get3(R, S + 3, n))
        V += 0.5 * at(R, S, n) * h0
        V += 0.5 * at(R, S + 1, n) * h1
        V += 0.5 * at(R, S + 2, n) * h2
        V += 0.5 * at(R, S + 3, n) * h3
        V += 0.5 * at(R, S + 4, n) * h4
        V += 0.5 * at(R, S + 5, n) * h5
        R[V_NEW * L + n] = V
