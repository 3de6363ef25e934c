"""The limits of the load-distribution LPs as linear rows per grid point, and their block LPs.

**Constraints** (eq. 19 and DESIGN.md §13), all linear in (u = s̈, x = ṡ², λ) at each grid point,
one module each in :mod:`dualarm.plan.path.constraints`: lower_j <= τ_j <= upper_j;
0 <= x <= min_j (q̇max_j / |V_j|)²; and with :class:`GraspLimits`, f_min <= f_i <= f_max,
|t_i| <= μ f_i, |m_i| <= m_max for each arm i. ``distribution =
"min_norm"`` fixes λ = 0 (the paper's controller); ``"optimal"`` leaves λ free at every point.

The rows G v <= h of each point are normalised by their limits (``_Rows.scale``), so the
slack of a row is relative; :func:`_block_lp` solves many independent per-point LPs at once
(scipy HiGHS); docs/architecture.md, *Load distribution and grasp limits*.

Units (SI throughout): u = s̈ and x = ṡ² [1/s²], τ [N m], forces [N], moments [N m]; λ mixes
N and N m as arm 1's wrench does.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np

from dualarm.control.grasp_rows import GraspRow
from dualarm.errors import DualArmError
from dualarm.plan.path.constraints import (
    GraspLimits,
    grasp_block,
    grasp_limits_of,
    torque_block,
)
from dualarm.plan.path.path_samples import PathSamples

__all__ = [
    "BIND_TOL",
    "BLOCK_CHUNK",
    "DISTRIBUTIONS",
    "GraspLimits",
    "grasp_limits_of",
]

DISTRIBUTIONS = ("min_norm", "optimal")
BIND_TOL = 1e-6
"""A limit binds where its normalised slack is at most this (relative to the limit)."""


def _check_distribution(distribution: str) -> None:
    if distribution not in DISTRIBUTIONS:
        raise DualArmError(
            f"distribution must be one of {', '.join(DISTRIBUTIONS)}, got {distribution!r}"
        )


# ------------------------------------------------------------------------- constraint rows
@dataclass(frozen=True, eq=False)
class _Rows:
    """G v <= h at each of n points, normalised by ``scale`` (n, R): G (n, R, k), h (n, R)."""

    G: np.ndarray
    h: np.ndarray
    scale: np.ndarray
    labels: tuple[tuple[str, int, str, str], ...]
    grasp: tuple[GraspRow, ...] = ()
    """The grasp limits of the grasp rows, in their order (after the 12 torque rows)."""

    def label(self, r: int) -> str:
        kind, arm, comp, side = self.labels[r]
        if kind == "torque":
            return f"torque of arm {arm} joint {comp} ({side} limit)"
        return f"grasp {comp} of arm {arm} ({side})"


def _unit(rows: _Rows, r: int) -> str:
    kind, _, comp, _ = rows.labels[r]
    return "N m" if kind == "torque" or comp == "moment" else "N"


def _build_rows(
    tau_lin: np.ndarray,
    tau_const: np.ndarray,
    upper: np.ndarray,
    lower: np.ndarray,
    contact_lin: np.ndarray,
    contact_const: np.ndarray,
    grasp: GraspLimits | None,
    force_scale: float,
) -> _Rows:
    """Rows G v <= h in the variables v (k,) with τ = tau_lin v + tau_const (n, 6, k), (n, 6)
    and the contact-frame wrench contact_lin v + contact_const (n, 2, 3, k), (n, 2, 3): the
    blocks of :mod:`dualarm.plan.path.constraints` (torque, then grasp), normalised."""
    blocks = [torque_block(tau_lin, tau_const, upper, lower)]
    if grasp is not None:
        blocks.append(grasp_block(contact_lin, contact_const, grasp, force_scale))
    G = np.concatenate([b.G for b in blocks], axis=1)
    h = np.concatenate([b.h for b in blocks], axis=1)
    scale = np.concatenate([b.scale for b in blocks], axis=1)
    labels = tuple(lab for b in blocks for lab in b.labels)
    specs = tuple(g for b in blocks for g in b.grasp)
    return _Rows(G / scale[..., None], h / scale, scale, labels, specs)


def _path_rows(
    p: PathSamples,
    distribution: str,
    upper: np.ndarray,
    lower: np.ndarray,
    grasp: GraspLimits | None,
    force_scale: float,
) -> _Rows:
    """Rows in v = (u, x) (min_norm) or (u, x, λ_1, λ_2, λ_3) (optimal)."""
    tau_lin = [p.a[..., None], p.b[..., None]]
    con_lin = [p.contact_a[..., None], p.contact_b[..., None]]
    if distribution == "optimal":
        tau_lin.append(p.M)
        con_lin.append(p.contact_lam)
    return _build_rows(
        np.concatenate(tau_lin, axis=-1),
        p.c,
        upper,
        lower,
        np.concatenate(con_lin, axis=-1),
        p.contact_c,
        grasp,
        force_scale,
    )


# ------------------------------------------------------------------------------- LP helpers
def _linprog(c: np.ndarray, A: Any, b: np.ndarray, bounds: Any) -> Any:
    """min c·v s.t. A v <= b, bounds [(lo | None, hi | None)] by HiGHS through highspy, with
    the result fields of scipy's ``linprog`` that the LPs here read (status 0 when optimal, x,
    fun, message, ineqlin.marginals: HiGHS's row duals, as scipy's ``method="highs"`` returns
    them). The same solver as scipy's without its input checks, which cost about two thirds of
    each of these small LPs."""
    import highspy
    from scipy import sparse

    inf = highspy.kHighsInf
    Ac = sparse.csc_matrix(A)
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = len(c), Ac.shape[0]
    lp.col_cost_ = np.asarray(c, dtype=float)
    lp.col_lower_ = np.array([-inf if lo is None else lo for lo, _ in bounds], dtype=float)
    lp.col_upper_ = np.array([inf if hi is None else hi for _, hi in bounds], dtype=float)
    lp.row_lower_ = np.full(Ac.shape[0], -inf)
    lp.row_upper_ = np.asarray(b, dtype=float)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = Ac.indptr
    lp.a_matrix_.index_ = Ac.indices
    lp.a_matrix_.value_ = Ac.data
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.passModel(lp)
    h.run()
    status = h.getModelStatus()
    ok = status == highspy.HighsModelStatus.kOptimal
    sol = h.getSolution()
    return SimpleNamespace(
        status=0 if ok else 2,
        x=np.array(sol.col_value) if ok else None,
        fun=float(h.getInfo().objective_function_value),
        message=h.modelStatusToString(status),
        ineqlin=SimpleNamespace(marginals=np.array(sol.row_dual)),
    )


BLOCK_CHUNK = 100
"""Points per sparse LP when many independent per-point LPs are solved together (HiGHS's
time grows faster than linearly with the blocks: 100 per LP is several times faster than
5001 in one)."""


@dataclass(frozen=True)
class _BlockInfo:
    message: str
    marginals: np.ndarray


def _block_lp(
    A: np.ndarray, b: np.ndarray, c: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> tuple[np.ndarray | None, _BlockInfo]:
    """Solve n independent LPs min c_i·v_i s.t. A_i v_i <= b_i, lo_i <= v_i <= hi_i, as sparse
    LPs of ``BLOCK_CHUNK`` blocks each (the blocks share no variable, so the optimum of each
    is every block's optimum).

    A (n, R, k), b (n, R), c (n, k), lo/hi (n, k) (±inf for none). Returns (v (n, k), info
    with the row duals (n R,)); v is None when some block is infeasible."""
    from scipy import sparse

    n, R, k = A.shape
    out, duals = [], []
    for start in range(0, n, BLOCK_CHUNK):
        sl = slice(start, min(start + BLOCK_CHUNK, n))
        Ab = A[sl]
        m = Ab.shape[0]
        rows = np.broadcast_to((np.arange(m)[:, None] * R + np.arange(R))[:, :, None], Ab.shape)
        cols = np.broadcast_to((np.arange(m)[:, None] * k + np.arange(k))[:, None, :], Ab.shape)
        keep = Ab != 0
        S = sparse.csr_matrix((Ab[keep], (rows[keep], cols[keep])), shape=(m * R, m * k))
        bnd = np.stack([lo[sl].ravel(), hi[sl].ravel()], axis=1)
        bounds = [(None if np.isinf(x) else x, None if np.isinf(y) else y) for x, y in bnd]
        res = _linprog(c[sl].ravel(), S, b[sl].ravel(), bounds)
        if res.status != 0 or res.x is None:
            return None, _BlockInfo(str(res.message), np.zeros(0))
        out.append(res.x.reshape(m, k))
        duals.append(np.asarray(res.ineqlin.marginals))
    return np.concatenate(out), _BlockInfo("ok", np.concatenate(duals))
