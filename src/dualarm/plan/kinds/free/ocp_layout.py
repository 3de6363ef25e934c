"""Layout of the free-path NLP's decision vector, and the sparse assembly of its parts.

x = [T, z_0 .. z_N, z'_0 .. z'_N, z''_0 .. z''_N] (1 + 9 (N + 1),), each node 3 values
(see :mod:`dualarm.plan.kinds.free.ocp_problem`), followed with the optimal load distribution
by the internal wrench λ_m (3,) of every constraint point m (:func:`internal_index`). Constraint points are (interval k, fraction σ);
a point's local variables w = (T, z_k, z'_k, z''_k, z''_{k+1}) (13,) are scattered from x by
:func:`local_index`. The points' small derivative blocks (one CasADi function mapped over all
points) are placed into the global sparse Jacobian and upper-triangular Hessian here, so that
IPOPT never needs CasADi to differentiate the whole NLP.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

ROW = 20
"""Constraint rows per point: τ/τmax (6), q̇ (6), q (6), cos q_i2 (2)."""


def size(N: int) -> int:
    """Length of the decision vector for N intervals."""
    return 1 + 9 * (N + 1)


def offsets(N: int) -> tuple[int, int, int]:
    """Start of the z, z' and z'' blocks in x."""
    return 1, 1 + 3 * (N + 1), 1 + 6 * (N + 1)


def eval_points(N: int, subpoints: int) -> tuple[np.ndarray, np.ndarray]:
    """(interval index k, fraction σ in [0, 1)) of every constraint point: inner nodes
    (σ = 0, k >= 1) and the sub-points σ = j / (subpoints + 1) of every interval."""
    ks, ss = [], []
    for k in range(N):
        if k > 0:
            ks.append(k)
            ss.append(0.0)
        for j in range(1, subpoints + 1):
            ks.append(k)
            ss.append(j / (subpoints + 1))
    return np.array(ks), np.array(ss)


def internal_index(N: int, ks: np.ndarray) -> np.ndarray:
    """(16, M) the local indices of :func:`local_index` followed by those of each point's
    internal wrench λ_m (3,), stored after the nodes in point order:
    x[size(N) + 3 m + r] (the optimal load distribution). Still ascending in each column."""
    m = np.arange(len(ks))
    lam = [size(N) + 3 * m + r for r in range(3)]
    return np.vstack([local_index(N, ks), np.array(lam)])


def pad_columns(A: ca.DM, nx: int) -> ca.DM:
    """A (r, c) with zero columns appended up to nx (the λ block of the decision vector)."""
    return A if A.shape[1] == nx else ca.horzcat(A, ca.DM(A.shape[0], nx - A.shape[1]))


def pad_square(Q: ca.DM, nx: int) -> ca.DM:
    """Q (c, c) with zero rows and columns appended up to (nx, nx)."""
    return Q if Q.shape[0] == nx else ca.diagcat(Q, ca.DM(nx - Q.shape[0], nx - Q.shape[0]))


def local_index(N: int, ks: np.ndarray) -> np.ndarray:
    """(13, M) indices into x of every point's local variables w (points in interval ks)."""
    b0, b1, b2 = offsets(N)
    rows = [np.zeros_like(ks)]
    for b in (b0, b1, b2):
        rows += [b + 3 * ks + r for r in range(3)]
    rows += [b2 + 3 * (ks + 1) + r for r in range(3)]
    return np.array(rows)  # ascending in each column: a local triu is a global triu


def ccs_values(rows: list[int], cols: list[int], vals: list[float]) -> list[float]:
    """``vals`` of unique (row, col) entries in column-major (CCS) order."""
    order = np.lexsort((np.asarray(rows), np.asarray(cols)))
    return [vals[i] for i in order]


