"""One evaluation of the closed loop for a block of lanes: at a sample (with the controller's new
command where it samples) or at an RK4 stage. The scalar kernel's steps
(:func:`~dualarm.sim.kernels.rollout.rollout_one`) in its order; the arithmetic runs on all
lanes at once (:mod:`~.lanes_kin`, :mod:`~.lanes_dyn`), the bookkeeping one lane at a time.
"""

from __future__ import annotations

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.kinematics import joint_angle
from dualarm.sim.kernels.lanes_dyn import controller_lanes
from dualarm.sim.kernels.lanes_kin import kinematics_lanes, reference_lanes, trig_lanes
from dualarm.sim.kernels.lanes_plant import plant_lanes
from dualarm.sim.kernels.lanes_rows import (
    COEF,
    CS,
    DET,
    IN_Z,
    KMAX,
    KST,
    LANES,
    QD,
    RIN,
    RTAU,
    SAVE_Z,
    TAU,
    TAU_APP,
    TAU_NEW,
    V_NEW,
    V,
    Z,
)
from dualarm.sim.kernels.lanes_state import (
    ALIVE,
    KST_TRUE,
    NOISE0,
    PART,
    PIECE,
    Q_MEAS,
    Q_PREV,
    Q_STAGE,
    QD_MEAS,
    ROLL,
    SIDE_EVAL,
    STATUS,
    T_EVAL,
)
from dualarm.sim.kernels.lanes_state import K as SAMPLE
from dualarm.sim.kernels.layout import (
    DIVERGED,
    LIM_TAU_MAX,
    NOISE_Q,
    NOISE_QD,
    SINGULAR,
)
from dualarm.sim.kernels.plant import estimate
from dualarm.sim.kernels.samples import clip_torque, off_bounds
from dualarm.sim.kernels.zref import find_piece, ref_window

L = LANES


@njit(cache=CACHE, error_model="numpy")
def copy_rows(R, dst, src, count):
    """Rows dst .. dst + count - 1 = rows src .. (all lanes)."""
    for x in range(count):
        for n in range(L):
            R[(dst + x) * L + n] = R[(src + x) * L + n]


@njit(cache=CACHE, error_model="numpy", inline="always")
def lane_angles(R, n, q_prev, q):
    """kinematics.angles for lane n (CS rows), q and q_prev (6,)."""
    for i in range(2):
        phi = 0.0
        for j in range(3):
            k = 3 * i + j
            c, s = R[(CS + 6 * i + 2 * j) * L + n], R[(CS + 6 * i + 2 * j + 1) * L + n]
            q[k], phi = joint_angle(c, s, phi, q_prev[k])


@njit(cache=CACHE, error_model="numpy", inline="always")
def lane_measure(R, n, q, noise, row, qm, qdm):
    """rollout.measure for lane n: q + n_q and q̇ (QD rows) + n_q̇ of noise row ``row``."""
    for j in range(6):
        qm[j] = q[j] + noise[row, NOISE_Q + j]
        qdm[j] = R[(QD + j) * L + n] + noise[row, NOISE_QD + j]


@njit(cache=CACHE, error_model="numpy", inline="always")
def lane_estimate(R, n, qm, qdm, geo, zh, zdh):
    """IN rows of lane n = plant.estimate of the measured joints."""
    estimate(qm, qdm, geo, zh, zdh)
    for a in range(3):
        R[(IN_Z + a) * L + n] = zh[a]
        R[(IN_Z + 3 + a) * L + n] = zdh[a]


@njit(cache=CACHE, error_model="numpy", inline="always")
def prepare_reference(R, LI, n, breaks, coefs, b, P, t, side):
    """Lane n's piece of reference b (P pieces) at time t (zref.ref_eval's lookup and side): its
    coefficients into COEF (when the piece changed), the time into it RTAU and RIN. Inside the
    piece already held, the lookup is skipped (the bisection would find it again)."""
    K = coefs.shape[3]
    inside, tc = ref_window(breaks[b, 0], breaks[b, P], t, side)
    k = LI[PIECE, n]
    if not (k >= 0 and breaks[b, k] < tc and tc < breaks[b, k + 1]):
        k = find_piece(breaks[b], P, tc, side)
    R[RTAU * L + n] = tc - breaks[b, k]
    R[RIN * L + n] = 1.0 if inside else 0.0
    if LI[PIECE, n] != k:
        for a in range(3):
            for j in range(KMAX):
                R[(COEF + KMAX * a + j) * L + n] = coefs[b, k, a, j] if j < K else 0.0
        LI[PIECE, n] = k


