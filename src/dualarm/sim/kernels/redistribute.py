"""Online redistribution of the controller's command over the internal wrench (DESIGN §13).

With ``[controller] redistribute_feedback = true`` (and ``load_distribution = "optimal"``) the
command τ of eq. 12, feed-forward and feedback together, is moved within τ + J_Bᵀ N μ, μ ∈ R³,
to the point that minimises max_j |τ_j| / τmax_j: a torque J_Bᵀ F_int of an internal wrench
moves nothing of the rigid chain (Lemma 1), so the feedback too uses the spare joints.

N is null(E) in the base frame at the controller's state: arm 1 carries the wrench
(μ_1, μ_2, μ_3), arm 2 (-μ_1, -μ_2, -μ_3 + d_x μ_2 - d_y μ_1) with d = r_2 - r_1 the vector
between the grasp points; the minimax is the discrete Chebyshev problem of
:func:`dualarm.control.distribution.minimax_internal`, solved the same way (the best of the
15 four-row subsets, each in closed form). Units: N m, N, m.

Twin: :class:`dualarm.control.hybrid.HybridController` (``redistribute=True``).
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.layout import LIM_TAU_MAX

SUBSETS = np.array(list(combinations(range(6), 4)), dtype=np.int64)
"""(15, 4) the four-row subsets of the six normalised torques."""
WORK_R = 18 + 6
"""Entries of the work array: A (6 x 3, row-major), b (6)."""


@njit(cache=CACHE, error_model="numpy", inline="always")
def _det3(a, r0, r1, r2):
    """Determinant of rows r0, r1, r2 of a (6 x 3 stored row-major in a flat array)."""
    return (
        a[3 * r0] * (a[3 * r1 + 1] * a[3 * r2 + 2] - a[3 * r1 + 2] * a[3 * r2 + 1])
        - a[3 * r0 + 1] * (a[3 * r1] * a[3 * r2 + 2] - a[3 * r1 + 2] * a[3 * r2])
        + a[3 * r0 + 2] * (a[3 * r1] * a[3 * r2 + 1] - a[3 * r1 + 1] * a[3 * r2])
    )


@njit(cache=CACHE, error_model="numpy", inline="always")
def _cramer(x00, x01, x02, x10, x11, x12, x20, x21, x22):
    """Determinant of the 3 x 3 matrix of rows (x00, x01, x02), (x10, ...), (x20, ...)."""
    return (
        x00 * (x11 * x22 - x12 * x21)
        - x01 * (x10 * x22 - x12 * x20)
        + x02 * (x10 * x21 - x11 * x20)
    )


@njit(cache=CACHE, error_model="numpy")
def redistribute(tau, J, r, lim, w, on):
    """When ``on``: τ (6,) += J_Bᵀ N μ with μ the minimax of max_j |τ_j| / τmax_j; J (2, 3, 3)
    the arms' Jacobians and r (2, 2) the grasp offsets at the controller's state, τmax the row
    LIM_TAU_MAX of ``lim``, w a work array of at least WORK_R entries. Returns the largest
    torque ratio after (0 when off)."""
    if not on:
        return 0.0
    tmax = lim[LIM_TAU_MAX]
    a = w[0:18]
    b = w[18:24]
    dx = r[1, 0] - r[0, 0]
    dy = r[1, 1] - r[0, 1]
    for k in range(3):
        a[3 * k] = J[0, 0, k] / tmax[k]
        a[3 * k + 1] = J[0, 1, k] / tmax[k]
        a[3 * k + 2] = J[0, 2, k] / tmax[k]
        j = 3 + k
        a[3 * j] = (-J[1, 0, k] - dy * J[1, 2, k]) / tmax[j]
        a[3 * j + 1] = (-J[1, 1, k] + dx * J[1, 2, k]) / tmax[j]
        a[3 * j + 2] = -J[1, 2, k] / tmax[j]
    best = 0.0
    for j in range(6):
        b[j] = tau[j] / tmax[j]
        best = max(best, abs(b[j]))
    l0 = 0.0
    l1 = 0.0
    l2 = 0.0
    for n in range(SUBSETS.shape[0]):
        s0, s1, s2, s3 = SUBSETS[n, 0], SUBSETS[n, 1], SUBSETS[n, 2], SUBSETS[n, 3]
        c0 = _det3(a, s1, s2, s3)
        c1 = -_det3(a, s0, s2, s3)
        c2 = _det3(a, s0, s1, s3)
        c3 = -_det3(a, s0, s1, s2)
        norm = abs(c0) + abs(c1) + abs(c2) + abs(c3)
        big = 0.0
        for q in range(3):
            big = max(big, abs(a[3 * s0 + q]), abs(a[3 * s1 + q]))
            big = max(big, abs(a[3 * s2 + q]), abs(a[3 * s3 + q]))
        if not (norm > 1e-12 * big * big * big):
            continue
        beta = c0 * b[s0] + c1 * b[s1] + c2 * b[s2] + c3 * b[s3]
        h = abs(beta) / norm
        sb = 1.0 if beta > 0.0 else (-1.0 if beta < 0.0 else 0.0)
        # the three rows whose minor is not the largest |c| are solved for λ (Cramer)
        drop = 0
        cmax = abs(c0)
        if abs(c1) > cmax:
            drop, cmax = 1, abs(c1)
        if abs(c2) > cmax:
            drop, cmax = 2, abs(c2)
        if abs(c3) > cmax:
            drop = 3
        i = 0
        k0 = k1 = k2 = 0
        r0 = r1 = r2 = 0.0
        for m in range(4):
            if m == drop:
                continue
            row = s0 if m == 0 else (s1 if m == 1 else (s2 if m == 2 else s3))
            cm = c0 if m == 0 else (c1 if m == 1 else (c2 if m == 2 else c3))
            val = h * (1.0 if cm > 0.0 else (-1.0 if cm < 0.0 else 0.0)) * sb - b[row]
            if i == 0:
                k0, r0 = row, val
            elif i == 1:
                k1, r1 = row, val
            else:
                k2, r2 = row, val
            i += 1
        d = _det3(a, k0, k1, k2)
        if d == 0.0:
            continue
        a0, a1, a2 = a[3 * k0], a[3 * k0 + 1], a[3 * k0 + 2]
        b0, b1, b2 = a[3 * k1], a[3 * k1 + 1], a[3 * k1 + 2]
        e0, e1, e2 = a[3 * k2], a[3 * k2 + 1], a[3 * k2 + 2]
        u0 = _cramer(r0, a1, a2, r1, b1, b2, r2, e1, e2) / d
        u1 = _cramer(a0, r0, a2, b0, r1, b2, e0, r2, e2) / d
        u2 = _cramer(a0, a1, r0, b0, b1, r1, e0, e1, r2) / d
        worst = 0.0
        for j in range(6):
            worst = max(worst, abs(b[j] + a[3 * j] * u0 + a[3 * j + 1] * u1 + a[3 * j + 2] * u2))
        if worst < best:
            best = worst
            l0 = u0
            l1 = u1
            l2 = u2
    for j in range(6):
        tau[j] += tmax[j] * (a[3 * j] * l0 + a[3 * j + 1] * l1 + a[3 * j + 2] * l2)
    return best