def continuity_matrix(N: int) -> ca.DM:
    """(6N, nx) A with A x = 0 the continuity of z' and z between intervals."""
    h = 1.0 / N
    b0, b1, b2 = offsets(N)
    rows: list[int] = []
    cols: list[int] = []
    vals: list[float] = []
    terms: tuple[tuple[int, int, float], ...]
    for k in range(N):
        for r in range(3):
            # z'_{k+1} - z'_k - h (z''_k + z''_{k+1}) / 2
            terms = ((b1, k + 1, 1.0), (b1, k, -1.0), (b2, k, -h / 2), (b2, k + 1, -h / 2))
            for b, node, v in terms:
                rows.append(6 * k + r)
                cols.append(b + 3 * node + r)
                vals.append(v)
            # z_{k+1} - z_k - h z'_k - h² (2 z''_k + z''_{k+1}) / 6
            terms = ((b0, k + 1, 1.0), (b0, k, -1.0), (b1, k, -h),
                     (b2, k, -h * h / 3), (b2, k + 1, -h * h / 6))  # fmt: skip
            for b, node, v in terms:
                rows.append(6 * k + 3 + r)
                cols.append(b + 3 * node + r)
                vals.append(v)
    sp = ca.Sparsity.triplet(6 * N, size(N), rows, cols)
    return ca.DM(sp, ccs_values(rows, cols, vals))


def jerk_matrix(N: int) -> ca.DM:
    """Q (nx, nx) with ½ xᵀ Q x = h Σ_k |j_k|², j_k = (z''_{k+1} - z''_k) / h."""
    h = 1.0 / N
    b2 = offsets(N)[2]
    D = np.zeros((3 * N, size(N)))
    for k in range(N):
        for r in range(3):
            D[3 * k + r, b2 + 3 * (k + 1) + r] = 1.0 / h
            D[3 * k + r, b2 + 3 * k + r] = -1.0 / h
    return ca.sparsify(ca.DM(2.0 * h * D.T @ D))


def scatter_jacobian(blocks: ca.MX, idx: np.ndarray, nx: int) -> ca.MX:
    """The points' Jacobian blocks (ROW, 13 M), each of the same sparsity, as the
    (ROW M, nx) Jacobian of the path constraints (point-major rows)."""
    M = idx.shape[1]
    r_loc, c_loc = (np.array(v) for v in blocks.sparsity().get_triplet())
    nz = len(r_loc) // M
    n = np.repeat(np.arange(M), nz)
    rows = ROW * n + np.tile(r_loc[:nz], M)
    cols = idx[np.tile(c_loc[:nz], M), n]
    order = np.lexsort((rows, cols))
    vals = ca.sparsity_cast(blocks, ca.Sparsity.dense(len(rows), 1))
    sp = ca.Sparsity.triplet(ROW * M, nx, rows[order].tolist(), cols[order].tolist())
    return ca.sparsity_cast(vals[order.tolist()], sp)


def scatter_hessian(blocks: ca.MX, idx: np.ndarray, nx: int) -> ca.MX:
    """The points' upper-triangular Hessian blocks (13, 13 M) summed into (nx, nx) (points
    share the node variables and T, so entries add up)."""
    M = idx.shape[1]
    r_loc, c_loc = (np.array(v) for v in blocks.sparsity().get_triplet())
    nz = len(r_loc) // M
    n = np.repeat(np.arange(M), nz)
    rows = idx[np.tile(r_loc[:nz], M), n]
    cols = idx[np.tile(c_loc[:nz], M), n]
    keys = cols * nx + rows  # column-major order of the global entries
    uniq, inverse = np.unique(keys, return_inverse=True)
    pick = ca.Sparsity.triplet(len(uniq), len(keys), inverse.tolist(), list(range(len(keys))))
    vals = ca.mtimes(ca.DM(pick, 1.0), ca.sparsity_cast(blocks, ca.Sparsity.dense(len(keys), 1)))
    sp = ca.Sparsity.triplet(nx, nx, (uniq % nx).tolist(), (uniq // nx).tolist())
    return ca.sparsity_cast(vals, sp)