@njit(cache=CACHE, error_model="numpy")
def references(R, LF, LI, breaks, coefs, n_pieces):
    """ZR, ZRD, ZRDD of the lanes with PART at (T_EVAL, SIDE_EVAL)."""
    for n in range(L):
        if LI[PART, n]:
            b = LI[ROLL, n]
            prepare_reference(R, LI, n, breaks, coefs, b, n_pieces[b], LF[T_EVAL, n],
                              LI[SIDE_EVAL, n])  # fmt: skip
    reference_lanes(R)


@njit(cache=CACHE, error_model="numpy")
def apply_torque_lanes(R, lim, saturate):
    """TAU_APP = TAU, clipped at ±τ_max when saturating (rollout.apply_torque)."""
    for j in range(6):
        tmax = lim[LIM_TAU_MAX, j]
        for n in range(L):
            R[(TAU_APP + j) * L + n] = clip_torque(R[(TAU + j) * L + n], tmax, saturate)


@njit(cache=CACHE, error_model="numpy")
def kinematics_at_in(R, geo, tol):
    """Kinematics of every lane at IN (with θ's cosine and sine)."""
    trig_lanes(R)
    kinematics_lanes(R, geo, tol)


@njit(cache=CACHE, error_model="numpy")
def command_at_estimate(R, LI, QQ, geo, gains, tol, with_V, zh, zdh):
    """The controller of the lanes with PART at the estimate from their measured joints (Q_MEAS,
    QD_MEAS filled): TAU_NEW (V_NEW). The estimate's kinematics status goes to KST_TRUE where the
    true one was fine; IN and the true kinematics are restored."""
    copy_rows(R, SAVE_Z, IN_Z, 6)
    for n in range(L):
        if LI[PART, n]:
            lane_estimate(R, n, QQ[Q_MEAS, n], QQ[QD_MEAS, n], geo, zh, zdh)
    kinematics_at_in(R, geo, tol)
    for n in range(L):
        if LI[PART, n] and LI[KST_TRUE, n] == 0:
            LI[KST_TRUE, n] = int(R[KST * L + n])
    controller_lanes(R, gains, with_V)
    copy_rows(R, IN_Z, SAVE_Z, 6)
    kinematics_at_in(R, geo, tol)


@njit(cache=CACHE, error_model="numpy")
def take_command(R, LI, with_V):
    """TAU = TAU_NEW (V = V_NEW, or 0 without V) for the lanes with PART."""
    for n in range(L):
        if LI[PART, n]:
            for j in range(6):
                R[(TAU + j) * L + n] = R[(TAU_NEW + j) * L + n]
            R[V * L + n] = R[V_NEW * L + n] if with_V else 0.0


@njit(cache=CACHE, error_model="numpy")
def stage(R, LF, LI, QQ, geo, gains, lim, tol, saturate, continuous, noisy, breaks, coefs,
          n_pieces, noise, zh, zdh):  # fmt: skip
    """The right-hand side at IN for the lanes with PART (an RK4 stage): kinematics, with
    continuous control the reference at (T_EVAL, SIDE_EVAL) and the controller (at the estimate
    from the stage's measured joints when noisy, noise row K), the plant's ZDD. A failing lane
    gets its STATUS (the true state's kinematics first, then the estimate's, then the inertia)."""
    kinematics_at_in(R, geo, tol)
    for n in range(L):
        LI[KST_TRUE, n] = int(R[KST * L + n])
    if continuous:
        references(R, LF, LI, breaks, coefs, n_pieces)
        if noisy:
            for n in range(L):
                if LI[PART, n]:
                    lane_angles(R, n, QQ[Q_PREV, n], QQ[Q_STAGE, n])
                    row = LI[NOISE0, n] + LI[SAMPLE, n]
                    lane_measure(R, n, QQ[Q_STAGE, n], noise, row, QQ[Q_MEAS, n], QQ[QD_MEAS, n])
            command_at_estimate(R, LI, QQ, geo, gains, tol, False, zh, zdh)
        else:
            controller_lanes(R, gains, False)
        take_command(R, LI, False)
        apply_torque_lanes(R, lim, saturate)
    plant_lanes(R)
    for n in range(L):
        if LI[PART, n]:
            code = LI[KST_TRUE, n]
            if code == 0 and not (R[DET * L + n] > 0.0):
                code = SINGULAR
            if code != 0:
                LI[STATUS, n] = code
                LI[ALIVE, n] = 0


@njit(cache=CACHE, error_model="numpy")
def diverged_lanes(R, LI):
    """Lanes ALIVE with a non-finite state or an object speed no robot reaches: DIVERGED."""
    for n in range(L):
        if LI[ALIVE, n]:
            bad = False
            for a in range(3):
                bad = bad or off_bounds(R[(Z + a) * L + n], R[(Z + 3 + a) * L + n])
            if bad:
                LI[STATUS, n] = DIVERGED
                LI[ALIVE, n] = 0
