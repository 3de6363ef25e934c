"""A smooth time-optimal phase-plane profile along the straight path: ṡ²(s) as a B-spline, an LP.

Along the path z(s) = z0 + s Δ the torque is τ = a(s) s̈ + b(s) ṡ² + c(s) and the joint velocity
q̇ = V(s) ṡ (:func:`~dualarm.plan.path.straight_path.path_coefficients`). With x(s) = ṡ²,
s̈ = x'(s) / 2, so every torque limit is *linear* in x and x'. Write x as a cubic B-spline with
uniform knots,
x(s) = Σ_i p_i B_i(s): the constraints at the grid points s_m,

    lower_mj <= a_mj x'(s_m) / 2 + b_mj x(s_m) + c_mj <= upper_mj,
    0 <= x(s_m) <= min_j (v_max,j / |V_mj|)²,    x(0) = x(1) = 0 (rest to rest),

are linear in the coefficients p, and the profile with the largest weighted ṡ²,
max Σ_m w_m x(s_m), is a linear program (scipy's HiGHS). Without the spline restriction the
pointwise largest feasible x is the time-optimal one (toppra's), whatever the positive weights;
with it the weights matter a little, and the ``topp`` kind takes w = x_bound^(-3/2) (the
gradient of T = ∫ ds / √x at the bound's profile, capped where x_bound is small), i.e. the LP is
the time-optimal profile linearised at the bound. The spline makes s̈ = x'/2 continuous: the
path acceleration no longer jumps (bang-bang) but ramps over about one knot interval, which the
controller can track. Bounds that vary along s (``upper``, ``lower``: (M, 6)) carry the margins
learned from the closed loop (:mod:`dualarm.plan.kinds.topp.topp_kind`).

The LP's answer is converted to a reference by :func:`~dualarm.trajectory.timelaw.hermite_time_law`
on the same grid, each segment lasting ∫ ds / √x (Gauss-Legendre); the profile's duration is
their sum, exactly that reference's.

With ``distribution="optimal"`` (DESIGN.md §13) every grid point m also carries λ_m ∈ R³, the
internal contact wrench of :mod:`dualarm.plan.path.distributed_path` (arm 1's, in the object
frame), and the torque rows become lower <= a x'/2 + b x + c + M(s_m) λ_m <= upper with
M = J_Bᵀ N(θ): spline coefficients and λ are solved together (λ_m is free where no row of
point m is active; every grid point's torques are checked with it). ``"min_norm"`` (the
default) is the LP above, unchanged.

With ``grasp`` limits (DESIGN.md §13) each grid point also carries the rows of
:mod:`dualarm.plan.path.path_rows` on the contact wrenches, linear in (s̈, ṡ², λ) as the torques
are, kept ``GRASP_BACKOFF`` inside the limits as the controller's distribution keeps them
(:func:`~dualarm.control.distribution.plan_internal_wrench`), so that the profile leaves the
controller a feasible λ at every sample.
Units: s, N m, rad/s.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan.path.constraints import velocity_x_max
from dualarm.plan.path.path_rows import GraspLimits
from dualarm.plan.path.straight_path import path_coefficients
from dualarm.scenario import as_array
from dualarm.sim import ClosedLoop
from dualarm.trajectory.polynomial import Trajectory
from dualarm.trajectory.timelaw import along_path, hermite_time_law

GRID = 1001
"""Grid points in s of the LP's constraints and of the reference's pieces."""
INTERVALS = 40
"""Knot intervals of the cubic B-spline x(s) = ṡ²: the path acceleration ramps over ~1/40."""
DEGREE = 3
SUBSAMPLE = 10
"""Constraint generation starts from the rows of every 10th grid point."""
MAX_ROUNDS = 30


def _knots(intervals: int) -> np.ndarray:
    inner = np.linspace(0.0, 1.0, int(intervals) + 1)
    return np.concatenate([np.zeros(DEGREE), inner, np.ones(DEGREE)])


@dataclass(frozen=True, eq=False)
class PhaseProfile:
    """x(s) = ṡ² [1/s²] as a cubic B-spline (``knots``, ``coefficients``) on s ∈ [0, 1], and the
    grid ``s`` its reference is built on."""

    knots: np.ndarray
    coefficients: np.ndarray
    s: np.ndarray
    internal: np.ndarray | None = None
    """(M, 3) λ at the grid points (``distribution="optimal"``), else None."""
    internal_wrench: np.ndarray | None = None
    """(M, 2, 3) F_int per arm (f_x, f_y, m) in the object frame [N, N, N m], or None."""

    def _spline(self, nu: int = 0) -> np.ndarray:
        from scipy.interpolate import BSpline

        sp = BSpline(self.knots, self.coefficients, DEGREE, extrapolate=True)
        return sp.derivative(nu)(self.s) if nu else sp(self.s)

    @property
    def sd(self) -> np.ndarray:
        """ṡ on the grid [1/s] (0 at both ends)."""
        x = np.maximum(self._spline(), 0.0)
        x[0] = x[-1] = 0.0
        return np.sqrt(x)

    @property
    def sdd(self) -> np.ndarray:
        """s̈ = x'/2 on the grid [1/s²]."""
        return 0.5 * self._spline(1)

    @property
    def segment_durations(self) -> np.ndarray:
        """(M-1,) Δt = ∫ ds / √x(s) over each grid segment [s], by 4-point Gauss-Legendre; on
        a segment ending at a rest point (x = 0 there, x ≈ x' (s - s_r)) in the variable u with
        s = s_r ± u², where the integrand 2u / √x is smooth."""
        from scipy.interpolate import BSpline

        spline = BSpline(self.knots, self.coefficients, DEGREE)
        s, sd = self.s, self.sd
        ds = np.diff(s)
        g, w = np.polynomial.legendre.leggauss(4)
        nodes = 0.5 * (s[:-1] + s[1:])[:, None] + 0.5 * ds[:, None] * g
        with np.errstate(divide="ignore", invalid="ignore"):
            h = 0.5 * ds * (spline(nodes) ** -0.5 @ w)
            for k, rest, sign in ((0, s[0], 1.0), (len(ds) - 1, s[-1], -1.0)):
                if (sd[k] if sign > 0 else sd[k + 1]) == 0.0:
                    r = np.sqrt(ds[k])
                    u = 0.5 * r * (1.0 + g)
                    h[k] = 0.5 * r * ((2.0 * u / np.sqrt(spline(rest + sign * u**2))) @ w)
        bad = ~(np.isfinite(h) & (h > 0))
        h[bad] = (2.0 * ds / (sd[:-1] + sd[1:]))[bad]  # constant-acceleration rule
        return h

    @property
    def duration(self) -> float:
        return float(np.sum(self.segment_durations))

    def reference(self, start: np.ndarray, goal: np.ndarray, kind: str = "topp") -> Trajectory:
        """z(t) along the straight path from ``start`` to ``goal``: quintic pieces per grid
        segment through (s, ṡ, s̈) (continuous acceleration), lasting the segment durations."""
        breaks, coefs = hermite_time_law(self.s, self.sd, self.sdd, self.segment_durations)
        return along_path(kind, start, goal, breaks, coefs)

    def to_dict(self) -> dict[str, object]:
        return {
            "degree": DEGREE,
            "knots": self.knots.tolist(),
            "coefficients": self.coefficients.tolist(),
            "grid_points": len(self.s),
        }


