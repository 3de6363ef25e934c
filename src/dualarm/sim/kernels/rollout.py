"""The closed loop in time: the controller (eq. 5-12) driving the plant, integrated by fixed-step
RK4 and checked against the limits of eq. 19 at every sample; one rollout or a batch in parallel.

Array layouts: :mod:`dualarm.sim.kernels.layout`. Twin: :mod:`dualarm.sim.scipy_twin`.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.controller import WORK as CONTROLLER_WORK
from dualarm.sim.kernels.controller import controller
from dualarm.sim.kernels.kinematics import angles, kinematics, kinematics_buffers
from dualarm.sim.kernels.layout import (
    DIVERGED,
    INFO_SAMPLES,
    INFO_STATUS,
    OPT_DT,
    OPT_EVERY,
    OPT_FINT_N,
    OPT_GRASP,
    OPT_NOISE_ROW,
    OPT_NOISY,
    OPT_RECORD,
    OPT_REDISTRIBUTE,
    OPT_SATURATE,
    OPT_SING_TOL,
    OPT_STOP_FIRST,
    OPT_SUBSTEPS,
    OPT_T_END,
    SINGULAR,
    VIOLATION,
)
from dualarm.sim.kernels.plant import WORK as PLANT_WORK
from dualarm.sim.kernels.plant import contact_wrench, estimate, plant_accel
from dualarm.sim.kernels.redistribute import WORK_R, redistribute
from dualarm.sim.kernels.samples import (
    apply_torque,
    diverged,
    fint_eval,
    measure,
    next_break,
    record_sample,
    reset_margins,
    rk4,
    same_reference,
    step_count,
    track_grasp,
    track_margins,
)
from dualarm.sim.kernels.zref import ref_eval


@njit(cache=CACHE, error_model="numpy")
def rollout_one(
    geo,
    dyn_c,
    dyn_p,
    fric,
    gains,
    lim,
    opts,
    breaks,
    coefs,
    fint,
    z0,
    zd0,
    q_ref,
    noise,
    rec_z,
    rec_zd,
    rec_q,
    rec_qd,
    rec_tau,
    rec_tapp,
    rec_F,
    rec_V,
    marg,
    marg_idx,
    marg_val,
    info,
):
    """Simulate one closed-loop rollout from t = breaks[0] to opts[OPT_T_END].

    Records sample k at t0 + k dt (the last sample at t_end) when opts[OPT_RECORD] is set; always
    tracks, per constraint kind (angle, velocity, torque; grasp when opts[OPT_GRASP]) and joint,
    the smallest margin, its sample index and the value there. info = (status, number of samples
    evaluated). ``fint`` (M, 6): the planned internal wrench table (layout.py), used when
    opts[OPT_FINT_N] > 0.

    This is the kernel's time loop, longer than the other functions on purpose: it owns the work
    arrays, and a helper needing all of them costs time. The controller call (estimate, second
    kinematics, eq. 5-12) is written out at the sample point and at the RK4 stages: numba cannot
    inline a call of more than 30 arguments (CPython passes them as a tuple) and a shared
    ``inline="always"`` helper taking the work arrays as tuples made a 2-s rollout 1.78x slower
    (paired runs on ``paper``).
    """
    dt = opts[OPT_DT]
    every = int(opts[OPT_EVERY])
    saturate = opts[OPT_SATURATE] != 0.0
    stop_first = opts[OPT_STOP_FIRST] != 0.0
    noisy = opts[OPT_NOISY] != 0.0
    row0 = int(opts[OPT_NOISE_ROW])
    record = opts[OPT_RECORD] != 0.0
    tol = opts[OPT_SING_TOL]
    with_F = opts[OPT_FINT_N] > 0.0
    grasp = opts[OPT_GRASP] != 0.0
    redis = opts[OPT_REDISTRIBUTE] != 0.0
    wr = np.empty(WORK_R)
    fo = np.zeros(6)
    t0 = breaks[0]
    t_end = opts[OPT_T_END]
    n_full, last, n_steps = step_count(t0, t_end, dt)
    nsub = max(1, int(opts[OPT_SUBSTEPS]))
    continuous = every == 0
    eps = 1e-9 * dt  # a break this close to a step's end is at its end
    ib = 0  # breaks[:ib] are behind the current step

    cs, cd, sd, J, Ji, A, B, qd, phid, r = kinematics_buffers()
    # the controller's own kinematics when it sees a noisy estimate
    cs2, cd2, sd2, J2, Ji2, A2, B2, qd2, phid2, r2 = kinematics_buffers()
    w = np.empty(PLANT_WORK)
    wc = np.empty(CONTROLLER_WORK)
    zr = np.empty(3)
    zrd = np.empty(3)
    zrdd = np.empty(3)
    zr2 = np.empty(3)
    zrd2 = np.empty(3)
    zrdd2 = np.empty(3)
    z = z0.copy()
    zd = zd0.copy()
    zs = np.empty(3)
    zds = np.empty(3)
    zh = np.empty(3)
    zdh = np.empty(3)
    kz = np.empty((4, 3))
    kzd = np.empty((4, 3))
    zdd = np.empty(3)
    q = q_ref.copy()
    q_prev = q_ref.copy()
    qm = np.empty(6)
    qs = np.empty(6)
    qdm = np.empty(6)
    tau = np.zeros(6)
    tau_app = np.empty(6)
    F = np.empty(6)
    V = 0.0
    reset_margins(marg, marg_idx, marg_val)
    status = 0
    n_done = 0
    t = t0
    for k in range(n_steps + 1):
        # ---- evaluate the sample point
        if diverged(z, zd):
            status = DIVERGED
            break
        status = kinematics(z, zd, geo, tol, cs, cd, sd, J, Ji, A, B, qd, phid, r)
        if status != 0:
            break
        angles(cs, q_prev, q)
        for j in range(6):
            q_prev[j] = q[j]
        if every == 0 or k % every == 0:
            ref_eval(breaks, coefs, t, zr, zrd, zrdd)
            if with_F:
                fint_eval(fint, opts, t, fo)
            if noisy:
                measure(q, qd, noise, row0 + (k // every if every > 0 else k), qm, qdm)
                estimate(qm, qdm, geo, zh, zdh)
                status = kinematics(
                    zh, zdh, geo, tol, cs2, cd2, sd2, J2, Ji2, A2, B2, qd2, phid2, r2
                )
                if status != 0:
                    break
                V = controller(
                    zh, zdh, zr, zrd, zrdd, dyn_c, gains, cs2, cd2, sd2, J2, A2, B2, phid2, r2,
                    tau, wc, record, fo, with_F,
                )  # fmt: skip
                redistribute(tau, J2, r2, lim, wr, redis)
            else:
                V = controller(
                    z, zd, zr, zrd, zrdd, dyn_c, gains, cs, cd, sd, J, A, B, phid, r, tau, wc,
                    record, fo, with_F,
                )  # fmt: skip
                redistribute(tau, J, r, lim, wr, redis)
        apply_torque(tau, lim, saturate, tau_app)
        det = plant_accel(zd, tau_app, dyn_p, fric, cs, cd, sd, A, B, qd, phid, zdd, w)
        if not (det > 0.0):
            status = SINGULAR
            break
        # ---- constraints (eq. 19) and recording
        violated = track_margins(k, q, qd, tau, lim, marg, marg_idx, marg_val)
        if record or grasp:
            contact_wrench(tau_app, zd, zdd, dyn_p, fric, cs, cd, sd, Ji, A, B, qd, phid, F, w)
        if grasp and track_grasp(k, F, cs, opts, marg, marg_idx, marg_val):
            violated = True
        if record:
            record_sample(k, z, zd, q, qd, tau, tau_app, F, V, rec_z, rec_zd, rec_q, rec_qd,
                          rec_tau, rec_tapp, rec_F, rec_V)  # fmt: skip
        n_done = k + 1
        if violated and stop_first:
            status = VIOLATION
            break
        if k == n_steps:
            break
        # ---- to the next sample: nsub RK4 steps of H / nsub, split at the reference's breaks
        # (continuous control: z̈_d may jump there) so that each step sees a smooth z_d
        H = dt if k < n_full else last
        hs = H / nsub
        ta = t
        h = hs
        j = 0
        side0 = 0  # the reference's side at the step's start (stage 0)
        t_st0 = t
        have_k1 = True  # stage 0 is the sample's own evaluation (zdd)
        if continuous:
            ib = next_break(breaks, ib, ta, eps)
            if ib > 0 and breaks[ib - 1] >= ta - eps:
                # a break at the sample: go on with the right limit where it differs
                ref_eval(breaks, coefs, max(ta, breaks[ib - 1]), zr2, zrd2, zrdd2, 1)
                if not same_reference(zr, zrd, zrdd, zr2, zrd2, zrdd2):
                    have_k1 = False
                    side0 = 1
                    t_st0 = max(ta, breaks[ib - 1])
        while True:
            te = ta + h
            t_last = te  # time and side of the last stage
            side_last = 0
            split = False
            if continuous:
                ib = next_break(breaks, ib, ta, eps)
                if ib < breaks.shape[0]:
                    b = breaks[ib]
                    if b < te - eps:
                        split = True
                        h = b - ta
                        t_last = b
                        side_last = -1
                    elif b <= te + eps:
                        t_last = min(te, b)
                        side_last = -1
            if have_k1:
                for a in range(3):
                    kz[0, a] = zd[a]
                    kzd[0, a] = zdd[a]
            for st in range(1 if have_k1 else 0, 4):
                c = 0.0 if st == 0 else (0.5 * h if st < 3 else h)
                for a in range(3):
                    zs[a] = z[a] + c * kz[st - 1, a] if st > 0 else z[a]
                    zds[a] = zd[a] + c * kzd[st - 1, a] if st > 0 else zd[a]
                status = kinematics(zs, zds, geo, tol, cs, cd, sd, J, Ji, A, B, qd, phid, r)
                if status != 0:
                    break
                if continuous:
                    if st == 0:
                        ref_eval(breaks, coefs, t_st0, zr, zrd, zrdd, side0)
                        if with_F:
                            fint_eval(fint, opts, t_st0, fo)
                    elif st == 3:
                        ref_eval(breaks, coefs, t_last, zr, zrd, zrdd, side_last)
                        if with_F:
                            fint_eval(fint, opts, t_last, fo)
                    else:
                        ref_eval(breaks, coefs, ta + c, zr, zrd, zrdd)
                        if with_F:
                            fint_eval(fint, opts, ta + c, fo)
                    if noisy:
                        # noise held over the sample period; the controller sees the estimate
                        # of the stage
                        angles(cs, q_prev, qs)
                        measure(qs, qd, noise, row0 + k, qm, qdm)
                        estimate(qm, qdm, geo, zh, zdh)
                        status = kinematics(
                            zh, zdh, geo, tol, cs2, cd2, sd2, J2, Ji2, A2, B2, qd2, phid2, r2
                        )
                        if status != 0:
                            break
                        controller(
                            zh, zdh, zr, zrd, zrdd, dyn_c, gains, cs2, cd2, sd2, J2, A2, B2,
                            phid2, r2, tau, wc, False, fo, with_F,
                        )  # fmt: skip
                        redistribute(tau, J2, r2, lim, wr, redis)
                    else:
                        controller(
                            zs, zds, zr, zrd, zrdd, dyn_c, gains, cs, cd, sd, J, A, B, phid, r,
                            tau, wc, False, fo, with_F,
                        )  # fmt: skip
                        redistribute(tau, J, r, lim, wr, redis)
                    apply_torque(tau, lim, saturate, tau_app)
                det = plant_accel(zds, tau_app, dyn_p, fric, cs, cd, sd, A, B, qd, phid, zdd, w)
                if not (det > 0.0):
                    status = SINGULAR
                    break
                for a in range(3):
                    kz[st, a] = zds[a]
                    kzd[st, a] = zdd[a]
            if status != 0:
                break
            for a in range(3):
                z[a] = rk4(z[a], h, kz[0, a], kz[1, a], kz[2, a], kz[3, a])
                zd[a] = rk4(zd[a], h, kzd[0, a], kzd[1, a], kzd[2, a], kzd[3, a])
            have_k1 = False
            if split:  # on from the break, with the right limit
                ta = t_last
                h = te - t_last
                t_st0 = t_last
                side0 = 1
                continue
            j += 1
            if j == nsub:
                break
            ta = t + j * hs
            h = hs
            t_st0 = ta
            side0 = 0
            if continuous:
                ib = next_break(breaks, ib, ta, eps)
                if ib > 0 and breaks[ib - 1] >= ta - eps:
                    t_st0 = max(ta, breaks[ib - 1])
                    side0 = 1
        if status != 0:
            break
        t = t0 + (k + 1) * dt if k + 1 <= n_full else t_end
    info[INFO_STATUS] = status
    info[INFO_SAMPLES] = n_done


@njit(cache=CACHE, error_model="numpy", parallel=True)
def rollout_batch(
    geo,
    dyn_c,
    dyn_p,
    fric,
    gains,
    lim,
    opts,
    n_pieces,
    breaks,
    coefs,
    fint,
    z0,
    zd0,
    q_ref,
    noise,
    rec_z,
    rec_zd,
    rec_q,
    rec_qd,
    rec_tau,
    rec_tapp,
    rec_F,
    rec_V,
    marg,
    marg_idx,
    marg_val,
    info,
):
    """:func:`rollout_one` for each of a batch of references, in parallel over the batch.

    Per-trajectory arrays carry a leading batch axis: the plant's dynamics ``dyn_p``
    (B, DYN_SIZE) and friction ``fric`` (B, 6), the initial state, ``opts`` (B, OPTS_SIZE);
    references are padded to the longest, ``n_pieces`` (B,) says how many pieces each has; so are
    the internal wrench tables ``fint`` (B, M, 6) (opts[b, OPT_FINT_N] rows each). Record
    arrays may have length 1 along the batch axis when recording is off.
    """
    nb = z0.shape[0]
    rb = rec_z.shape[0]
    for b in prange(nb):
        rbi = np.int64(b) if rb == nb else np.int64(0)
        P = n_pieces[b]
        rollout_one(
            geo,
            dyn_c,
            dyn_p[b],
            fric[b],
            gains,
            lim,
            opts[b],
            breaks[b, : P + 1],
            coefs[b, :P],
            fint[b],
            z0[b],
            zd0[b],
            q_ref,
            noise,
            rec_z[rbi],
            rec_zd[rbi],
            rec_q[rbi],
            rec_qd[rbi],
            rec_tau[rbi],
            rec_tapp[rbi],
            rec_F[rbi],
            rec_V[rbi],
            marg[b],
            marg_idx[b],
            marg_val[b],
            info[b],
        )
