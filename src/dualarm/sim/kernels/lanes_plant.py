"""The plant of the lane kernel: its forward dynamics (the reduced closed-chain z̈, eq. 2-3) and
the contact wrench, the scalar kernel's arithmetic (:mod:`~.plant`, :mod:`~.dynamics`, shared)
in the same order, lanes innermost. Units: m, rad, s, kg, N, N m. Rows: :mod:`~dualarm.sim.kernels.lanes_rows`; kinematics at IN and
TAU_APP already filled.
"""

from __future__ import annotations

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.lanes_dyn import lane_hcg, lane_hv
from dualarm.sim.kernels.lanes_rows import (
    BZ,
    DET,
    DP,
    FR,
    IN_ZD,
    JI,
    LANES,
    QD,
    QDD,
    TAU_APP,
    VV,
    ZDD,
    A,
    B,
    F,
    U,
    at,
    get3,
    put3,
)
from dualarm.sim.kernels.layout import (
    DYN_OBJECT_INERTIA,
    DYN_OBJECT_MASS,
    DYN_OBJECT_WEIGHT,
)
from dualarm.sim.kernels.plant import arm_wrench, solve_reduced

L = LANES


@njit(cache=CACHE, error_model="numpy", inline="always")
def _inertia_column(R, n, c):
    """Column c of Aᵀ H A (lane n), through H A[:, c] summed over the six joints in order."""
    o0, o1, o2 = lane_hv(R, DP, 0, n, (at(R, A + c, n), at(R, A + 3 + c, n), at(R, A + 6 + c, n)))
    o3, o4, o5 = lane_hv(R, DP, 1, n, (at(R, A + 9 + c, n), at(R, A + 12 + c, n),
                                        at(R, A + 15 + c, n)))  # fmt: skip
    a0 = 0.0
    a1 = 0.0
    a2 = 0.0
    a0 += at(R, A, n) * o0
    a1 += at(R, A + 1, n) * o0
    a2 += at(R, A + 2, n) * o0
    a0 += at(R, A + 3, n) * o1
    a1 += at(R, A + 4, n) * o1
    a2 += at(R, A + 5, n) * o1
    a0 += at(R, A + 6, n) * o2
    a1 += at(R, A + 7, n) * o2
    a2 += at(R, A + 8, n) * o2
    a0 += at(R, A + 9, n) * o3
    a1 += at(R, A + 10, n) * o3
    a2 += at(R, A + 11, n) * o3
    a0 += at(R, A + 12, n) * o4
    a1 += at(R, A + 13, n) * o4
    a2 += at(R, A + 14, n) * o4
    a0 += at(R, A + 15, n) * o5
    a1 += at(R, A + 16, n) * o5
    a2 += at(R, A + 17, n) * o5
    return a0, a1, a2


@njit(cache=CACHE, error_model="numpy", inline="always")
def _generalised_force(R, n, k):
    """U row k (lane n) += F_v q̇ - τ_applied, and its three contributions to Aᵀ U."""
    u = at(R, U + k, n) + (at(R, FR + k, n) * at(R, QD + k, n) - at(R, TAU_APP + k, n))
    return at(R, A + 3 * k, n) * u, at(R, A + 3 * k + 1, n) * u, at(R, A + 3 * k + 2, n) * u


@njit(cache=CACHE, error_model="numpy", inline="always")
def _bz_row(R, n, k, zd0, zd1, zd2):
    """BZ row k (lane n) = (B ż)_k."""
    R[(BZ + k) * L + n] = (
        at(R, B + 3 * k, n) * zd0 + at(R, B + 3 * k + 1, n) * zd1 + at(R, B + 3 * k + 2, n) * zd2
    )


