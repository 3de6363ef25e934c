"""Arm dynamics products and the grasp solve (eq. 2-4, 8), written out for 3 links.

Arm i's joint-space inertia is H_i = Sᵀ D S + diag(rotor) with S the lower-triangular summation
(absolute angles φ = S q) and D_ab = M_ab cos(φa - φb) (+ link inertia on the diagonal); the
products below never form H. Twin: :class:`dualarm.model.arm.Arm`.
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


@njit(cache=CACHE, error_model="numpy")
def arm_Hv(dyn, i, cd, v0, v1, v2, out, off):
    """out[off:off+3] = H_i v = Sᵀ D S v + diag(rotor) v."""
    b = DYN_ARM * i
    y0 = v0
    y1 = v0 + v1
    y2 = y1 + v2
    m00, m01, m02 = dyn[b + DYN_M00], dyn[b + DYN_M01], dyn[b + DYN_M02]
    m11, m12, m22 = dyn[b + DYN_M11], dyn[b + DYN_M12], dyn[b + DYN_M22]
    c01, c02, c12 = cd[i, 0], cd[i, 1], cd[i, 2]
    w0 = (m00 + dyn[b + DYN_LINK_INERTIA]) * y0 + m01 * c01 * y1 + m02 * c02 * y2
    w1 = m01 * c01 * y0 + (m11 + dyn[b + DYN_LINK_INERTIA + 1]) * y1 + m12 * c12 * y2
    w2 = m02 * c02 * y0 + m12 * c12 * y1 + (m22 + dyn[b + DYN_LINK_INERTIA + 2]) * y2
    out[off + 2] = w2 + dyn[b + DYN_ROTOR + 2] * v2
    out[off + 1] = w2 + w1 + dyn[b + DYN_ROTOR + 1] * v1
    out[off + 0] = w2 + w1 + w0 + dyn[b + DYN_ROTOR] * v0


@njit(cache=CACHE, error_model="numpy")
def arm_Cv(dyn, i, sd, phid, v0, v1, v2, out, off):
    """out[off:off+3] += C_i(q, q̇) v = Sᵀ C_φ S v with (C_φ)_ab = M_ab sin(φa-φb) φ̇_b."""
    b = DYN_ARM * i
    y0 = v0 * phid[i, 0]
    y1 = (v0 + v1) * phid[i, 1]
    y2 = (v0 + v1 + v2) * phid[i, 2]
    m01, m02, m12 = dyn[b + DYN_M01], dyn[b + DYN_M02], dyn[b + DYN_M12]
    s01, s02, s12 = sd[i, 0], sd[i, 1], sd[i, 2]
    w0 = m01 * s01 * y1 + m02 * s02 * y2
    w1 = -m01 * s01 * y0 + m12 * s12 * y2
    w2 = -m02 * s02 * y0 - m12 * s12 * y1
    out[off + 2] += w2
    out[off + 1] += w2 + w1
    out[off + 0] += w2 + w1 + w0


@njit(cache=CACHE, error_model="numpy")
def arm_G(dyn, i, cs, out, off):
    """out[off:off+3] += G_i = Sᵀ (g μ_a cos φ_a)."""
    b = DYN_ARM * i
    g0 = dyn[b + DYN_GRAVITY] * cs[i, 0, 0]
    g1 = dyn[b + DYN_GRAVITY + 1] * cs[i, 1, 0]
    g2 = dyn[b + DYN_GRAVITY + 2] * cs[i, 2, 0]
    out[off + 2] += g2
    out[off + 1] += g2 + g1
    out[off + 0] += g2 + g1 + g0


@njit(cache=CACHE, error_model="numpy")
def grasp_solve(Rx, Ry, c, f0, f1, f2):
    """λ with (E Eᵀ) λ = f, E Eᵀ = [[2, 0, -Ry], [0, 2, Rx], [-Ry, Rx, c]], by elimination (eq. 8)."""
    l2 = (f2 + 0.5 * (Ry * f0 - Rx * f1)) / (c - 0.5 * (Rx * Rx + Ry * Ry))
    return 0.5 * (f0 + Ry * l2), 0.5 * (f1 - Rx * l2), l2
