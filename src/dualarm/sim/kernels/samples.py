"""The per-sample pieces of the rollout loop (:mod:`~dualarm.sim.kernels.rollout`): the sample
grid, the divergence check, the applied torque, the margins of eq. 19, the record of a sample, the
noisy measurement and the reference's breaks. Layouts: :mod:`~dualarm.sim.kernels.layout`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.layout import (
    DIVERGENCE_SPEED,
    LIM_Q_MAX,
    LIM_Q_MIN,
    LIM_QD_MAX,
    LIM_TAU_MAX,
    MARGIN_ANGLE,
    MARGIN_GRASP,
    MARGIN_TORQUE,
    MARGIN_VELOCITY,
    NOISE_Q,
    NOISE_QD,
    OPT_FINT_DT,
    OPT_FINT_N,
    OPT_FINT_T0,
    OPT_FN_MAX,
    OPT_FN_MIN,
    OPT_M_MAX,
    OPT_MU,
    OPT_W_SCALE,
)


@njit(cache=CACHE, error_model="numpy")
def step_count(t0, t_end, dt):
    """(full steps of dt, the shorter last step [s], number of steps) from t0 to t_end."""
    span = t_end - t0
    n_full = int(math.floor(span / dt + 1e-9))
    last = span - n_full * dt
    n_steps = n_full + (1 if last > 1e-12 * max(1.0, span) else 0)
    return n_full, last, n_steps


@njit(cache=CACHE, error_model="numpy")
def reset_margins(marg, marg_idx, marg_val):
    """Margins (rows, 6) to +inf, their sample index to -1 and value to 0."""
    for a in range(marg.shape[0]):
        for j in range(6):
            marg[a, j] = np.inf
            marg_idx[a, j] = -1
            marg_val[a, j] = 0.0


@njit(cache=CACHE, error_model="numpy", inline="always")
def off_bounds(z, zd):
    """A state component z non-finite, or its rate beyond any robot's (DIVERGENCE_SPEED)."""
    return not (math.isfinite(z) and abs(zd) < DIVERGENCE_SPEED)


@njit(cache=CACHE, error_model="numpy", inline="always")
def diverged(z, zd):
    """Non-finite state, or an object speed no robot reaches: the integration diverged."""
    bad = False
    for a in range(3):
        bad = bad or off_bounds(z[a], zd[a])
    return bad


@njit(cache=CACHE, error_model="numpy", inline="always")
def clip_torque(tau, tmax, saturate):
    """τ_applied of one joint: the command τ, clipped at ±τ_max when the actuators saturate."""
    return min(max(tau, -tmax), tmax) if saturate else tau


@njit(cache=CACHE, error_model="numpy", inline="always")
def apply_torque(tau, lim, saturate, tau_app):
    """τ_applied: the command, clipped at ±τ_max when the actuators saturate."""
    for j in range(6):
        tau_app[j] = clip_torque(tau[j], lim[LIM_TAU_MAX, j], saturate)


@njit(cache=CACHE, error_model="numpy", inline="always")
def rk4(x, h, k0, k1, k2, k3):
    """x after one RK4 step of length h [s] with the four stage slopes."""
    return x + h / 6.0 * (k0 + 2.0 * k1 + 2.0 * k2 + k3)


@njit(cache=CACHE, error_model="numpy", inline="always")
def track_margins(k, q, qd, tau, lim, marg, marg_idx, marg_val):
    """Update the smallest margins of eq. 19 with sample k; True when a limit is broken."""
    violated = False
    for j in range(6):
        m0 = min(q[j] - lim[LIM_Q_MIN, j], lim[LIM_Q_MAX, j] - q[j])
        m1 = 1.0 - abs(qd[j]) / lim[LIM_QD_MAX, j]
        m2 = 1.0 - abs(tau[j]) / lim[LIM_TAU_MAX, j]
        if m0 < marg[MARGIN_ANGLE, j]:
            marg[MARGIN_ANGLE, j] = m0
            marg_idx[MARGIN_ANGLE, j] = k
            marg_val[MARGIN_ANGLE, j] = q[j]
        if m1 < marg[MARGIN_VELOCITY, j]:
            marg[MARGIN_VELOCITY, j] = m1
            marg_idx[MARGIN_VELOCITY, j] = k
            marg_val[MARGIN_VELOCITY, j] = qd[j]
        if m2 < marg[MARGIN_TORQUE, j]:
            marg[MARGIN_TORQUE, j] = m2
            marg_idx[MARGIN_TORQUE, j] = k
            marg_val[MARGIN_TORQUE, j] = tau[j]
        if m0 < 0.0 or m1 < 0.0 or m2 < 0.0:
            violated = True
    return violated


