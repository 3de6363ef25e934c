"""The reference z_d(t), ż_d(t), z̈_d(t) (eq. 5, 7): a piecewise polynomial looked up by bisection.

``breaks`` (P+1,) [s] and ``coefs`` (P, 3, K) are :class:`~dualarm.trajectory.Trajectory`'s
arrays (coefficients in increasing powers of the time since the piece's start); outside
[breaks[0], breaks[P]] the reference rests at its end pose.
"""

from __future__ import annotations

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE


@njit(cache=CACHE)
def ref_eval(breaks, coefs, t, zr, zrd, zrdd):
    """Reference z_d, ż_d, z̈_d at time t (piecewise polynomial, held at rest outside)."""
    P = coefs.shape[0]
    K = coefs.shape[2]
    t0 = breaks[0]
    tf = breaks[P]
    inside = t >= t0 and t <= tf
    tc = min(max(t, t0), tf)
    # the piece holding tc: bisection on the breaks (references may have many pieces)
    k = 0
    hi = P - 1
    while k < hi:
        mid = (k + hi + 1) // 2
        if tc >= breaks[mid]:
            k = mid
        else:
            hi = mid - 1
    tau = tc - breaks[k]
    for a in range(3):
        v = 0.0
        d1 = 0.0
        d2 = 0.0
        for j in range(K - 1, -1, -1):
            d2 = d2 * tau + 2.0 * d1
            d1 = d1 * tau + v
            v = v * tau + coefs[k, a, j]
        zr[a] = v
        if inside:
            zrd[a] = d1
            zrdd[a] = d2
        else:
            zrd[a] = 0.0
            zrdd[a] = 0.0
