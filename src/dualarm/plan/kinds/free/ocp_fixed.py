"""The free-path OCP at a fixed duration with a trade-off objective as its cost.

The ε-constraint form of the free kind's trade-off (DESIGN §14): T fixed by its bounds, the
cost ∫_0^T φ dt of :mod:`dualarm.plan.kinds.free.ocp_cost` (energy, losses or jerk on the
controller's model), every constraint row of the minimum-time NLP unchanged. The NLP reuses
the built :class:`~dualarm.plan.kinds.free.ocp_problem.FreePathProblem`'s decision vector,
constraints, Jacobian and the constraints' Hessian (its :class:`NlpParts`); only the objective
and its Hessian are new, so the minimum-time problem itself is untouched. The objective is

    f = w_c T Σ_m ω_m φ(w_m) + w_J ½ xᵀ Q x

(ω the Simpson weights of :func:`~dualarm.plan.kinds.free.ocp_cost.cost_points`, w_c =
1 / the initial guess's cost, ``p[6]``; w_J = ``REGULARISATION``, ``p[7]``, a small weight of
the normalised object jerk that keeps energy and losses from chattering where the cost is
flat). Units: s, N m.
"""

from __future__ import annotations

import time
from typing import Any

import casadi as ca
import numpy as np

from dualarm.errors import DualArmError
from dualarm.plan.kinds.free import ocp_layout as layout
from dualarm.plan.kinds.free.ocp_cost import ENERGY_SMOOTHING, cost_functions, cost_points
from dualarm.plan.kinds.free.ocp_problem import (
    IPOPT_OPTIONS,
    FreePathProblem,
    FreePathSolution,
)
from dualarm.sim import OBJECTIVES
from dualarm.trajectory.polynomial import Trajectory

REGULARISATION = {"energy": 1e-3, "losses": 1e-3, "jerk": 0.0}
"""w_J per objective: the weight of the normalised object jerk added to the cost."""


class FixedDurationOCP:
    """The cost NLP of one objective on a built :class:`FreePathProblem` (module docstring);
    :meth:`solve` per duration and torque limits."""

    def __init__(self, problem: FreePathProblem, objective: str) -> None:
        if objective not in OBJECTIVES:
            raise DualArmError(f"objective must be one of {', '.join(OBJECTIVES)}")
        t0 = time.perf_counter()
        self.problem, self.objective = problem, objective
        parts, N, nx = problem.parts, problem.intervals, problem.nx
        model = problem.closed_loop.model
        ks, ss, ws = cost_points(N)
        self.epsilon = ENERGY_SMOOTHING * self._power_scale() if objective == "energy" else 0.0
        value, hess = cost_functions(model, objective, N, self.epsilon)
        idx = layout.local_index(N, ks)
        M = len(ks)
        W = ca.reshape(parts.x[idx.T.ravel().tolist()], 13, M)
        consts = [ca.DM(ss).T, ca.DM(ws).T]
        cost = parts.x[0] * ca.sum2(value.map(M)(W, *consts))
        f = parts.p[6] * cost + parts.p[7] * 0.5 * ca.bilin(parts.Q, parts.x, parts.x)
        # T is fixed (its bounds): the Hessian in the free variables is T Σ ω ∇²φ (the rows
        # and columns of T, which IPOPT drops with the fixed variable, are left inexact)
        h_cost = parts.x[0] * layout.scatter_hessian(hess.map(M)(W, *consts), idx, nx)
        h_obj = parts.p[6] * h_cost + parts.p[7] * ca.DM(ca.triu(parts.Q))
        hess_lag = parts.hess_g + parts.lam_f * h_obj
        opts: dict[str, Any] = {
            "ipopt": IPOPT_OPTIONS,
            "print_time": False,
            "jac_g": ca.Function(
                "jac_g", [parts.x, parts.p], [parts.g, parts.jac], ["x", "p"], ["g", "jac_g_x"]
            ),
            "hess_lag": ca.Function(
                "hess_lag",
                [parts.x, parts.p, parts.lam_f, parts.lam_g],
                [hess_lag],
                ["x", "p", "lam_f", "lam_g"],
                ["hess_gamma_x_x"],
            ),
        }
        nlp = {"x": parts.x, "f": f, "g": parts.g, "p": parts.p}
        self.solver = ca.nlpsol(f"free_path_{objective}", "ipopt", nlp, opts)
        self._cost = ca.Function("cost", [parts.x], [cost])
        self.build_time = time.perf_counter() - t0

    def _power_scale(self) -> float:
        """The largest |τ_j q̇_j| [W] of the straight-path bound's motion (ε's scale)."""
        p = self.problem
        t = np.linspace(0.0, p.bound_duration, 201)
        _, qd, tau = p.closed_loop.inverse_dynamics(*p._bound_reference.evaluate(t))
        return max(float(np.max(np.abs(tau * qd))), 1e-6)

    def cost(self, x: np.ndarray) -> float:
        """The OCP's cost ∫ φ dt of a decision vector (the model's objective, smoothed)."""
        return float(self._cost(x))

    def initial_guess(self, reference: Trajectory, duration: float) -> np.ndarray:
        """The decision vector of ``reference`` stretched to ``duration``, sampled at the
        nodes (exact when it is a piecewise cubic on the same nodes, as a free answer is;
        z, z' and z'' in normalised time do not change with a stretch); the internal wrenches,
        where the NLP has them, from its own initial guess."""
        p = self.problem
        t = reference.t0 + p.u * reference.duration
        z, zd, zdd = reference.evaluate(t)
        T0 = reference.duration
        x = p.pack(float(duration), z, zd * T0, zdd * T0**2)
        return np.concatenate([x, p.x_guess[len(x) :]])

    def solve(
        self, duration: float, torque_max: np.ndarray, x0: np.ndarray
    ) -> tuple[FreePathSolution, float]:
        """The motion of ``duration`` [s] under ``torque_max`` (6,) [N m] with the smallest
        cost, from ``x0``; with the cost of ``x0`` (a reference for the weight w_c)."""
        p = self.problem
        lbx, ubx = p._bounds(float(duration))
        x0 = np.clip(np.asarray(x0, dtype=float), lbx, ubx)
        c0 = self.cost(x0)
        w_c = 1.0 / c0 if np.isfinite(c0) and c0 > 0 else 1.0
        par = np.concatenate([np.asarray(torque_max, float), [w_c, REGULARISATION[self.objective]]])
        t0 = time.perf_counter()
        res = self.solver(x0=x0, p=par, lbx=lbx, ubx=ubx, lbg=p.lbg, ubg=p.ubg)
        wall = time.perf_counter() - t0
        return p.wrap(res, self.solver.stats(), wall), c0