@njit(cache=CACHE, error_model="numpy")
def record_sample(k, z, zd, q, qd, tau, tau_app, F, V, rec_z, rec_zd, rec_q, rec_qd, rec_tau,
                  rec_tapp, rec_F, rec_V):  # fmt: skip
    """Row k of the recorded arrays."""
    for a in range(3):
        rec_z[k, a] = z[a]
        rec_zd[k, a] = zd[a]
    for j in range(6):
        rec_q[k, j] = q[j]
        rec_qd[k, j] = qd[j]
        rec_tau[k, j] = tau[j]
        rec_tapp[k, j] = tau_app[j]
        rec_F[k, j] = F[j]
    rec_V[k] = V


@njit(cache=CACHE, error_model="numpy", inline="always")
def measure(q, qd, noise, row, qm, qdm):
    """Measured joints: q + n_q, q̇ + n_q̇ with noise row ``row``."""
    for j in range(6):
        qm[j] = q[j] + noise[row, NOISE_Q + j]
        qdm[j] = qd[j] + noise[row, NOISE_QD + j]


@njit(cache=CACHE, error_model="numpy", inline="always")
def next_break(breaks, ib, ta, eps):
    """The first index >= ib of a break after ta + eps (breaks.shape[0] when none)."""
    n = breaks.shape[0]
    while ib < n and breaks[ib] <= ta + eps:
        ib += 1
    return ib


@njit(cache=CACHE, error_model="numpy", inline="always")
def same_reference(zr, zrd, zrdd, zr2, zrd2, zrdd2):
    """True when two reference evaluations agree to 1e-12 (relative, or absolute below 1): the
    two sides of a break where z_d, ż_d and z̈_d are continuous."""
    same = True
    for a in range(3):
        if (
            abs(zr[a] - zr2[a]) > 1e-12 * (1.0 + abs(zr[a]))
            or abs(zrd[a] - zrd2[a]) > 1e-12 * (1.0 + abs(zrd[a]))
            or abs(zrdd[a] - zrdd2[a]) > 1e-12 * (1.0 + abs(zrdd[a]))
        ):
            same = False
    return same


@njit(cache=CACHE, error_model="numpy", inline="always")
def fint_eval(fint, opts, t, fo):
    """fo (6,) = the planned internal wrench at time t [s] (object frame, DESIGN §13): the
    table ``fint`` interpolated linearly, held beyond its ends."""
    n = int(opts[OPT_FINT_N])
    x = (t - opts[OPT_FINT_T0]) / opts[OPT_FINT_DT]
    if x <= 0.0 or n == 1:
        for j in range(6):
            fo[j] = fint[0, j]
    elif x >= n - 1:
        for j in range(6):
            fo[j] = fint[n - 1, j]
    else:
        k = int(math.floor(x))
        if k > n - 2:
            k = n - 2
        a = x - k
        for j in range(6):
            fo[j] = (1.0 - a) * fint[k, j] + a * fint[k + 1, j]


@njit(cache=CACHE, error_model="numpy")
def track_grasp(k, F, cs, opts, marg, marg_idx, marg_val):
    """Update the grasp margins (row MARGIN_GRASP) with the plant's contact wrenches F (6,)
    (base frame) of sample k; True when a grasp limit is broken.

    In each arm's contact frame (normal n along the last link into the object, tangent n
    turned +90°): normal f in [f_min, f_max], |t| <= μ f, |m| <= m_max. The normal and friction
    margins are in units of the force scale (the object's weight), the moment's 1 - |m|/m_max.
    Values kept: f, |t| and m.
    """
    violated = False
    fmin, fmax = opts[OPT_FN_MIN], opts[OPT_FN_MAX]
    mu, mmax, w = opts[OPT_MU], opts[OPT_M_MAX], opts[OPT_W_SCALE]
    for i in range(2):
        nx, ny = cs[i, 2, 0], cs[i, 2, 1]
        f = F[3 * i] * nx + F[3 * i + 1] * ny
        tg = -F[3 * i] * ny + F[3 * i + 1] * nx
        m = F[3 * i + 2]
        g0 = min(f - fmin, fmax - f) / w
        g1 = (mu * f - abs(tg)) / w if math.isfinite(mu) else np.inf
        g2 = 1.0 - abs(m) / mmax if math.isfinite(mmax) else np.inf
        c = 3 * i
        if g0 < marg[MARGIN_GRASP, c]:
            marg[MARGIN_GRASP, c] = g0
            marg_idx[MARGIN_GRASP, c] = k
            marg_val[MARGIN_GRASP, c] = f
        if g1 < marg[MARGIN_GRASP, c + 1]:
            marg[MARGIN_GRASP, c + 1] = g1
            marg_idx[MARGIN_GRASP, c + 1] = k
            marg_val[MARGIN_GRASP, c + 1] = abs(tg)
        if g2 < marg[MARGIN_GRASP, c + 2]:
            marg[MARGIN_GRASP, c + 2] = g2
            marg_idx[MARGIN_GRASP, c + 2] = k
            marg_val[MARGIN_GRASP, c + 2] = m
        if g0 < 0.0 or g1 < 0.0 or g2 < 0.0:
            violated = True
    return violated
