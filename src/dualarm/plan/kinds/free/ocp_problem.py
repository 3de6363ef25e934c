"""The free-path minimum-time problem as one CasADi/IPOPT NLP, built once, solved many times.

Normalised time u = t / T ∈ [0, 1] on N equal intervals (h = 1 / N). The decision vector holds
the duration T [s] and, at the N + 1 nodes, the object pose z_k, its u-derivatives z'_k = T ż
and z''_k = T² z̈ (3 each). The third u-derivative is constant per interval,
j_k = (z''_{k+1} - z''_k) / h, so z(u) is exactly a cubic on each interval, and continuity of
z and z' gives the linear equalities

    z'_{k+1} = z'_k + h (z''_k + z''_{k+1}) / 2,
    z_{k+1} = z_k + h z'_k + h² (2 z''_k + z''_{k+1}) / 6.

Boundary: z_0 = start, z_N = goal, z' = z'' = 0 at both ends (rest to rest), as bounds. The
path constraints are evaluated at every inner node and at ``subpoints`` equally spaced points
inside every interval (on the exact cubic; constraints at the nodes alone overshoot between
them): the minimum-norm inverse dynamics τ(z, z'/T, z''/T²) / τmax ∈ [-1, 1] (τmax a
parameter, so reduced limits need no rebuild), q̇ / v_max ∈ [-1, 1], joint_min <= q <=
joint_max, and cos q_i2 inside :func:`dualarm.plan.kinds.free.ocp_model.reach_bounds`. The torque
map is :func:`dualarm.plan.kinds.free.ocp_model.point_function`.

With the optimal load distribution (the closed loop's ``distribution == "optimal"``,
docs/architecture.md *Load distribution and grasp limits*) the decision vector also holds, per
constraint point m, arm 1's internal wrench λ_m (3,) in the object frame [N, N, N m], and the
torque rows are (τ_mn + M(z) λ_m) / τmax ∈ [-1, 1] with M = J_Bᵀ N(θ)
(:func:`dualarm.plan.kinds.free.ocp_model.internal_map_function`): a motion is feasible iff some
internal wrench keeps every joint inside its limit at every point, which is what the
controller's minimax distribution then finds (its ratio is <= 1 wherever such a λ exists).
λ_m starts at the controller's own distribution of the initial guess. The ``min_norm`` NLP is
unchanged (no λ, the same rows). ``[grasp]`` limits with ``optimal`` are refused.

Objective w_T T / T_ref + w_J Σ_k h |j_k|² / J_ref, with the weights (w_T, w_J) a parameter:
(1, 0) is the minimum-time solve; (0, 1) with T fixed by its bounds the jerk-smoothing solve
that removes the chattering of the time-optimal answer (one solver object serves both).

Units: s, m, rad, rad/s, N m.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from dualarm.errors import DualArmError
from dualarm.plan.kinds.free import ocp_layout as layout
from dualarm.plan.kinds.free.ocp_compiled import compiled
from dualarm.plan.kinds.free.ocp_model import local_functions, reach_bounds
from dualarm.plan.path.path_checks import is_rest_to_rest
from dualarm.plan.path.toppra_bound import TimeOptimalBound, bound_on_loop
from dualarm.scenario import as_array
from dualarm.sim import ClosedLoop
from dualarm.trajectory.polynomial import Trajectory

DEFAULT_INTERVALS = 100
DEFAULT_SUBPOINTS = 1
"""Constraint points inside each interval besides the nodes: the midpoint (N = 100: the torque
overshoot between points is 1.7 % without it, 0.16 % with it, 0.14 % with two)."""
DEFAULT_SIN_MARGIN = 0.1

IPOPT_OPTIONS = {
    "print_level": 0,
    "sb": "yes",
    "max_iter": 1000,
    "mu_strategy": "adaptive",
    "tol": 1e-6,
    "acceptable_tol": 1e-5,
    "linear_solver": "mumps",
}
"""IPOPT settings of every solve (MUMPS is the linear solver casadi ships). The adaptive
barrier update converged in about 50 iterations wherever the monotone one sometimes needed
hundreds; tol 1e-6 instead of 1e-8 changes T* by 4e-8 relative and saves ~10 % of the
iterations."""

WARM_OPTIONS = {
    "warm_start_init_point": "yes",
    "warm_start_bound_push": 1e-6,
    "warm_start_slack_bound_push": 1e-6,
    "warm_start_mult_bound_push": 1e-6,
    "mu_init": 1e-6,
}
"""Extra IPOPT settings of a solve that starts from a previous solution's multipliers."""