def _grasp_rows(
    closed_loop: ClosedLoop,
    s: np.ndarray,
    distribution: str,
    grasp: GraspLimits,
    dB: Any,
    B: Any,
) -> tuple[Any, np.ndarray]:
    """The grasp rows G v <= h of every grid point in the LP's variables (spline coefficients,
    then λ per point when ``distribution="optimal"``), grasp-major like the torque rows, with
    h tightened by the controller's ``GRASP_BACKOFF`` (of the object's weight for forces, of
    moment_max for the moment)."""
    from scipy import sparse

    from dualarm.control.grasp_rows import GRASP_BACKOFF
    from dualarm.plan.path.path_rows import _path_rows
    from dualarm.plan.path.path_samples import sample_path

    system = closed_loop.model
    p = sample_path(system, s)
    weight = max(system.body.mass * system.body.gravity, 1.0)
    tmax = np.broadcast_to(system.limits.tau_max, (len(s), 6))
    rows = _path_rows(p, distribution, tmax, -tmax, grasp, weight)
    keep = [r for r, lab in enumerate(rows.labels) if lab[0] == "grasp"]
    m = len(s)
    blocks, rhs = [], []
    for r, spec in zip(keep, rows.grasp, strict=True):
        d = spec.backoff(GRASP_BACKOFF * weight, GRASP_BACKOFF)  # the controller's back-off
        g = rows.G[:, r, :] * rows.scale[:, r, None]  # back to N / N m
        h = rows.h[:, r] * rows.scale[:, r] - d
        blk = sparse.diags(0.5 * g[:, 0]) @ dB + sparse.diags(g[:, 1]) @ B[:, : dB.shape[1]]
        if distribution == "optimal":
            cols = 3 * np.arange(m)[:, None] + np.arange(3)
            lam = sparse.csr_matrix(
                (g[:, 2:].ravel(), (np.repeat(np.arange(m), 3), cols.ravel())), shape=(m, 3 * m)
            )
            blk = sparse.hstack([blk, lam])
        blocks.append(blk)
        rhs.append(h)
    if not blocks:
        return sparse.csr_matrix((0, B.shape[1])), np.zeros(0)
    return sparse.vstack(blocks).tocsr(), np.concatenate(rhs)


