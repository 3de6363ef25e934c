"""Closed-chain kinematics of the two arms at an object state (eq. 1) for the scalar kernel: the
arithmetic of :mod:`~.arm_kinematics` (shared with the lane kernel) stored into per-rollout
arrays, and the joint angles. One cos and sin of θ per call. Units: m, rad, s. Twin:
:mod:`dualarm.model`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dualarm.sim.kernels.arm_kinematics import (
    arm_angles,
    arm_bmap,
    arm_geometry,
    arm_jacobian,
    arm_rates,
)
from dualarm.sim.kernels.cachedir import CACHE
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
def _put_rows(a, o, t):
    """Rows o .. o + 2 of a (k x 3) = the 9-tuple t, row-major."""
    a[o, 0], a[o, 1], a[o, 2] = t[0], t[1], t[2]
    a[o + 1, 0], a[o + 1, 1], a[o + 1, 2] = t[3], t[4], t[5]
    a[o + 2, 0], a[o + 2, 1], a[o + 2, 2] = t[6], t[7], t[8]


@njit(cache=CACHE, error_model="numpy", inline="always")
def _put33(a, i, t):
    """a[i] (3 x 3) = the 9-tuple t, row-major."""
    a[i, 0, 0], a[i, 0, 1], a[i, 0, 2] = t[0], t[1], t[2]
    a[i, 1, 0], a[i, 1, 1], a[i, 1, 2] = t[3], t[4], t[5]
    a[i, 2, 0], a[i, 2, 1], a[i, 2, 2] = t[6], t[7], t[8]


@njit(cache=CACHE, error_model="numpy")
def kinematics(z, zd, geo, sing_tol, cs, cd, sd, J, Ji, A, B, qd, phid, r):
    """Closed-chain kinematics at object state (z, ż) (eq. 1), arm by arm (:mod:`~.arm_kinematics`).

    Fills per arm: cs (2,3,2) cos/sin of absolute link angles; cd, sd (2,3) cos/sin of the
    angle differences (φ1-φ2, φ1-φ3, φ2-φ3); J, Ji (2,3,3) Jacobian and its inverse; A, B (6,3)
    of eq. 1; qd (6,) = A ż; phid (2,3) absolute angle rates; r (2,2) contact offsets.
    Returns a status code (layout's OK, WORKSPACE, SINGULAR or DIVERGED).
    """
    st, ct = sincos(z[2])  # libm's sin and cos, bit for bit
    for i in range(2):
        g = arm_geometry(geo, i)
        code, ri, csi, cdi, sdi = arm_angles(g, z[0], z[1], ct, st, sing_tol)
        if code != 0.0:
            return int(code)
        r[i, 0], r[i, 1] = ri
        cs[i, 0, 0], cs[i, 0, 1], cs[i, 1, 0], cs[i, 1, 1], cs[i, 2, 0], cs[i, 2, 1] = csi
        cd[i, 0], cd[i, 1], cd[i, 2] = cdi
        sd[i, 0], sd[i, 1], sd[i, 2] = sdi
        Jt, Jit = arm_jacobian(g, csi)
        _put33(J, i, Jt)
        _put33(Ji, i, Jit)
        At, qdi, phidi = arm_rates(ri, Jit, zd[0], zd[1], zd[2])
        _put_rows(A, 3 * i, At)
        qd[3 * i], qd[3 * i + 1], qd[3 * i + 2] = qdi
        phid[i, 0], phid[i, 1], phid[i, 2] = phidi
        _put_rows(B, 3 * i, arm_bmap(g, ri, csi, Jit, At, phidi, zd[2]))
    return 0


@njit(cache=CACHE, error_model="numpy")
def wrap(a):
    """a wrapped into [-π, π]."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


@njit(cache=CACHE, error_model="numpy", inline="always")
def joint_angle(c, s, prev_phi, q_prev):
    """(q, φ): the relative joint angle of a link with absolute angle φ = atan2(s, c) after one
    at prev_phi, unwrapped next to q_prev."""
    phi = math.atan2(s, c)
    return q_prev + wrap(phi - prev_phi - q_prev), phi


@njit(cache=CACHE, error_model="numpy")
def angles(cs, q_prev, q):
    """Relative joint angles from the absolute cosines/sines, unwrapped next to q_prev."""
    for i in range(2):
        phi = 0.0
        for j in range(3):
            k = 3 * i + j
            q[k], phi = joint_angle(cs[i, j, 0], cs[i, j, 1], phi, q_prev[k])
