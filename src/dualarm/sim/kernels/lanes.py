"""The lane kernel: a batch of closed-loop rollouts advanced LANES at a time, lanes innermost.

The same closed loop, sample grid, sub-steps, break splitting, checks and records as
:func:`~dualarm.sim.kernels.rollout.rollout_one`, in the same arithmetic order, so each rollout's
results are bit for bit the scalar kernel's; only the arithmetic of kinematics, controller and
plant runs on all lanes of a block at once (structure of arrays, :mod:`~.lanes_rows`), which LLVM
vectorises. A lane whose rollout ends (its end time, a failure, the first violation) takes the
next rollout of its block's queue at the next sample, so mixed durations leave few lanes idle;
idle or failed lanes compute on and are ignored. Threads run blocks (one queue each).

Per rollout: the plant's dynamics and friction, the initial state, the reference, the end time
and the sub-steps; shared by the batch: geometry, the controller's model and gains, limits, dt,
control period, saturation, noise (its rows), recording and the early stop (``opts`` of the
first rollout). Twin: the scalar kernel (tests), and through it :mod:`dualarm.sim.scipy_twin`.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.lanes_dyn import controller_lanes
from dualarm.sim.kernels.lanes_eval import (
    apply_torque_lanes,
    command_at_estimate,
    copy_rows,
    diverged_lanes,
    kinematics_at_in,
    lane_angles,
    lane_measure,
    references,
    take_command,
)
from dualarm.sim.kernels.lanes_plant import plant_lanes, wrench_lanes
from dualarm.sim.kernels.lanes_rows import (
    DC,
    DET,
    DP,
    FR,
    IN_Z,
    KST,
    LANES,
    NROWS,
    TAU,
    TAU_APP,
    F,
    V,
    Z,
)
from dualarm.sim.kernels.lanes_rows import QD as QD_ROW
from dualarm.sim.kernels.lanes_state import (
    ALIVE,
    IB,
    KST_TRUE,
    LAST,
    N_DONE,
    N_FULL,
    N_STEPS,
    NLF,
    NLI,
    NOISE0,
    NQ,
    NSUB,
    PART,
    PIECE,
    PIECES,
    Q_MEAS,
    Q_PREV,
    QD_MEAS,
    ROLL,
    SIDE_EVAL,
    STATUS,
    T0,
    T_END,
    T_EVAL,
    K,
    Q,
    T,
)
from dualarm.sim.kernels.lanes_step import integrate
from dualarm.sim.kernels.layout import (
    DYN_SIZE,
    INFO_SAMPLES,
    INFO_STATUS,
    OPT_DT,
    OPT_EVERY,
    OPT_NOISE_ROW,
    OPT_NOISY,
    OPT_RECORD,
    OPT_SATURATE,
    OPT_SING_TOL,
    OPT_STOP_FIRST,
    OPT_SUBSTEPS,
    OPT_T_END,
    SINGULAR,
    VIOLATION,
)
from dualarm.sim.kernels.samples import (
    record_sample,
    reset_margins,
    step_count,
    track_margins,
)

L = LANES


@njit(cache=CACHE, error_model="numpy")
def start_lane(R, LF, LI, QQ, n, b, dt, opts, breaks, n_pieces, dyn_p, fric, z0, zd0, q_ref,
               marg, marg_idx, marg_val):  # fmt: skip
    """Lane n takes rollout b: its state, plant, grid and margins from the start."""
    LI[ROLL, n] = b
    t0 = breaks[b, 0]
    t_end = opts[b, OPT_T_END]
    n_full, last, n_steps = step_count(t0, t_end, dt)
    LF[T, n] = t0
    LF[T0, n] = t0
    LF[T_END, n] = t_end
    LF[LAST, n] = last
    LI[K, n] = 0
    LI[N_FULL, n] = n_full
    LI[N_STEPS, n] = n_steps
    LI[NSUB, n] = max(1, int(opts[b, OPT_SUBSTEPS]))
    LI[NOISE0, n] = int(opts[b, OPT_NOISE_ROW])
    LI[STATUS, n] = 0
    LI[N_DONE, n] = 0
    LI[IB, n] = 0
    LI[PIECES, n] = n_pieces[b]
    LI[PIECE, n] = -1
    for a in range(3):
        R[(Z + a) * L + n] = z0[b, a]
        R[(Z + 3 + a) * L + n] = zd0[b, a]
    for x in range(DYN_SIZE):
        R[(DP + x) * L + n] = dyn_p[b, x]
    for j in range(6):
        R[(FR + j) * L + n] = fric[b, j]
        R[(TAU + j) * L + n] = 0.0
        QQ[Q, n, j] = q_ref[j]
        QQ[Q_PREV, n, j] = q_ref[j]
    R[V * L + n] = 0.0
    reset_margins(marg[b], marg_idx[b], marg_val[b])


@njit(cache=CACHE, error_model="numpy")
def sample_lanes(R, LF, LI, QQ, geo, gains, lim, tol, saturate, every, noisy, record, breaks,
                 coefs, n_pieces, noise, zh, zdh):  # fmt: skip
    """The evaluation at each ALIVE lane's sample K: divergence, kinematics and joint angles, the
    controller's new command where it samples, τ_applied and the plant's z̈ (ZDD)."""
    diverged_lanes(R, LI)
    copy_rows(R, IN_Z, Z, 6)
    kinematics_at_in(R, geo, tol)
    any_new = False
    for n in range(L):
        LI[PART, n] = 0
        if LI[ALIVE, n]:
            code = int(R[KST * L + n])
            if code != 0:
                LI[STATUS, n] = code
                LI[ALIVE, n] = 0
                continue
            lane_angles(R, n, QQ[Q_PREV, n], QQ[Q, n])
            for j in range(6):
                QQ[Q_PREV, n, j] = QQ[Q, n, j]
            if every == 0 or LI[K, n] % every == 0:
                LI[PART, n] = 1
                LF[T_EVAL, n] = LF[T, n]
                LI[SIDE_EVAL, n] = 0
                any_new = True
    if any_new:
        references(R, LF, LI, breaks, coefs, n_pieces)
        if noisy:
            for n in range(L):
                LI[KST_TRUE, n] = 0  # the true kinematics succeeded on ALIVE lanes
                if LI[PART, n]:
                    row = LI[NOISE0, n] + (LI[K, n] // every if every > 0 else LI[K, n])
                    lane_measure(R, n, QQ[Q, n], noise, row, QQ[Q_MEAS, n], QQ[QD_MEAS, n])
            command_at_estimate(R, LI, QQ, geo, gains, tol, record, zh, zdh)
            for n in range(L):
                if LI[PART, n] and LI[KST_TRUE, n] != 0:
                    LI[STATUS, n] = LI[KST_TRUE, n]
                    LI[ALIVE, n] = 0
                    LI[PART, n] = 0
        else:
            controller_lanes(R, gains, record)
        take_command(R, LI, record)
    apply_torque_lanes(R, lim, saturate)
    plant_lanes(R)
    for n in range(L):
        if LI[ALIVE, n] and not (R[DET * L + n] > 0.0):
            LI[STATUS, n] = SINGULAR
            LI[ALIVE, n] = 0


@njit(cache=CACHE, error_model="numpy")
def sample_outputs(R, LI, QQ, tmp, lim, record, stop_first, rec_z, rec_zd, rec_q, rec_qd, rec_tau,
                   rec_tapp, rec_F, rec_V, marg, marg_idx, marg_val):  # fmt: skip
    """Margins of eq. 19 and the record of each ALIVE lane's sample; a lane stops at its end or,
    with ``stop_first``, at its first violation."""
    if record:
        wrench_lanes(R)
    nb = marg.shape[0]
    for n in range(L):
        if not LI[ALIVE, n]:
            continue
        b = LI[ROLL, n]
        k = LI[K, n]
        for j in range(6):
            tmp[0, j] = R[(QD_ROW + j) * L + n]
            tmp[1, j] = R[(TAU + j) * L + n]
        violated = track_margins(k, QQ[Q, n], tmp[0], tmp[1], lim, marg[b], marg_idx[b],
                                 marg_val[b])  # fmt: skip
        if record:
            for j in range(6):
                tmp[2, j] = R[(TAU_APP + j) * L + n]
                tmp[3, j] = R[(F + j) * L + n]
            for a in range(3):
                tmp[4, a] = R[(Z + a) * L + n]
                tmp[5, a] = R[(Z + 3 + a) * L + n]
            rb = b if rec_z.shape[0] == nb else 0
            record_sample(k, tmp[4], tmp[5], QQ[Q, n], tmp[0], tmp[1], tmp[2], tmp[3],
                          R[V * L + n], rec_z[rb], rec_zd[rb], rec_q[rb], rec_qd[rb], rec_tau[rb],
                          rec_tapp[rb], rec_F[rb], rec_V[rb])  # fmt: skip
        LI[N_DONE, n] = k + 1
        if violated and stop_first:
            LI[STATUS, n] = VIOLATION
            LI[ALIVE, n] = 0
        elif k == LI[N_STEPS, n]:
            LI[ALIVE, n] = 0


@njit(cache=CACHE, error_model="numpy")
def run_block(queue, geo, dyn_c, dyn_p, fric, gains, lim, opts, n_pieces, breaks, coefs, z0, zd0,
              q_ref, noise, rec_z, rec_zd, rec_q, rec_qd, rec_tau, rec_tapp, rec_F, rec_V, marg,
              marg_idx, marg_val, info):  # fmt: skip
    """The time loop of one block over its queue of rollouts: each pass evaluates every busy
    lane's sample, records it and integrates to the next; lanes that end are written out and
    take the next rollout. Longer than the helpers on purpose: it owns the block's work arrays
    and sequences the phases (each a helper over all lanes)."""
    if queue.shape[0] == 0:
        return
    o = opts[queue[0]]
    dt = o[OPT_DT]
    every = int(o[OPT_EVERY])
    saturate = o[OPT_SATURATE] != 0.0
    stop_first = o[OPT_STOP_FIRST] != 0.0
    noisy = o[OPT_NOISY] != 0.0
    record = o[OPT_RECORD] != 0.0
    tol = o[OPT_SING_TOL]
    R = np.zeros(NROWS * L)
    LF = np.zeros((NLF, L))
    LI = np.zeros((NLI, L), dtype=np.int64)
    QQ = np.zeros((NQ, L, 6))
    tmp = np.zeros((8, 6))
    zh = np.empty(3)
    zdh = np.empty(3)
    for x in range(DYN_SIZE):
        for n in range(L):
            R[(DC + x) * L + n] = dyn_c[x]
    for n in range(L):
        LI[ROLL, n] = -1
    nxt = 0
    while True:
        busy = False
        for n in range(L):
            if LI[ROLL, n] < 0 and nxt < queue.shape[0]:
                start_lane(R, LF, LI, QQ, n, queue[nxt], dt, opts, breaks, n_pieces, dyn_p, fric,
                           z0, zd0, q_ref, marg, marg_idx, marg_val)  # fmt: skip
                nxt += 1
            LI[ALIVE, n] = 1 if LI[ROLL, n] >= 0 else 0
            busy = busy or LI[ALIVE, n] == 1
        if not busy:
            break
        sample_lanes(R, LF, LI, QQ, geo, gains, lim, tol, saturate, every, noisy, record, breaks,
                     coefs, n_pieces, noise, zh, zdh)  # fmt: skip
        sample_outputs(R, LI, QQ, tmp, lim, record, stop_first, rec_z, rec_zd, rec_q, rec_qd,
                       rec_tau, rec_tapp, rec_F, rec_V, marg, marg_idx, marg_val)  # fmt: skip
        integrate(R, LF, LI, QQ, tmp, geo, gains, lim, tol, saturate, dt, every, noisy, breaks,
                  coefs, n_pieces, noise, zh, zdh)  # fmt: skip
        for n in range(L):
            b = LI[ROLL, n]
            if b >= 0 and not LI[ALIVE, n]:
                info[b, INFO_STATUS] = LI[STATUS, n]
                info[b, INFO_SAMPLES] = LI[N_DONE, n]
                LI[ROLL, n] = -1


@njit(cache=CACHE, parallel=True, error_model="numpy")
def rollout_lanes(order, n_blocks, geo, dyn_c, dyn_p, fric, gains, lim, opts, n_pieces, breaks,
                  coefs, z0, zd0, q_ref, noise, rec_z, rec_zd, rec_q, rec_qd, rec_tau, rec_tapp,
                  rec_F, rec_V, marg, marg_idx, marg_val, info):  # fmt: skip
    """A batch of B rollouts in ``n_blocks`` blocks of LANES lanes, in parallel over the blocks;
    block w runs the rollouts order[w::n_blocks] in that order.

    As :func:`~dualarm.sim.kernels.rollout.rollout_batch`, with the plant per rollout: dyn_p
    (B, DYN_SIZE), fric (B, 6), z0, zd0 (B, 3). Record arrays may have length 1 along the batch
    axis when recording is off; references are padded (``n_pieces``), at most KMAX coefficients.
    """
    for w in prange(n_blocks):
        run_block(order[w::n_blocks], geo, dyn_c, dyn_p, fric, gains, lim, opts, n_pieces, breaks,
                  coefs, z0, zd0, q_ref, noise, rec_z, rec_zd, rec_q, rec_qd, rec_tau, rec_tapp,
                  rec_F, rec_V, marg, marg_idx, marg_val, info)  # fmt: skip