class PathLP:
    """The LP of one scenario's path: coefficients and constraint rows built once, solved for
    any torque bounds along s.

    Parameters
    ----------
    closed_loop : its model (the controller's) gives the inverse dynamics
    weights : (grid,) positive weights of x in the objective; default 1
    distribution : "min_norm" (the paper's E⁺) or "optimal" (λ free at every grid point)
    grasp : optional limits on the contact wrenches (rows per grid point, see above)
    """

    def __init__(
        self,
        closed_loop: ClosedLoop,
        grid: int = GRID,
        intervals: int = INTERVALS,
        weights: np.ndarray | None = None,
        distribution: str = "min_norm",
        grasp: GraspLimits | None = None,
    ) -> None:
        from scipy import sparse
        from scipy.interpolate import BSpline

        if distribution not in ("min_norm", "optimal"):
            raise DualArmError(f"distribution must be min_norm or optimal, got {distribution!r}")
        self.distribution = distribution

        if int(grid) < 4 * int(intervals) or int(intervals) < 2:
            raise DualArmError(
                f"need intervals >= 2 and grid >= 4 x intervals, got {intervals}, {grid}"
            )
        sc = closed_loop.scenario
        self.start, self.goal = as_array(sc.task.start), as_array(sc.task.goal)
        self.limits = closed_loop.model.limits
        self.s = np.linspace(0.0, 1.0, int(grid))
        a, b, self.c, V = path_coefficients(closed_loop, self.s, check_limits=True)
        self.knots = _knots(intervals)
        n = len(self.knots) - DEGREE - 1
        basis = BSpline(self.knots, np.eye(n), DEGREE, extrapolate=True)
        Bd, dBd = basis(self.s), basis.derivative()(self.s)
        Bd[np.abs(Bd) < 1e-14] = 0.0
        dBd[np.abs(dBd) < 1e-12] = 0.0
        B, dB = sparse.csr_matrix(Bd), sparse.csr_matrix(dBd)
        rows = [sparse.diags(0.5 * a[:, j]) @ dB + sparse.diags(b[:, j]) @ B for j in range(6)]
        torque = sparse.vstack(rows).tocsr()  # (6 M, n): joint-major
        self._n = n
        self._basis: np.ndarray | None = None
        if distribution == "optimal":
            from dualarm.plan.path.distributed_path import internal_torque_map

            Mi, self._basis = internal_torque_map(closed_loop.model, self.s)
            m = len(self.s)
            r = (np.arange(6)[:, None, None] * m + np.arange(m)[None, :, None]).repeat(3, 2)
            c = np.broadcast_to(3 * np.arange(m)[None, :, None] + np.arange(3), r.shape)
            lam = sparse.csr_matrix(
                (np.moveaxis(Mi, 1, 0).ravel(), (r.ravel(), c.ravel())), shape=(6 * m, 3 * m)
            )
            torque = sparse.hstack([torque, lam]).tocsr()
            B = sparse.hstack([B, sparse.csr_matrix((m, 3 * m))]).tocsr()
        blocks = [torque, -torque, B]  # upper, lower, velocity rows
        self._grasp_rhs = np.zeros(0)
        if grasp is not None:
            G, self._grasp_rhs = _grasp_rows(closed_loop, self.s, distribution, grasp, dB, B)
            blocks.append(G)
        self._A = sparse.vstack(blocks).tocsr()
        grid_of_row = np.arange(self._A.shape[0]) % len(self.s)
        self._active = np.flatnonzero(grid_of_row % SUBSAMPLE == 0)
        self._xmax = velocity_x_max(V, self.limits.qd_max, 1e8)
        w = np.ones(len(self.s)) if weights is None else np.asarray(weights, dtype=float)
        self._objective = -(B.T @ w)
        self._bounds: list[tuple[float | None, float | None]] = [
            (0.0, 0.0),
            *[(0.0, None)] * (n - 2),
            (0.0, 0.0),
        ]
        if distribution == "optimal":
            self._bounds += [(None, None)] * (3 * len(self.s))

    def solve(self, upper: np.ndarray, lower: np.ndarray) -> PhaseProfile:
        """The profile under lower <= τ <= upper, (M, 6) each [N m] (or (6,)); InfeasibleError
        when no rest-to-rest profile of the spline meets them.

        Solved by constraint generation: the LP on every ``SUBSAMPLE``-th grid point's rows
        (plus the rows that bound an earlier solve), then the rows the answer violates are
        added and it is solved again, until it meets every row (the same optimum as the full
        LP, in a fraction of the time).
        """
        from scipy.optimize import linprog

        M = len(self.s)
        up = np.broadcast_to(np.asarray(upper, dtype=float), (M, 6))
        lo = np.broadcast_to(np.asarray(lower, dtype=float), (M, 6))
        rhs = np.concatenate(
            [(up - self.c).T.ravel(), (self.c - lo).T.ravel(), self._xmax, self._grasp_rhs]
        )
        active = self._active
        for _ in range(MAX_ROUNDS):
            res = linprog(
                self._objective,
                A_ub=self._A[active],
                b_ub=rhs[active],
                bounds=self._bounds,
                method="highs-ds",
            )
            if res.status != 0 or res.x is None:
                raise InfeasibleError(
                    f"no smooth rest-to-rest time law of the path meets the torque"
                    f"{', grasp' if len(self._grasp_rhs) else ''} and velocity limits "
                    f"(LP: {res.message})"
                )
            viol = self._A @ res.x - rhs
            bad = np.setdiff1d(np.flatnonzero(viol > 1e-9 * (1.0 + np.abs(rhs))), active)
            if len(bad) == 0:  # (rows already in: violated only within HiGHS's tolerance)
                break
            active = np.union1d(active, bad)
        else:
            raise InfeasibleError("the smooth time law's LP did not settle its constraints")
        self._active = active
        if self.distribution == "min_norm":
            prof = PhaseProfile(self.knots, np.maximum(res.x, 0.0), self.s)
        else:
            lam = res.x[self._n :].reshape(-1, 3)
            wrench = (self._basis @ lam[..., None])[..., 0].reshape(-1, 2, 3)
            prof = PhaseProfile(self.knots, np.maximum(res.x[: self._n], 0.0), self.s, lam, wrench)
        if not np.all(prof.sd[1:-1] > 0):
            raise InfeasibleError("the smooth time law stops inside the path (ṡ = 0)")
        return prof