@njit(cache=CACHE, error_model="numpy")
def plant_lanes(R):
    """ZDD and DET of every lane: plant.plant_accel at IN_ZD under TAU_APP with the plant's
    dynamics DP and friction FR."""
    for n in range(L):
        zd0, zd1, zd2 = at(R, IN_ZD, n), at(R, IN_ZD + 1, n), at(R, IN_ZD + 2, n)
        _bz_row(R, n, 0, zd0, zd1, zd2)
        _bz_row(R, n, 1, zd0, zd1, zd2)
        _bz_row(R, n, 2, zd0, zd1, zd2)
        _bz_row(R, n, 3, zd0, zd1, zd2)
        _bz_row(R, n, 4, zd0, zd1, zd2)
        _bz_row(R, n, 5, zd0, zd1, zd2)
        lane_hcg(R, DP, 0, n, get3(R, BZ, n), get3(R, QD, n), U)
        lane_hcg(R, DP, 1, n, get3(R, BZ + 3, n), get3(R, QD + 3, n), U)
        r0 = 0.0
        r1 = -at(R, DP + DYN_OBJECT_WEIGHT, n)
        r2 = 0.0
        x0, x1, x2 = _generalised_force(R, n, 0)
        r0, r1, r2 = r0 - x0, r1 - x1, r2 - x2
        x0, x1, x2 = _generalised_force(R, n, 1)
        r0, r1, r2 = r0 - x0, r1 - x1, r2 - x2
        x0, x1, x2 = _generalised_force(R, n, 2)
        r0, r1, r2 = r0 - x0, r1 - x1, r2 - x2
        x0, x1, x2 = _generalised_force(R, n, 3)
        r0, r1, r2 = r0 - x0, r1 - x1, r2 - x2
        x0, x1, x2 = _generalised_force(R, n, 4)
        r0, r1, r2 = r0 - x0, r1 - x1, r2 - x2
        x0, x1, x2 = _generalised_force(R, n, 5)
        r0, r1, r2 = r0 - x0, r1 - x1, r2 - x2
        # reduced inertia Aᵀ H A + H_z (upper triangle), column by column through H A
        m00, m01, m02 = _inertia_column(R, n, 0)
        _, m11, m12 = _inertia_column(R, n, 1)
        _, _, m22 = _inertia_column(R, n, 2)
        m00 += at(R, DP + DYN_OBJECT_MASS, n)
        m11 += at(R, DP + DYN_OBJECT_MASS, n)
        m22 += at(R, DP + DYN_OBJECT_INERTIA, n)
        zdd0, zdd1, zdd2, det = solve_reduced((m00, m01, m02, m11, m12, m22), (r0, r1, r2))
        put3(R, ZDD, n, (zdd0, zdd1, zdd2))
        R[DET * L + n] = det


@njit(cache=CACHE, error_model="numpy")
def wrench_lanes(R):
    """F of every lane: plant.contact_wrench at IN_ZD with ZDD under TAU_APP."""
    for n in range(L):
        zd0, zd1, zd2 = at(R, IN_ZD, n), at(R, IN_ZD + 1, n), at(R, IN_ZD + 2, n)
        a0, a1, a2 = at(R, ZDD, n), at(R, ZDD + 1, n), at(R, ZDD + 2, n)
        for k in range(6):
            R[(QDD + k) * L + n] = (
                at(R, A + 3 * k, n) * a0
                + at(R, A + 3 * k + 1, n) * a1
                + at(R, A + 3 * k + 2, n) * a2
                + at(R, B + 3 * k, n) * zd0
                + at(R, B + 3 * k + 1, n) * zd1
                + at(R, B + 3 * k + 2, n) * zd2
            )
        for i in range(2):
            o = 3 * i
            lane_hcg(R, DP, i, n, get3(R, QDD + o, n), get3(R, QD + o, n), VV)
            e0, e1, e2 = get3(R, VV + o, n)
            t0, t1, t2 = get3(R, TAU_APP + o, n)
            f0, f1, f2 = get3(R, FR + o, n)
            q0, q1, q2 = get3(R, QD + o, n)
            e = (t0 - f0 * q0 - e0, t1 - f1 * q1 - e1, t2 - f2 * q2 - e2)
            Ji = (at(R, JI + 9 * i, n), at(R, JI + 9 * i + 1, n), at(R, JI + 9 * i + 2, n),
                  at(R, JI + 9 * i + 3, n), at(R, JI + 9 * i + 4, n), at(R, JI + 9 * i + 5, n),
                  at(R, JI + 9 * i + 6, n), at(R, JI + 9 * i + 7, n), at(R, JI + 9 * i + 8, n))  # fmt: skip
            put3(R, F + o, n, arm_wrench(Ji, e))
