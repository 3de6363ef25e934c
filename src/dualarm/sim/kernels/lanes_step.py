"""The RK4 steps of the lane kernel from one sample to the next: NSUB sub-steps per sample
period, each split at the reference's breaks under continuous control, every lane in step with the
others (a lane with a split takes one more round, the others wait masked). The scalar kernel's
integration (:func:`~dualarm.sim.kernels.rollout.rollout_one`) in its order.
"""

from __future__ import annotations

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.lanes_eval import (
    copy_rows,
    stage,
)
from dualarm.sim.kernels.lanes_rows import (
    IN_Z,
    IN_ZD,
    KZ,
    KZD,
    LANES,
    STEP_C,
    ZDD,
    ZR,
    Z,
)
from dualarm.sim.kernels.lanes_state import (
    ALIVE,
    HAVE_K1,
    HSUB,
    IB,
    LAST,
    N_FULL,
    NSUB,
    PART,
    ROLL,
    SEG,
    SIDE0,
    SIDE_EVAL,
    SIDE_LAST,
    SPLIT,
    SUB,
    T0,
    T_END,
    T_EVAL,
    T_LAST,
    T_ST0,
    TA,
    TE,
    H,
    K,
    T,
)
from dualarm.sim.kernels.samples import (
    next_break,
    rk4,
    same_reference,
)
from dualarm.sim.kernels.zref import ref_eval

L = LANES


@njit(cache=CACHE, error_model="numpy")
def begin_period(R, LF, LI, tmp, dt, continuous, eps, breaks, coefs, n_pieces):
    """Each ALIVE lane's first RK4 step of its sample period, as in rollout_one: H, the
    sub-step, and stage 0 from the sample (or again from the right limit of a break there)."""
    for n in range(L):
        LI[SEG, n] = 0
        if not LI[ALIVE, n]:
            continue
        big_h = dt if LI[K, n] < LI[N_FULL, n] else LF[LAST, n]
        hs = big_h / LI[NSUB, n]
        ta = LF[T, n]
        LF[HSUB, n] = hs
        LF[TA, n] = ta
        LF[H, n] = hs
        LF[T_ST0, n] = ta
        LI[SUB, n] = 0
        LI[SIDE0, n] = 0
        LI[HAVE_K1, n] = 1
        LI[SEG, n] = 1
        if continuous:
            b = LI[ROLL, n]
            P = n_pieces[b]
            br = breaks[b, : P + 1]
            ib = next_break(br, LI[IB, n], ta, eps)
            LI[IB, n] = ib
            if ib > 0 and br[ib - 1] >= ta - eps:
                t_b = max(ta, br[ib - 1])
                ref_eval(br, coefs[b, :P], t_b, tmp[6, 0:3], tmp[6, 3:6], tmp[7, 0:3], 1)
                for a in range(3):
                    tmp[5, a] = R[(ZR + a) * L + n]
                    tmp[5, 3 + a] = R[(ZR + 3 + a) * L + n]
                    tmp[7, 3 + a] = R[(ZR + 6 + a) * L + n]
                if not same_reference(tmp[5, 0:3], tmp[5, 3:6], tmp[7, 3:6], tmp[6, 0:3],
                                      tmp[6, 3:6], tmp[7, 0:3]):  # fmt: skip
                    LI[HAVE_K1, n] = 0
                    LI[SIDE0, n] = 1
                    LF[T_ST0, n] = t_b
        if LI[HAVE_K1, n]:
            for a in range(3):
                R[(KZ + a) * L + n] = R[(Z + 3 + a) * L + n]
                R[(KZD + a) * L + n] = R[(ZDD + a) * L + n]


@njit(cache=CACHE, error_model="numpy")
def plan_steps(LF, LI, continuous, eps, breaks, n_pieces):
    """Each pending lane's next RK4 step [TA, TA + H], cut at a break inside it (SPLIT); the
    last stage's time and side. Returns whether any lane has a step pending."""
    pending = False
    for n in range(L):
        if not LI[SEG, n]:
            continue
        pending = True
        ta = LF[TA, n]
        te = ta + LF[H, n]
        LF[TE, n] = te
        LF[T_LAST, n] = te
        LI[SIDE_LAST, n] = 0
        LI[SPLIT, n] = 0
        if continuous:
            b = LI[ROLL, n]
            br = breaks[b, : n_pieces[b] + 1]
            ib = next_break(br, LI[IB, n], ta, eps)
            LI[IB, n] = ib
            if ib < br.shape[0]:
                tb = br[ib]
                if tb < te - eps:
                    LI[SPLIT, n] = 1
                    LF[H, n] = tb - ta
                    LF[T_LAST, n] = tb
                    LI[SIDE_LAST, n] = -1
                elif tb <= te + eps:
                    LF[T_LAST, n] = min(te, tb)
                    LI[SIDE_LAST, n] = -1
    return pending