DURATION_RANGE = (0.05, 20.0)
"""Bounds on T in units of the straight-path bound (keeps IPOPT from running off)."""


def internal_wrench_free(closed_loop: ClosedLoop) -> bool:
    """Whether the NLP carries the internal wrench λ per constraint point: the closed loop's
    controller runs the optimal load distribution (``[controller] load_distribution =
    "optimal"``, docs/architecture.md). DualArmError with ``[grasp]`` limits as well: their
    rows are not in this NLP (the topp kind plans them)."""
    dist = closed_loop.distribution
    if dist == "min_norm":
        return False
    if dist != "optimal":
        raise DualArmError(f"the free-path planner knows no load distribution {dist!r}")
    if closed_loop.grasp is not None:
        raise DualArmError(
            "the free kind does not plan [grasp] limits with load_distribution = optimal "
            "(use the topp kind, or drop [grasp])"
        )
    return True


@dataclass(frozen=True, eq=False)
class NlpParts:
    """The symbolic pieces of the built NLP that another objective can reuse
    (:mod:`dualarm.plan.kinds.free.ocp_fixed`): the decision vector ``x``, the parameter ``p``
    (τmax (6), w_T, w_J), the constraints ``g`` and their Jacobian ``jac``, the constraints'
    part of the Lagrangian's upper-triangular Hessian ``hess_g`` (in ``lam_g``), the objective
    multiplier ``lam_f`` and the jerk matrix ``Q`` (½ xᵀ Q x = h Σ |j|² / J_ref)."""

    x: ca.MX
    p: ca.MX
    g: ca.MX
    jac: ca.MX
    hess_g: ca.MX
    lam_f: ca.MX
    lam_g: ca.MX
    Q: ca.DM


@dataclass(frozen=True, eq=False)
class FreePathSolution:
    """One IPOPT answer: duration T [s], nodes u (N+1,), z, z' = T ż, z'' = T² z̈ (N+1, 3),
    the raw decision vector ``x`` and multipliers (for warm starts), IPOPT's status text,
    iterations, wall time [s] and whether IPOPT reported success."""

    duration: float
    u: np.ndarray
    z: np.ndarray
    z1: np.ndarray
    z2: np.ndarray
    x: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray
    status: str
    iterations: int
    wall_time: float
    success: bool
    internal: np.ndarray | None = None
    """(M, 3) λ at the constraint points (the optimal load distribution), else None."""

    def trajectory(self, kind: str = "free") -> Trajectory:
        """z(t) as a piecewise-cubic Trajectory, exactly the solver's cubic on each interval.

        On interval k (t_k = u_k T, length δ = T / N): z = z_k + ż_k τ + z̈_k τ²/2 + jerk τ³/6
        with ż = z'/T, z̈ = z''/T², jerk = (z''_{k+1} - z''_k) / (h T³).
        """
        T = self.duration
        h = float(self.u[1] - self.u[0])
        zd = self.z1[:-1] / T
        zdd = self.z2[:-1] / T**2
        jerk = np.diff(self.z2, axis=0) / (h * T**3)
        coefs = np.stack([self.z[:-1], zd, 0.5 * zdd, jerk / 6.0], axis=-1)
        breaks = self.u * T
        breaks[-1] = T
        return Trajectory(kind, breaks, coefs)


