"""The reference z_d(t), ż_d(t), z̈_d(t) (eq. 5, 7): a piecewise polynomial looked up by bisection.

``breaks`` (P+1,) [s] and ``coefs`` (P, 3, K) are :class:`~dualarm.trajectory.Trajectory`'s
arrays (coefficients in increasing powers of the time since the piece's start); outside
[breaks[0], breaks[P]] the reference rests at its end pose. At a break the derivatives may jump:
``side`` picks the value there, 0 as :meth:`~dualarm.trajectory.Trajectory.evaluate` (the piece
starting at the break, the last piece at the end), -1 the left limit, +1 the right limit (at rest
after the end). The closed loop integrates up to a break with the left limit and on from it with
the right one. The pieces (window, bisection, Horner step) are the lane kernel's too. Units: m,
rad, s.
"""

from __future__ import annotations

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE


@njit(cache=CACHE, error_model="numpy", inline="always")
def ref_window(t0, tf, t, side):
    """(inside, tc): whether time t [s] lies in [t0, tf] (its ends by ``side``: -1 excludes t0,
    +1 excludes tf), and t clamped to it."""
    inside = (t > t0 if side < 0 else t >= t0) and (t < tf if side > 0 else t <= tf)
    return inside, min(max(t, t0), tf)


@njit(cache=CACHE, error_model="numpy", inline="always")
def find_piece(breaks, P, tc, side):
    """The piece k of breaks (P+1,) holding tc (bisection; at a break the later piece unless
    ``side`` < 0)."""
    k = 0
    hi = P - 1
    while k < hi:
        mid = (k + hi + 1) // 2
        if tc > breaks[mid] or (side >= 0 and tc == breaks[mid]):
            k = mid
        else:
            hi = mid - 1
    return k


@njit(cache=CACHE, error_model="numpy", inline="always")
def horner(v, d1, d2, tau, c):
    """One Horner step of a polynomial and its first two derivatives at tau, coefficient c
    next (from the highest power down, starting from zeros): (v, d1, d2)."""
    return v * tau + c, d1 * tau + v, d2 * tau + 2.0 * d1


@njit(cache=CACHE, error_model="numpy")
def ref_eval(breaks, coefs, t, zr, zrd, zrdd, side=0):
    """Reference z_d, ż_d, z̈_d at time t (piecewise polynomial, held at rest outside); ``side``
    at a break: 0 as ``Trajectory.evaluate``, -1 the left limit, +1 the right limit."""
    P = coefs.shape[0]
    K = coefs.shape[2]
    inside, tc = ref_window(breaks[0], breaks[P], t, side)
    k = find_piece(breaks, P, tc, side)  # bisection: references may have many pieces
    tau = tc - breaks[k]
    for a in range(3):
        v = d1 = d2 = 0.0
        for j in range(K - 1, -1, -1):
            v, d1, d2 = horner(v, d1, d2, tau, coefs[k, a, j])
        zr[a] = v
        zrd[a] = d1 if inside else 0.0
        zrdd[a] = d2 if inside else 0.0