@njit(cache=CACHE, error_model="numpy")
def stage_input(R, LF, LI, st):
    """IN = (Z, ZD) + c (KZ, KZD)[st - 1] with each lane's stage offset c (STEP_C); the stage's
    time and side for the pending lanes (PART)."""
    for n in range(L):
        LI[PART, n] = 1 if LI[SEG, n] and LI[ALIVE, n] else 0
        if LI[PART, n]:
            h = LF[H, n]
            c = 0.5 * h if st < 3 else h
            R[STEP_C * L + n] = c
            LF[T_EVAL, n] = LF[TA, n] + c if st < 3 else LF[T_LAST, n]
            LI[SIDE_EVAL, n] = 0 if st < 3 else LI[SIDE_LAST, n]
    for a in range(6):
        for n in range(L):
            c = R[STEP_C * L + n]
            k = (KZ if a < 3 else KZD - 3) + 3 * (st - 1) + a
            R[(IN_Z + a) * L + n] = R[(Z + a) * L + n] + c * R[k * L + n]


@njit(cache=CACHE, error_model="numpy")
def store_slopes(R, st):
    """(KZ, KZD)[st] = (IN_ZD, ZDD) on every lane."""
    for a in range(3):
        for n in range(L):
            R[(KZ + 3 * st + a) * L + n] = R[(IN_ZD + a) * L + n]
            R[(KZD + 3 * st + a) * L + n] = R[(ZDD + a) * L + n]


@njit(cache=CACHE, error_model="numpy")
def finish_steps(R, LF, LI, continuous, eps, breaks, n_pieces):
    """The RK4 update of each pending lane, then its next step: on from a split at the break
    (right limit), the next sub-step, or the period is done."""
    for n in range(L):
        if not LI[SEG, n]:
            continue
        if not LI[ALIVE, n]:
            LI[SEG, n] = 0
            continue
        h = LF[H, n]
        for a in range(6):  # z, then ż: the slopes KZ, KZD of stages 0..3
            k = (KZ if a < 3 else KZD - 3) + a
            x = R[(Z + a) * L + n]
            k0, k1, k2, k3 = (
                R[k * L + n],
                R[(k + 3) * L + n],
                R[(k + 6) * L + n],
                R[(k + 9) * L + n],
            )
            R[(Z + a) * L + n] = rk4(x, h, k0, k1, k2, k3)
        LI[HAVE_K1, n] = 0
        if LI[SPLIT, n]:
            t_last = LF[T_LAST, n]
            LF[TA, n] = t_last
            LF[H, n] = LF[TE, n] - t_last
            LF[T_ST0, n] = t_last
            LI[SIDE0, n] = 1
            continue
        LI[SUB, n] += 1
        if LI[SUB, n] == LI[NSUB, n]:
            LI[SEG, n] = 0
            continue
        ta = LF[T, n] + LI[SUB, n] * LF[HSUB, n]
        LF[TA, n] = ta
        LF[H, n] = LF[HSUB, n]
        LF[T_ST0, n] = ta
        LI[SIDE0, n] = 0
        if continuous:
            b = LI[ROLL, n]
            br = breaks[b, : n_pieces[b] + 1]
            ib = next_break(br, LI[IB, n], ta, eps)
            LI[IB, n] = ib
            if ib > 0 and br[ib - 1] >= ta - eps:
                LF[T_ST0, n] = max(ta, br[ib - 1])
                LI[SIDE0, n] = 1


@njit(cache=CACHE, error_model="numpy")
def integrate(R, LF, LI, QQ, tmp, geo, gains, lim, tol, saturate, dt, every, noisy, breaks,
              coefs, n_pieces, noise, zh, zdh):  # fmt: skip
    """Each ALIVE lane from its sample to the next: NSUB RK4 steps, split at the reference's
    breaks (continuous control), the lanes in step with one another; then the next sample."""
    continuous = every == 0
    eps = 1e-9 * dt
    begin_period(R, LF, LI, tmp, dt, continuous, eps, breaks, coefs, n_pieces)
    while plan_steps(LF, LI, continuous, eps, breaks, n_pieces):
        need0 = False
        for n in range(L):
            LI[PART, n] = 1 if LI[SEG, n] and LI[ALIVE, n] and not LI[HAVE_K1, n] else 0
            if LI[PART, n]:
                need0 = True
                LF[T_EVAL, n] = LF[T_ST0, n]
                LI[SIDE_EVAL, n] = LI[SIDE0, n]
        if need0:
            copy_rows(R, IN_Z, Z, 6)
            stage(R, LF, LI, QQ, geo, gains, lim, tol, saturate, continuous, noisy, breaks,
                  coefs, n_pieces, noise, zh, zdh)  # fmt: skip
            for n in range(L):
                if LI[PART, n] and LI[ALIVE, n]:
                    for a in range(3):
                        R[(KZ + a) * L + n] = R[(IN_ZD + a) * L + n]
                        R[(KZD + a) * L + n] = R[(ZDD + a) * L + n]
        for st in range(1, 4):
            stage_input(R, LF, LI, st)
            stage(R, LF, LI, QQ, geo, gains, lim, tol, saturate, continuous, noisy, breaks,
                  coefs, n_pieces, noise, zh, zdh)  # fmt: skip
            store_slopes(R, st)
        finish_steps(R, LF, LI, continuous, eps, breaks, n_pieces)
    for n in range(L):
        if LI[ALIVE, n]:
            k = LI[K, n]
            LF[T, n] = LF[T0, n] + (k + 1) * dt if k + 1 <= LI[N_FULL, n] else LF[T_END, n]
            LI[K, n] = k + 1