class FreePathProblem:
    """The NLP of one scenario and interval count, built once; :meth:`solve` per torque limit.

    Parameters
    ----------
    closed_loop : the scenario's :class:`~dualarm.sim.ClosedLoop` (its ``model`` is the
        controller's model, whose torque map the NLP uses)
    intervals : N, equal intervals in time
    subpoints : constraint points inside each interval besides the nodes (1: the midpoint)
    sin_margin : smallest |sin q_i2| allowed (distance from the stretched/folded singularity)
    bound : the straight path's time-optimal bound when the caller has it (else computed
        with :func:`~dualarm.plan.path.toppra_bound.time_optimal_bound`): its motion sampled at the
        nodes is the initial guess (near-feasible: only the continuity of z'' is new), its
        duration scales the time objective and is the comparison the planner reports

    Raises
    ------
    DualArmError : bad sizes, a task that is not rest-to-rest or has no motion, ``[grasp]``
        limits with the optimal load distribution (:func:`internal_wrench_free`);
    UnreachableError : the straight path (the unwrapping reference) leaves the workspace.
    """

    def __init__(
        self,
        closed_loop: ClosedLoop,
        intervals: int = DEFAULT_INTERVALS,
        *,
        subpoints: int = DEFAULT_SUBPOINTS,
        sin_margin: float = DEFAULT_SIN_MARGIN,
        bound: TimeOptimalBound | None = None,
    ) -> None:
        if int(intervals) < 4 or int(subpoints) < 0:
            raise DualArmError(
                f"need intervals >= 4 and subpoints >= 0, got {intervals}, {subpoints}"
            )
        if not 0.0 < float(sin_margin) < 1.0:
            raise DualArmError(f"sin_margin must lie in (0, 1), got {sin_margin}")
        sc = closed_loop.scenario
        if not is_rest_to_rest(sc):
            raise DualArmError(
                "the free-path planner needs a rest-to-rest task "
                "(zero boundary velocities and accelerations)"
            )
        self.z0 = as_array(sc.task.start)
        self.zf = as_array(sc.task.goal)
        if not np.any(self.zf - self.z0):
            raise DualArmError("the task's start and goal coincide: there is no motion to plan")
        self.internal = internal_wrench_free(closed_loop)
        t0 = time.perf_counter()
        if bound is None:
            bound = bound_on_loop(sc, closed_loop)
        self.bound_duration = float(bound.duration)
        self._bound_reference = bound.reference()
        self.closed_loop = closed_loop
        self.intervals = N = int(intervals)
        self.subpoints = int(subpoints)
        self.sin_margin = float(sin_margin)
        self.u = np.linspace(0.0, 1.0, N + 1)
        self._build()
        self.build_time = time.perf_counter() - t0

    # ---- construction -----------------------------------------------------------------------
    def _build(self) -> None:
        N = self.intervals
        model = self.closed_loop.model
        ks, ss = layout.eval_points(N, self.subpoints)
        self.n_points = M = len(ks)
        self.nx = nx = layout.size(N) + (3 * M if self.internal else 0)
        x = ca.MX.sym("x", nx)
        p = ca.MX.sym("p", 8)  # τmax (6), w_T, w_J
        self.eval_u = (ks + ss) / N
        zg, _, _ = self._bound_reference.evaluate(self.eval_u * self.bound_duration)
        q_ref = model.joint_angles(zg).T  # unwrapped by continuity along the straight path
        self.x_guess = self._sample_bound()
        if self.internal:
            self.x_guess = np.concatenate([self.x_guess, self._internal_guess().ravel()])
            idx = layout.internal_index(N, ks)
        else:
            idx = layout.local_index(N, ks)
        f_row, f_jac, f_hess = local_functions(model, self.sin_margin, N, internal=self.internal)
        # the row stays symbolic (CasADi differentiates g); its derivatives evaluate compiled
        f_jac, f_hess = compiled(f_jac), compiled(f_hess)
        W = ca.reshape(x[idx.T.ravel().tolist()], idx.shape[0], M)
        consts: list[ca.DM | ca.MX] = [ca.DM(ss).T, ca.DM(q_ref), ca.repmat(p[:6], 1, M)]
        A_eq = layout.pad_columns(layout.continuity_matrix(N), nx)
        g = ca.vertcat(ca.mtimes(ca.DM(A_eq), x), ca.vec(f_row.map(M)(W, *consts)))
        # ½ xᵀ Q x = h Σ |j|² / J_ref
        Q = layout.pad_square(layout.jerk_matrix(N), nx) / self._jerk_ref()
        f = p[6] * x[0] / self.bound_duration + p[7] * 0.5 * ca.bilin(ca.DM(Q), x, x)
        # Jacobian and Hessian of the Lagrangian assembled from the points' small blocks
        jac = ca.vertcat(ca.DM(A_eq), layout.scatter_jacobian(f_jac.map(M)(W, *consts), idx, nx))
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g.shape[0])
        lam_pts = ca.reshape(lam_g[A_eq.shape[0] :], layout.ROW, M)
        hess_g = layout.scatter_hessian(f_hess.map(M)(W, *consts, lam_pts), idx, nx)
        hess = hess_g + lam_f * p[7] * ca.DM(ca.triu(ca.DM(Q)))
        self.parts = NlpParts(x, p, g, jac, hess_g, lam_f, lam_g, Q)
        opts: dict[str, Any] = {
            "ipopt": IPOPT_OPTIONS,
            "print_time": False,
            "jac_g": ca.Function("jac_g", [x, p], [g, jac], ["x", "p"], ["g", "jac_g_x"]),
            "hess_lag": ca.Function(
                "hess_lag",
                [x, p, lam_f, lam_g],
                [hess],
                ["x", "p", "lam_f", "lam_g"],
                ["hess_gamma_x_x"],
            ),
        }
        self.nlp = {"x": x, "f": f, "g": g, "p": p}
        self.solver = ca.nlpsol("free_path", "ipopt", self.nlp, opts)
        warm = dict(opts, ipopt={**IPOPT_OPTIONS, **WARM_OPTIONS})
        self.solver_warm = ca.nlpsol("free_path_warm", "ipopt", self.nlp, warm)
        vmax = model.limits.qd_max
        lo_c, hi_c = reach_bounds(model, self.sin_margin)
        lo_pt = np.concatenate([-np.ones(6), -vmax, model.limits.q_min, lo_c])
        hi_pt = np.concatenate([np.ones(6), vmax, model.limits.q_max, hi_c])
        self.lbg = np.concatenate([np.zeros(A_eq.shape[0]), np.tile(lo_pt, M)])
        self.ubg = np.concatenate([np.zeros(A_eq.shape[0]), np.tile(hi_pt, M)])

    def _sample_bound(self) -> np.ndarray:
        """The straight-path bound's motion at the nodes as a decision vector."""
        T = self.bound_duration
        z, zd, zdd = self._bound_reference.evaluate(self.u * T)
        return self.pack(T, z, zd * T, zdd * T**2)

    def _internal_guess(self) -> np.ndarray:
        """(M, 3) λ at the constraint points of the initial guess: the controller's own
        minimax distribution (:func:`~dualarm.control.distribution.plan_internal_wrench`) of
        the straight-path bound's motion there; λ is arm 1's part of that internal wrench
        (the object frame; :func:`~dualarm.plan.path.path_samples.internal_wrench_basis`)."""
        from dualarm.control.distribution import plan_internal_wrench

        z, zd, zdd = self._bound_reference.evaluate(self.eval_u * self.bound_duration)
        q, _, tau0 = self.closed_loop.inverse_dynamics(z, zd, zdd)
        return plan_internal_wrench(self.closed_loop.model, z, zd, zdd, q, tau0)[:, :3]

    def _jerk_ref(self) -> float:
        """Σ h |j|² of the initial guess (scale of the smoothing objective)."""
        h = 1.0 / self.intervals
        off = layout.offsets(self.intervals)[2]
        z2 = self.x_guess[off : layout.size(self.intervals)].reshape(-1, 3)
        return float(h * np.sum((np.diff(z2, axis=0) / h) ** 2))

    def pack(self, duration: float, z: np.ndarray, z1: np.ndarray, z2: np.ndarray) -> np.ndarray:
        """The decision vector of a duration and node values z, z', z'' (N+1, 3) each."""
        return np.concatenate([[duration], z.ravel("C"), z1.ravel("C"), z2.ravel("C")])

    def _bounds(self, duration: float | None) -> tuple[np.ndarray, np.ndarray]:
        N = self.intervals
        lbx = np.full(self.nx, -np.inf)
        ubx = np.full(self.nx, np.inf)
        if duration is None:
            lbx[0], ubx[0] = (
                DURATION_RANGE[0] * self.bound_duration,
                DURATION_RANGE[1] * self.bound_duration,
            )
        else:
            lbx[0] = ubx[0] = float(duration)
        ends = [(self.z0, self.zf), (0.0, 0.0), (0.0, 0.0)]
        for off, (a, b) in zip(layout.offsets(N), ends, strict=True):
            for idx, val in ((0, a), (N, b)):
                sl = slice(off + 3 * idx, off + 3 * idx + 3)
                lbx[sl] = ubx[sl] = val
        return lbx, ubx

    def solve(
        self,
        torque_max: np.ndarray,
        *,
        x0: np.ndarray | None = None,
        duration: float | None = None,
        warm_start: FreePathSolution | None = None,
        multipliers: bool = False,
    ) -> FreePathSolution:
        """Minimum time (``duration`` None) or, with ``duration`` fixed, minimum jerk.

        x0 : initial decision vector (default: ``warm_start``'s, else ``x_guess``, the
            straight-path bound's motion)
        warm_start : a previous solution to start from
        multipliers : start from ``warm_start``'s multipliers too (IPOPT's warm start: for a
            re-solve of the same objective with slightly changed limits)
        """
        tmax = np.asarray(torque_max, dtype=float)
        weights = [1.0, 0.0] if duration is None else [0.0, 1.0]
        lbx, ubx = self._bounds(duration)
        if x0 is None:
            x0 = warm_start.x.copy() if warm_start is not None else self.x_guess.copy()
        x0 = np.clip(x0, lbx, ubx)
        args = dict(
            x0=x0, p=np.concatenate([tmax, weights]), lbx=lbx, ubx=ubx, lbg=self.lbg, ubg=self.ubg
        )
        solver = self.solver
        if multipliers and warm_start is not None:
            solver = self.solver_warm
            args.update(lam_x0=warm_start.lam_x, lam_g0=warm_start.lam_g)
        t0 = time.perf_counter()
        res = solver(**args)
        wall = time.perf_counter() - t0
        return self.wrap(res, solver.stats(), wall)

    def wrap(self, res: dict, stats: dict, wall: float) -> FreePathSolution:
        """A :class:`FreePathSolution` of an IPOPT result ``res``, its ``stats`` and wall
        time [s] (of this NLP or of another objective on the same decision vector)."""
        xs = np.asarray(res["x"]).ravel()
        N = self.intervals
        blocks = xs[1 : layout.size(N)].reshape(3, N + 1, 3)
        return FreePathSolution(
            duration=float(xs[0]),
            u=self.u.copy(),
            z=blocks[0],
            z1=blocks[1],
            z2=blocks[2],
            x=xs,
            lam_g=np.asarray(res["lam_g"]).ravel(),
            lam_x=np.asarray(res["lam_x"]).ravel(),
            status=str(stats.get("return_status", "")),
            iterations=int(stats.get("iter_count", -1)),
            wall_time=wall,
            success=bool(stats.get("success", False)),
            internal=xs[layout.size(N) :].reshape(-1, 3) if self.internal else None,
        )
