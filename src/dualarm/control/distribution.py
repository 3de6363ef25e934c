"""The load distribution: which internal wrench the controller adds to the paper's E⁺ split.

Two arms rigidly holding one object have six actuators for three object coordinates. The
paper's controller splits the object wrench with the pseudo-inverse, F^d = E⁺ F_z^d (eq. 8):
the minimum-norm distribution. Any internal wrench F_int ∈ null(E) may be added: its joint
torques J_Bᵀ F_int change no motion of the rigid closed chain (Lemma 1: Aᵀ J_Bᵀ = E), but they
move load from a saturated joint to joints with torque to spare (DESIGN §13).

In the object frame null(E) has a constant basis N (6, 3) (:func:`~dualarm.model.grasp.
internal_basis`), so F_int = R(θ) N λ with λ ∈ R³, and the torque it adds is M λ with
M = J_Bᵀ R(θ) N. With ``load_distribution = "optimal"`` the controller's plan takes, at each
sample of the reference, the λ that minimises the largest torque ratio max_j |τ_j| / τmax_j of
the reference's inverse dynamics (a Chebyshev problem in three unknowns, solved exactly in
closed form); with grasp limits (``[grasp]``) the contact wrenches must also stay inside them,
and the problem is one linear programme over all samples (scipy HiGHS).

Units: m, rad, s, N, N m.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from dualarm.control.grasp_rows import GRASP_BACKOFF, grasp_rows
from dualarm.errors import DualArmError
from dualarm.model.grasp import internal_basis, pseudo_inverse, to_base_frame
from dualarm.model.system import DualArmSystem
from dualarm.scenario import GraspParams

GRASP_SLACK_WEIGHT = 1e3
"""Cost of one unit of grasp-limit violation [per N] against one unit of torque ratio: the
grasp limits are kept wherever they can be; where they cannot, the violation is as small as
possible and the closed loop reports it (binding ``grasp``)."""


_SUBSETS = tuple(combinations(range(6), 4))


def internal_torque_map(system: DualArmSystem, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """M (N, 6, 3) = J_B(q)ᵀ R(θ) N: the joint torques [N m] of a unit internal wrench λ.

    q (N, 6) joint angles [rad], θ (N,) object angle [rad].
    """
    N = internal_basis(system.grasp.points)  # (6, 3)
    basis = to_base_frame(N.T[None, :, :], np.asarray(theta, float)[:, None])  # (N, 3, 6)
    JBt = np.swapaxes(system.jacobian_B(q), -1, -2)  # (N, 6, 6)
    return JBt @ np.swapaxes(basis, -1, -2)


def internal_joint_torque(system: DualArmSystem, q: np.ndarray, F_base: np.ndarray) -> np.ndarray:
    """(N, 6) J_B(q)ᵀ F_int [N m]: the joint torques of internal wrenches F_base (N, 6) given in
    the base frame, at joint angles q (N, 6) [rad] (Lemma 1: they move nothing)."""
    JBt = np.swapaxes(system.jacobian_B(q), -1, -2)
    return (JBt @ np.asarray(F_base, float)[:, :, None])[:, :, 0]


def _det3(r0: np.ndarray, r1: np.ndarray, r2: np.ndarray) -> np.ndarray:
    """Determinants (N,) of the 3 x 3 matrices with rows r0, r1, r2 (N, 3) each (cofactors:
    a vectorised closed form, several times faster than LU on stacks this small)."""
    return (
        r0[:, 0] * (r1[:, 1] * r2[:, 2] - r1[:, 2] * r2[:, 1])
        - r0[:, 1] * (r1[:, 0] * r2[:, 2] - r1[:, 2] * r2[:, 0])
        + r0[:, 2] * (r1[:, 0] * r2[:, 1] - r1[:, 1] * r2[:, 0])
    )


def _solve3(rows: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """x (N, 3) of rows x = rhs for (N, 3, 3) and (N, 3), by Cramer's rule (inf/nan where a
    matrix is singular: the caller's check on the residuals then rejects that sample)."""
    r0, r1, r2 = rows[:, 0], rows[:, 1], rows[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        d = _det3(r0, r1, r2)
        out = np.empty_like(rhs)
        for col in range(3):
            m = rows.copy()
            m[:, :, col] = rhs
            out[:, col] = _det3(m[:, 0], m[:, 1], m[:, 2]) / d
    return out


def minimax_internal(
    tau0: np.ndarray, M: np.ndarray, tau_max: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """λ (N, 3) minimising max_j |τ0_j + (M λ)_j| / τmax_j at each sample, and that ratio (N,).

    The discrete Chebyshev problem in three unknowns: its optimum is attained on four of the six
    residuals with equal magnitude. For each 4-subset S with left null vector c (cᵀ M_S = 0, the
    signed 3x3 minors) the subset optimum is h_S = |cᵀ b_S| / Σ |c_k| with residuals
    r_k = h_S sign(c_k cᵀ b_S); the λ that makes them so is checked on all six residuals, and
    the best of the 15 subsets is kept. Samples where M has rank < 3 keep λ = 0 if no subset
    improves on it.
    """
    b = np.asarray(tau0, float) / tau_max  # (N, 6)
    A = np.asarray(M, float) / tau_max[:, None]  # (N, 6, 3)
    n = len(b)
    best_lam = np.zeros((n, 3))
    best = np.max(np.abs(b), axis=1)
    for S in _SUBSETS:
        AS = A[:, S, :]  # (N, 4, 3)
        bS = b[:, S]
        minors = np.stack(
            [_det3(*(AS[:, r] for r in range(4) if r != k)) for k in range(4)], axis=1
        )  # (N, 4)
        c = minors * np.array([1.0, -1.0, 1.0, -1.0])
        beta = np.sum(c * bS, axis=1)
        norm = np.sum(np.abs(c), axis=1)
        ok = norm > 1e-12 * np.max(np.abs(AS), axis=(1, 2)) ** 3
        h = np.where(ok, np.abs(beta) / np.where(ok, norm, 1.0), 0.0)
        r = h[:, None] * np.sign(c) * np.sign(beta)[:, None]  # residuals on S
        drop = np.argmax(np.abs(c), axis=1)  # the 3x3 minor without it is the largest
        keep = np.array([[k for k in range(4) if k != d] for d in range(4)])[drop]  # (N, 3)
        rows = np.take_along_axis(AS, keep[:, :, None], axis=1)
        rhs = np.take_along_axis(r - bS, keep, axis=1)
        rows[~ok] = np.eye(3)
        rhs[~ok] = 0.0
        lam = _solve3(rows, rhs)
        worst = np.max(np.abs(b + (A @ lam[..., None])[..., 0]), axis=1)
        better = ok & np.isfinite(worst) & (worst < best)
        best = np.where(better, worst, best)
        best_lam[better] = lam[better]
    return best_lam, best


def contact_frame_map(system: DualArmSystem) -> np.ndarray:
    """G (6, 6): object-frame arm wrenches (f_x, f_y, m per arm) to contact-frame ones (normal f,
    tangential t, moment m per arm), constant because the grasp is rigid (DESIGN §3, §13)."""
    G = np.zeros((6, 6))
    for i, a in enumerate(system.grasp.angles):
        n = np.array([np.cos(a), np.sin(a)])
        t = np.array([-n[1], n[0]])
        G[3 * i, 3 * i : 3 * i + 2] = n
        G[3 * i + 1, 3 * i : 3 * i + 2] = t
        G[3 * i + 2, 3 * i + 2] = 1.0
    return G


def min_norm_wrenches(system: DualArmSystem, z: np.ndarray, zd: np.ndarray, zdd: np.ndarray):
    """F (N, 6) base-frame contact wrenches of the minimum-norm split E⁺ F_z (eq. 4) of the
    object's inverse dynamics along (z, ż, z̈) (N, 3)."""
    Hz, Cz, gz = system.object_dynamics(z, zd)
    Fz = (Hz @ zdd[..., None] + Cz @ zd[..., None])[..., 0] + gz
    return (pseudo_inverse(system.grasp_matrix(z)) @ Fz[..., None])[..., 0]


GRASP_CHUNK = 200
"""Samples per sparse LP of :func:`grasp_constrained_internal` (the samples share no variable;
HiGHS's time grows faster than linearly with their number)."""


def _grasp_rows(grasp: GraspParams, d: float, backoff: float) -> list[tuple[np.ndarray, float]]:
    """The grasp limits (:func:`~dualarm.control.grasp_rows.grasp_rows`) as rows on the
    contact-frame wrench w (6,) of both arms, (coefficients (6,), bound): coef·w <= bound,
    tightened by ``d`` [N] (forces) and ``backoff`` x moment_max."""
    rows = []
    for row in grasp_rows(*grasp.bounds()):
        vec = np.zeros(6)
        for k, c in row.coef:
            vec[3 * row.arm + k] = c
        rows.append((vec, float(row.tightened(d, backoff))))
    return rows


def _grasp_lp(
    b: np.ndarray,
    A: np.ndarray,
    contact0: np.ndarray,
    GN: np.ndarray,
    rows: list[tuple[np.ndarray, float]],
) -> np.ndarray:
    """λ (n, 3) of the relaxed LP (see :func:`grasp_constrained_internal`) on normalised
    torques b + A λ, one sparse HiGHS LP."""
    n = len(b)
    nv = 5  # λ (3), ρ, σ per sample
    blocks_A, rhs = [], []
    for sgn in (1.0, -1.0):  # torque: ±(b + A λ) - ρ <= 0
        blk = np.zeros((n, 6, nv))
        blk[:, :, :3] = sgn * A
        blk[:, :, 3] = -1.0
        blocks_A.append(blk)
        rhs.append(-sgn * b)
    if rows:
        blk = np.zeros((n, len(rows), nv))
        bound = np.zeros((n, len(rows)))
        for r, (vec, lim) in enumerate(rows):
            blk[:, r, :3] = vec @ GN
            blk[:, r, 4] = -1.0
            bound[:, r] = lim - contact0 @ vec
        blocks_A.append(blk)
        rhs.append(bound)
    dense = np.concatenate(blocks_A, axis=1)  # (n, R, nv)
    R = dense.shape[1]
    row_idx = np.repeat(np.arange(n * R), nv)
    col_idx = (np.arange(n)[:, None, None] * nv + np.arange(nv)[None, None, :]).repeat(R, 1)
    A_ub = sp.csr_matrix((dense.ravel(), (row_idx, col_idx.ravel())), shape=(n * R, n * nv))
    cost = np.tile([0.0, 0.0, 0.0, 1.0, GRASP_SLACK_WEIGHT], n)
    bounds = [(None, None)] * 3 + [(0.0, None), (0.0, None)]
    res = linprog(
        cost, A_ub=A_ub, b_ub=np.concatenate(rhs, axis=1).ravel(), bounds=bounds * n,
        method="highs",
    )  # fmt: skip
    if res.status != 0:
        raise DualArmError(f"the load distribution LP failed: {res.message}")
    return res.x.reshape(n, nv)[:, :3]


def grasp_constrained_internal(
    tau0: np.ndarray,
    M: np.ndarray,
    tau_max: np.ndarray,
    contact0: np.ndarray,
    GN: np.ndarray,
    grasp: GraspParams,
    force_scale: float = 1.0,
    backoff: float = GRASP_BACKOFF,
) -> np.ndarray:
    """λ (N, 3) minimising Σ_k ρ_k + w σ_k subject to |τ0 + M λ|_j <= ρ_k τmax_j and the grasp
    limits on the contact wrenches contact0 + GN λ (N, 6) relaxed by σ_k >= 0 [N, N m].
    ``contact0`` (N, 6): the minimum-norm contact-frame wrenches; ``GN`` (6, 3): contact-frame
    wrench of a unit λ; the limits are tightened by ``backoff`` (``force_scale`` [N]: the
    object's weight).

    The samples are independent. Where the unconstrained minimax λ
    (:func:`minimax_internal`) already meets the grasp rows it is optimal (smallest ρ, σ = 0)
    and is kept; the other samples are solved as sparse LPs of ``GRASP_CHUNK`` samples
    (HiGHS)."""
    b = np.asarray(tau0, float) / tau_max
    A = np.asarray(M, float) / tau_max[:, None]
    contact0 = np.asarray(contact0, float)
    rows = _grasp_rows(grasp, backoff * force_scale, backoff)
    lam, _ = minimax_internal(tau0, M, tau_max)
    if not rows:
        return lam
    C = np.stack([vec for vec, _ in rows])  # (R, 6)
    lim = np.array([v for _, v in rows])
    w = contact0 + lam @ GN.T
    viol = np.max(w @ C.T - lim, axis=1)
    bad = np.flatnonzero(viol > 1e-9 * max(1.0, force_scale))
    for start in range(0, len(bad), GRASP_CHUNK):
        k = bad[start : start + GRASP_CHUNK]
        lam[k] = _grasp_lp(b[k], A[k], contact0[k], GN, rows)
    return lam


def plan_internal_wrench(
    system: DualArmSystem,
    z: np.ndarray,
    zd: np.ndarray,
    zdd: np.ndarray,
    q: np.ndarray,
    tau0: np.ndarray,
    grasp: GraspParams | None = None,
    backoff: float = GRASP_BACKOFF,
) -> np.ndarray:
    """F_int (N, 6) in the object frame (each arm's (f_x, f_y, m)) for the reference samples
    (z, ż, z̈) (N, 3) with their joint angles q (N, 6) and minimum-norm torques τ0 (N, 6): the
    optimal distribution of this module's docstring, with the grasp limits when given, kept
    ``backoff`` inside them (the controller's GRASP_BACKOFF; 0 for the ideal distribution)."""
    tau_max = system.limits.tau_max
    M = internal_torque_map(system, q, z[:, 2])
    if grasp is None:
        lam, _ = minimax_internal(tau0, M, tau_max)
    else:
        G = contact_frame_map(system)
        F0 = to_base_frame(min_norm_wrenches(system, z, zd, zdd), -z[:, 2])
        weight = max(system.body.mass * system.body.gravity, 1.0)
        lam = grasp_constrained_internal(
            tau0, M, tau_max, F0 @ G.T, G @ internal_basis(system.grasp.points), grasp, weight,
            backoff,
        )  # fmt: skip
    return lam @ internal_basis(system.grasp.points).T
