"""The straight path z(s) = z0 + s (zf - z0), s ∈ [0, 1], as toppra sees it: its torque
coefficients a(s), b(s), c(s) of τ = a s̈ + b ṡ² + c and velocity map V(s) of q̇ = V ṡ from the
compiled inverse dynamics, the toppra constraints built from them, the time-optimal ṡ(s), and the
static check (gravity alone within the torque limits). :mod:`dualarm.plan.path.toppra_bound` turns
the answer into the bound and re-checks it. Units: s, rad/s, N m.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.model.limits import Limits
from dualarm.plan.path.constraints.velocity_limit import velocity_x_max
from dualarm.scenario import Scenario, as_array
from dualarm.sim import ClosedLoop


class StraightPath:
    """z(s) = z0 + s Δ on [0, 1], as a toppra geometric path (3 dof)."""

    def __init__(self, z0: np.ndarray, delta: np.ndarray) -> None:
        self.z0 = z0
        self.delta = delta

    def __call__(self, s: float | np.ndarray, order: int = 0) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        if order == 0:
            return self.z0 + s[..., None] * self.delta
        if order == 1:
            return np.broadcast_to(self.delta, s.shape + (3,)).copy()
        return np.zeros(s.shape + (3,))

    @property
    def dof(self) -> int:
        return 3

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([0.0, 1.0])

    @property
    def waypoints(self) -> None:
        return None

    def eval(self, s: float | np.ndarray) -> np.ndarray:
        return self(s, 0)

    def evald(self, s: float | np.ndarray) -> np.ndarray:
        return self(s, 1)

    def evaldd(self, s: float | np.ndarray) -> np.ndarray:
        return self(s, 2)


def path_coefficients(
    closed_loop: ClosedLoop, s: np.ndarray, check_limits: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """a, b, c (N, 6) of τ = a s̈ + b ṡ² + c and V (N, 6) of q̇ = V ṡ on the straight path.

    ``check_limits`` raises UnreachableError where the path leaves the joint angle limits.
    """
    loop = closed_loop
    scenario = loop.scenario
    z0 = as_array(scenario.task.start)
    delta = as_array(scenario.task.goal) - z0
    s = np.asarray(s, dtype=float)
    z = z0 + s[:, None] * delta
    zero = np.zeros_like(z)
    dirn = np.broadcast_to(delta, z.shape)
    q, _, c = loop.inverse_dynamics(z, zero, zero)
    if check_limits:
        loop.model.check_joint_limits(z, q)
    _, _, tau_a = loop.inverse_dynamics(z, zero, dirn)
    _, V, tau_b = loop.inverse_dynamics(z, dirn, zero)
    return tau_a - c, tau_b - c, c, V


def toppra_constraints(
    s: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray, V: np.ndarray, limits: Limits
) -> list[Any]:
    """toppra constraints with precomputed (vectorised) coefficients on the grid ``s``."""
    from toppra.constraint import DiscretizationType, LinearConstraint
    from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

    tmax, vmax = limits.tau_max, limits.qd_max
    F = np.vstack([np.eye(6), -np.eye(6)])
    g = np.concatenate([tmax, tmax])

    class Torque(LinearConstraint):
        """a u + b x + c = τ, [I; -I] τ <= [τmax; τmax] (interpolation discretization)."""

        def __init__(self) -> None:
            super().__init__()
            self.dof = 3
            self.set_discretization_type(DiscretizationType.Interpolation)

        def compute_constraint_params(self, path: Any, gridpoints: np.ndarray) -> tuple:
            if len(gridpoints) != len(s) or not np.array_equal(gridpoints, s):
                raise DualArmError("toppra asked for coefficients on another grid")
            n = len(s)
            Fv = np.broadcast_to(F, (n,) + F.shape)
            gv = np.broadcast_to(g, (n, len(g)))
            return canlinear_colloc_to_interpolate(a, b, c, Fv, gv, None, None, s)

    class Velocity(LinearConstraint):
        """ṡ² <= min_j (v_max,j / |V_j(s)|)² at every grid point."""

        def __init__(self) -> None:
            super().__init__()
            self.dof = 3

        def compute_constraint_params(self, path: Any, gridpoints: np.ndarray) -> tuple:
            xmax = velocity_x_max(V, vmax, 1e16)  # ṡ capped at 1e8
            xbound = np.stack([np.zeros(len(s)), xmax], axis=1)
            return None, None, None, None, None, None, xbound

    return [Torque(), Velocity()]


def solve_parameterization(
    scenario: Scenario,
    s: np.ndarray,
    coeffs: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    limits: Limits,
) -> np.ndarray:
    """ṡ (N,) of the time-optimal rest-to-rest parameterization; InfeasibleError if none."""
    import toppra.algorithm as algo

    z0 = as_array(scenario.task.start)
    delta = as_array(scenario.task.goal) - z0
    constraints = toppra_constraints(s, *coeffs, limits)
    instance = algo.TOPPRA(
        constraints, StraightPath(z0, delta), gridpoints=s, solver_wrapper="seidel"
    )
    try:
        _, sd, _ = instance.compute_parameterization(0.0, 0.0)
    except Exception as exc:  # toppra's own failures: report them as ours
        raise InfeasibleError(f"toppra found no time-scaling of the path: {exc}") from exc
    code = instance.problem_data.return_code
    if sd is None or not np.all(np.isfinite(sd)) or code.name != "Ok":
        raise InfeasibleError(
            f"toppra found no time-scaling of the straight path under the torque and velocity "
            f"limits ({code.value})"
        )
    sd = np.asarray(sd, dtype=float)
    if np.any(sd[1:-1] <= 0.0):
        k = int(np.argmax(sd[1:-1] <= 0.0)) + 1
        raise InfeasibleError(
            f"the time-optimal path velocity vanishes at s = {s[k]:.4f}: the path cannot be "
            "traversed within the limits"
        )
    return sd


def static_check(s: np.ndarray, c: np.ndarray, tmax: np.ndarray) -> None:
    """InfeasibleError when holding the object still already exceeds a torque limit."""
    ratio = np.abs(c) / tmax
    if np.any(ratio >= 1.0):
        k, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
        raise InfeasibleError(
            f"no time-scaling is feasible: the static (gravity) torque of arm {j // 3 + 1} "
            f"joint {j % 3 + 1} at s = {s[k]:.4f} is {c[k, j]:.4g} N m, beyond the limit "
            f"{tmax[j]:g} N m"
        )
