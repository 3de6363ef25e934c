"""Lane versions of the plant: its forward dynamics (the reduced closed-chain z̈, eq. 2-3) and
the contact wrench, the scalar kernel's arithmetic (:mod:`~dualarm.sim.kernels.plant`) in the
same order, lanes innermost. Rows: :mod:`~dualarm.sim.kernels.lanes_rows`; kinematics at IN and
TAU_APP already filled.
"""

from __future__ import annotations

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.lanes_dyn import at, hcg, hv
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
)
from dualarm.sim.kernels.layout import (
    DYN_OBJECT_INERTIA,
    DYN_OBJECT_MASS,
    DYN_OBJECT_WEIGHT,
)

L = LANES


@njit(cache=CACHE, error_model="numpy", inline="always")
def _inertia_column(R, n, c):
    """Column c of Aᵀ H A (lane n), through H A[:, c] summed over the six joints in order."""
    o0, o1, o2 = hv(R, DP, 0, n, at(R, A + c, n), at(R, A + 3 + c, n), at(R, A + 6 + c, n))
    o3, o4, o5 = hv(R, DP, 1, n, at(R, A + 9 + c, n), at(R, A + 12 + c, n), at(R, A + 15 + c, n))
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


@njit(cache=CACHE, error_model="numpy", inline="always")
def _arm_bias(R, n, i):
    """U rows of arm i (lane n) = H_i B ż + C_i q̇ + G_i."""
    o = 3 * i
    hcg(
        R, DP, i, n,
        at(R, BZ + o, n), at(R, BZ + o + 1, n), at(R, BZ + o + 2, n),
        at(R, QD + o, n), at(R, QD + o + 1, n), at(R, QD + o + 2, n),
        U,
    )  # fmt: skip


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
        _arm_bias(R, n, 0)
        _arm_bias(R, n, 1)
        r0 = 0.0
        r1 = -at(R, DP + DYN_OBJECT_WEIGHT, n)
        r2 = 0.0
        x0, x1, x2 = _generalised_force(R, n, 0)
        r0 -= x0
        r1 -= x1
        r2 -= x2
        x0, x1, x2 = _generalised_force(R, n, 1)
        r0 -= x0
        r1 -= x1
        r2 -= x2
        x0, x1, x2 = _generalised_force(R, n, 2)
        r0 -= x0
        r1 -= x1
        r2 -= x2
        x0, x1, x2 = _generalised_force(R, n, 3)
        r0 -= x0
        r1 -= x1
        r2 -= x2
        x0, x1, x2 = _generalised_force(R, n, 4)
        r0 -= x0
        r1 -= x1
        r2 -= x2
        x0, x1, x2 = _generalised_force(R, n, 5)
        r0 -= x0
        r1 -= x1
        r2 -= x2
        # reduced inertia Aᵀ H A + H_z (upper triangle), column by column through H A
        m00, m01, m02 = _inertia_column(R, n, 0)
        _, m11, m12 = _inertia_column(R, n, 1)
        _, _, m22 = _inertia_column(R, n, 2)
        m00 += at(R, DP + DYN_OBJECT_MASS, n)
        m11 += at(R, DP + DYN_OBJECT_MASS, n)
        m22 += at(R, DP + DYN_OBJECT_INERTIA, n)
        c00 = m11 * m22 - m12 * m12
        c01 = m12 * m02 - m01 * m22
        c02 = m01 * m12 - m11 * m02
        det = m00 * c00 + m01 * c01 + m02 * c02
        inv = 1.0 / det
        c11 = m00 * m22 - m02 * m02
        c12 = m02 * m01 - m00 * m12
        c22 = m00 * m11 - m01 * m01
        R[ZDD * L + n] = (c00 * r0 + c01 * r1 + c02 * r2) * inv
        R[(ZDD + 1) * L + n] = (c01 * r0 + c11 * r1 + c12 * r2) * inv
        R[(ZDD + 2) * L + n] = (c02 * r0 + c12 * r1 + c22 * r2) * inv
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
            hcg(
                R, DP, i, n,
                at(R, QDD + o, n), at(R, QDD + o + 1, n), at(R, QDD + o + 2, n),
                at(R, QD + o, n), at(R, QD + o + 1, n), at(R, QD + o + 2, n),
                VV,
            )  # fmt: skip
        for i in range(2):
            o = 3 * i
            for a in range(3):
                acc = 0.0
                for c in range(3):
                    acc += at(R, JI + 9 * i + 3 * c + a, n) * (
                        at(R, TAU_APP + o + c, n)
                        - at(R, FR + o + c, n) * at(R, QD + o + c, n)
                        - at(R, VV + o + c, n)
                    )
                R[(F + o + a) * L + n] = acc
