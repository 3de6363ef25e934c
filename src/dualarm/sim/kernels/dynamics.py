"""Arm dynamics products and the grasp solve (eq. 2-4, 8), written out for 3 links: the one source
of this arithmetic for both kernels (the scalar kernel through the array wrappers at the end,
the lane kernel per lane, :mod:`~.lanes_dyn`; docs/architecture.md).

Arm i's joint-space inertia is H_i = Sᵀ D S + diag(rotor) with S the lower-triangular summation
(absolute angles φ = S q) and D_ab = M_ab cos(φa - φb) (+ link inertia on the diagonal); the
products below never form H. The pure functions take the arm's parameters ``d`` (a tuple,
:func:`arm_params`) and its kinematic state as scalars and return tuples, no branch. Units: kg,
m, s, N, N m. Twin: :class:`dualarm.model.arm.Arm`.
"""

from __future__ import annotations

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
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
    DYN_ROTOR,
)


@njit(cache=CACHE, error_model="numpy", inline="always")
def arm_params(P, o, s):
    """An arm's block of a dynamics vector read at P[o + s X] for its offsets X (s = 1: a ``dyn``
    array at o = DYN_ARM i; the lane kernel's rows: o = row of the block times LANES plus the
    lane, s = LANES): (M00, M01, M02, M11, M12, M22, link inertias (3), rotors (3), g μ (3))."""
    return (
        P[o + s * DYN_M00], P[o + s * DYN_M01], P[o + s * DYN_M02], P[o + s * DYN_M11],
        P[o + s * DYN_M12], P[o + s * DYN_M22], P[o + s * DYN_LINK_INERTIA],
        P[o + s * (DYN_LINK_INERTIA + 1)], P[o + s * (DYN_LINK_INERTIA + 2)], P[o + s * DYN_ROTOR],
        P[o + s * (DYN_ROTOR + 1)], P[o + s * (DYN_ROTOR + 2)], P[o + s * DYN_GRAVITY],
        P[o + s * (DYN_GRAVITY + 1)], P[o + s * (DYN_GRAVITY + 2)],
    )  # fmt: skip


@njit(cache=CACHE, error_model="numpy", inline="always")
def hv(d, cd, v):
    """H_i v = Sᵀ D S v + diag(rotor) v; cd = cos of (φ1-φ2, φ1-φ3, φ2-φ3)."""
    m00, m01, m02, m11, m12, m22, j0, j1, j2, r0, r1, r2 = d[:12]
    c01, c02, c12 = cd
    v0, v1, v2 = v
    y0 = v0
    y1 = v0 + v1
    y2 = y1 + v2
    w0 = (m00 + j0) * y0 + m01 * c01 * y1 + m02 * c02 * y2
    w1 = m01 * c01 * y0 + (m11 + j1) * y1 + m12 * c12 * y2
    w2 = m02 * c02 * y0 + m12 * c12 * y1 + (m22 + j2) * y2
    return w2 + w1 + w0 + r0 * v0, w2 + w1 + r1 * v1, w2 + r2 * v2


@njit(cache=CACHE, error_model="numpy", inline="always")
def cv(d, sd, phid, v):
    """C_i(q, q̇) v = Sᵀ C_φ S v with (C_φ)_ab = M_ab sin(φa-φb) φ̇_b; sd as cd of :func:`hv`,
    phid the absolute angle rates."""
    m01, m02, m12 = d[1], d[2], d[4]
    s01, s02, s12 = sd
    v0, v1, v2 = v
    y0 = v0 * phid[0]
    y1 = (v0 + v1) * phid[1]
    y2 = (v0 + v1 + v2) * phid[2]
    w0 = m01 * s01 * y1 + m02 * s02 * y2
    w1 = -m01 * s01 * y0 + m12 * s12 * y2
    w2 = -m02 * s02 * y0 - m12 * s12 * y1
    return w2 + w1 + w0, w2 + w1, w2


@njit(cache=CACHE, error_model="numpy", inline="always")
def gv(d, cphi):
    """G_i = Sᵀ (g μ_a cos φ_a); cphi = the cosines of the absolute angles."""
    g0 = d[12] * cphi[0]
    g1 = d[13] * cphi[1]
    g2 = d[14] * cphi[2]
    return g2 + g1 + g0, g2 + g1, g2


@njit(cache=CACHE, error_model="numpy", inline="always")
def hcg(d, cd, sd, phid, cphi, h, v):
    """H_i h + C_i v + G_i, summed in that order."""
    o0, o1, o2 = hv(d, cd, h)
    x0, x1, x2 = cv(d, sd, phid, v)
    o0 += x0
    o1 += x1
    o2 += x2
    x0, x1, x2 = gv(d, cphi)
    return o0 + x0, o1 + x1, o2 + x2


@njit(cache=CACHE, error_model="numpy", inline="always")
def grasp_solve(Rx, Ry, c, f0, f1, f2):
    """λ with (E Eᵀ) λ = f, E Eᵀ = [[2, 0, -Ry], [0, 2, Rx], [-Ry, Rx, c]], by elimination (eq. 8)."""
    l2 = (f2 + 0.5 * (Ry * f0 - Rx * f1)) / (c - 0.5 * (Rx * Rx + Ry * Ry))
    return 0.5 * (f0 + Ry * l2), 0.5 * (f1 - Rx * l2), l2


# ---- the scalar kernel's array forms (kinematics arrays of kinematics.kinematics) --------------


@njit(cache=CACHE, error_model="numpy")
def arm_Hv(dyn, i, cd, v0, v1, v2, out, off):
    """out[off:off+3] = H_i v."""
    d = arm_params(dyn, DYN_ARM * i, 1)
    out[off], out[off + 1], out[off + 2] = hv(d, (cd[i, 0], cd[i, 1], cd[i, 2]), (v0, v1, v2))


@njit(cache=CACHE, error_model="numpy")
def arm_hcg(dyn, i, cs, cd, sd, phid, h0, h1, h2, v0, v1, v2, out, off):
    """out[off:off+3] = H_i h + C_i(q, q̇) v + G_i."""
    d = arm_params(dyn, DYN_ARM * i, 1)
    out[off], out[off + 1], out[off + 2] = hcg(
        d, (cd[i, 0], cd[i, 1], cd[i, 2]), (sd[i, 0], sd[i, 1], sd[i, 2]),
        (phid[i, 0], phid[i, 1], phid[i, 2]), (cs[i, 0, 0], cs[i, 1, 0], cs[i, 2, 0]),
        (h0, h1, h2), (v0, v1, v2),
    )  # fmt: skip
