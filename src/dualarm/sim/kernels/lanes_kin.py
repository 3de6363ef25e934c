"""The closed-chain kinematics (eq. 1) and the reference lookup of the lane kernel: the scalar
kernel's arithmetic (:mod:`~.arm_kinematics`, shared; :mod:`~.zref`) in one loop over the LANES
rollouts of a block with the lane innermost, so that LLVM vectorises across lanes. Rows:
:mod:`~.lanes_rows`. Units: m, rad, s.

Lanes whose kinematics fail compute on (NaN or clamped values) and carry their status in KST:
nothing branches on a lane, the caller masks.
"""

from __future__ import annotations

from numba import njit

from dualarm.sim.kernels.arm_kinematics import (
    arm_angles,
    arm_bmap,
    arm_geometry,
    arm_jacobian,
    arm_rates,
)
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
    at,
    put2,
    put3,
    put6,
    put9,
)
from dualarm.sim.kernels.libm import sincos
from dualarm.sim.kernels.zref import horner

L = LANES


@njit(cache=CACHE, error_model="numpy")
def trig_lanes(R):
    """CTH, STH = cos θ, sin θ of IN_Z (libm's sincos, one lane at a time)."""
    for n in range(L):
        s, c = sincos(R[(IN_Z + 2) * L + n])
        R[CTH * L + n] = c
        R[STH * L + n] = s


@njit(cache=CACHE, error_model="numpy", inline="always")
def _arm(R, geo, tol, i):
    """Arm i's inverse kinematics, Jacobian, its inverse, rows of A and B, q̇ and φ̇ (all lanes,
    :mod:`~.arm_kinematics`). The status of arm i is combined into KST (arm 0's failure first)."""
    g = arm_geometry(geo, i)
    for n in range(L):
        x, y, ct, st = at(R, IN_Z, n), at(R, IN_Z + 1, n), at(R, CTH, n), at(R, STH, n)
        # each result stored as soon as computed: fewer live values, the loop keeps its speed
        code, r, cs, cd, sd = arm_angles(g, x, y, ct, st, tol)
        prev = at(R, KST, n)
        R[KST * L + n] = prev if prev != 0.0 else code
        put2(R, RC + 2 * i, n, r)
        put6(R, CS + 6 * i, n, cs)
        put3(R, CD + 3 * i, n, cd)
        put3(R, SD + 3 * i, n, sd)
        Jt, Ji = arm_jacobian(g, cs)
        put9(R, J + 9 * i, n, Jt)
        put9(R, JI + 9 * i, n, Ji)
        zd0, zd1, zd2 = at(R, IN_ZD, n), at(R, IN_ZD + 1, n), at(R, IN_ZD + 2, n)
        At, qd, phid = arm_rates(r, Ji, zd0, zd1, zd2)
        put9(R, A + 9 * i, n, At)
        put3(R, QD + 3 * i, n, qd)
        put3(R, PHID + 3 * i, n, phid)
        put9(R, B + 9 * i, n, arm_bmap(g, r, cs, Ji, At, phid, zd2))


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
            v = d1 = d2 = 0.0
            for j in range(KMAX - 1, -1, -1):
                v, d1, d2 = horner(v, d1, d2, tau, R[(COEF + KMAX * a + j) * L + n])
            inside = R[RIN * L + n] != 0.0
            R[(ZR + a) * L + n] = v
            R[(ZRD + a) * L + n] = d1 if inside else 0.0
            R[(ZRDD + a) * L + n] = d2 if inside else 0.0
