"""The time-optimal motion along the straight path with the internal wrench free (TOPP-RA).

**Time-optimal parametrisation** (:func:`distributed_time_optimal`): TOPP-RA (reachability
analysis, as toppra) with the *collocation* discretisation: the constraints of grid point i
hold at (u_i, x_i, λ_i), x_{i+1} = x_i + 2 Δs u_i. Backward, the controllable sets
K_i = [x_min, x_max] (one small LP per point over (u, x, λ), scipy HiGHS; the lower end is 0
without an LP wherever the object can be held still there); forward, greedy: the largest u_i
that keeps x_{i+1} in K_{i+1} (an LP, skipped where the profile rides the upper end of K, the
backward LP's answer being that u). Rest to rest: x_0 = x_N = 0. The duration is
T = Σ 2 Δs / (√x_i + √x_{i+1}). Finally one block-separable LP chooses, at the planned
(u_i, x_i), the λ_i that maximises the smallest normalised slack of the point's limits (the
most central distribution; at binding points that slack is 0).

Units (SI; DESIGN.md §13, docs/architecture.md): s [1], t and T [s], x = ṡ² and u = s̈ [1/s²],
τ [N m], q̇ [rad/s], forces [N], moments [N m]; λ mixes N and N m as arm 1's wrench does.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.model.system import DualArmSystem
from dualarm.plan.path.constraints import limit_arrays
from dualarm.plan.path.path_rows import (
    BIND_TOL,
    GraspLimits,
    _block_lp,
    _check_distribution,
    _linprog,
    _path_rows,
    _Rows,
    _unit,
)
from dualarm.plan.path.path_samples import X_CAP, PathSamples, sample_path
from dualarm.scenario import Scenario, as_array, as_scenario

__all__ = ["INTERVALS", "DistributedProfile", "distributed_time_optimal"]

INTERVALS = 400
"""Default grid intervals in s (the independent reference of NOTES.md uses 400)."""


# ---------------------------------------------------------------------------------- results
@dataclass(frozen=True, eq=False)
class DistributedProfile:
    """The time-optimal rest-to-rest parametrisation of the straight path (TOPP-RA,
    collocation) with the given load distribution.

    Attributes
    ----------
    distribution : "min_norm" or "optimal"; scheme : "collocation"
    s : (n,) grid; x : (n,) ṡ² [1/s²]; u : (n,) s̈ [1/s²] (u_i = (x_{i+1} - x_i) / (2 Δs) on
        segment i; the last one is the arrival acceleration chosen at s = 1)
    lam : (n, 3) λ (arm 1's internal wrench in the object frame) [N, N, N m]
    internal_object, internal_base : (n, 2, 3) F_int per arm (f_x, f_y, m) in the object frame
        (turn it with the object) and in the base frame [N, N, N m]
    duration : T = Σ 2 Δs / (√x_i + √x_{i+1}) [s]
    tau : (n, 6) τ = a u + b x + c + M λ [N m]; qd : (n, 6) [rad/s]
    wrench : (n, 6) contact wrenches F = E⁺ F_z + F_int in the base frame [N, N, N m]
    contact : (n, 2, 3) the same in each arm's contact frame (normal f, tangent t, moment m)
    slack : (n,) smallest normalised slack of the point's torque and grasp limits
    binding : (n,) the limits that bind at each point ("" where none), e.g.
        "torque of arm 1 joint 1 (upper limit)", "joint velocity"
    controllable : (n, 2) the controllable sets K_i = [x_min, x_max] of the backward pass
    lp_solves : LPs solved; wall_time [s]
    """

    distribution: str
    scheme: str
    s: np.ndarray
    x: np.ndarray
    u: np.ndarray
    lam: np.ndarray
    internal_object: np.ndarray
    internal_base: np.ndarray
    duration: float
    tau: np.ndarray
    qd: np.ndarray
    wrench: np.ndarray
    contact: np.ndarray
    slack: np.ndarray
    binding: tuple[str, ...]
    controllable: np.ndarray
    lp_solves: int
    wall_time: float
    grasp: GraspLimits | None = None
    samples: PathSamples | None = field(default=None, repr=False)

    @property
    def sd(self) -> np.ndarray:
        """ṡ [1/s] on the grid."""
        return np.sqrt(np.maximum(self.x, 0.0))

    @property
    def breaks(self) -> np.ndarray:
        """(n,) times [s] at which the motion passes the grid points."""
        sd = self.sd
        dt = 2.0 * np.diff(self.s) / (sd[:-1] + sd[1:])
        return np.concatenate([[0.0], np.cumsum(dt)])

    def to_dict(self) -> dict[str, Any]:
        kinds: dict[str, int] = {}
        for b in self.binding:
            for part in filter(None, b.split("; ")):
                kinds[part] = kinds.get(part, 0) + 1
        return {
            "distribution": self.distribution,
            "scheme": self.scheme,
            "duration": self.duration,
            "grid_points": len(self.s),
            "max_internal_force": float(np.abs(self.internal_object[..., :2]).max()),
            "max_internal_moment": float(np.abs(self.internal_object[..., 2]).max()),
            "binding_points": kinds,
            "lp_solves": self.lp_solves,
            "wall_time": self.wall_time,
        }


# ------------------------------------------------------------------------------- TOPP-RA
class _Stages:
    """The per-point LPs of TOPP-RA over v = (u, x[, λ])."""

    def __init__(self, rows: _Rows, xv: np.ndarray, ds: np.ndarray, s: np.ndarray) -> None:
        self.rows, self.xv, self.ds, self.s = rows, xv, ds, s
        self.k = rows.G.shape[2]
        self.solves = 0

    def solve(
        self,
        i: int,
        objective: np.ndarray,
        xb: tuple[float, float],
        nxt: tuple[float, float] | None,
    ) -> Any:
        G, h = self.rows.G[i], self.rows.h[i]
        if nxt is not None:
            tr = np.zeros((2, self.k))
            tr[0, 0], tr[0, 1] = 2.0 * self.ds[i], 1.0
            tr[1] = -tr[0]
            G = np.vstack([G, tr])
            h = np.concatenate([h, [nxt[1], -nxt[0]]])
        bounds = [(None, None), xb] + [(None, None)] * (self.k - 2)
        self.solves += 1
        return _linprog(objective, G, h, bounds)

    def diagnose(self, i: int, xb: tuple[float, float], nxt: tuple[float, float] | None) -> str:
        """Why point i has no feasible state: an elastic LP (min t with the limits of one group
        relaxed by t, normalised; the grasp limits first, then the torques, then all) and the
        limits its certificate names (nonzero duals), with their excess at its answer."""
        G, h, R = self.rows.G[i], self.rows.h[i], self.rows.G.shape[1]
        kinds = np.array([lab[0] for lab in self.rows.labels])
        groups = [kinds == "grasp", kinds == "torque", np.ones(R, dtype=bool)]
        for relax in groups:
            if not np.any(relax):
                continue
            A = np.hstack([G, -relax[:, None].astype(float)])
            b = h
            if nxt is not None:
                tr = np.zeros((2, self.k + 1))
                tr[0, 0], tr[0, 1] = 2.0 * self.ds[i], 1.0
                tr[1] = -tr[0]
                A = np.vstack([A, tr])
                b = np.concatenate([h, [nxt[1], -nxt[0]]])
            c = np.zeros(self.k + 1)
            c[-1] = 1.0
            bounds = [(None, None), xb] + [(None, None)] * (self.k - 2) + [(0.0, None)]
            res = _linprog(c, A, b, bounds)
            if res.status == 0 and res.x is not None:
                break
        else:
            return f"at s = {self.s[i]:.4f} no state meets the limits"
        v = res.x[:-1]
        excess = (G @ v - h) * self.rows.scale[i]
        duals = -np.asarray(res.ineqlin.marginals)[:R]
        order = [int(r) for r in np.argsort(-duals) if duals[r] > 1e-9 and relax[r]][:4]
        if not order:
            order = [int(np.argmax(np.where(relax, G @ v - h, -np.inf)))]
        parts = []
        for r in order:
            parts.append(f"{self.rows.label(r)} exceeded by {excess[r]:.4g} {_unit(self.rows, r)}")
        state = "at rest (ṡ = 0)" if xb[1] == 0.0 else "for every ṡ"
        return f"at s = {self.s[i]:.4f} {state}, at best: " + "; ".join(parts)


def _hold_still(rows: _Rows) -> np.ndarray:
    """(n,) True where (u, x) = (0, 0) is feasible for some λ (the object held still)."""
    G, h = rows.G, rows.h
    n, R, k = G.shape
    if k == 2:
        return np.all(h >= 0.0, axis=1)
    A = np.concatenate([G[:, :, 2:], -np.ones((n, R, 1))], axis=2)
    c = np.zeros((n, k - 1))
    c[:, -1] = 1.0
    lo = np.full((n, k - 1), -np.inf)
    lo[:, -1] = 0.0
    v, _ = _block_lp(A, h, c, lo, np.full((n, k - 1), np.inf))
    if v is None:
        return np.zeros(n, dtype=bool)
    return v[:, -1] <= 1e-12


def distributed_time_optimal(
    scenario: Scenario | str,
    distribution: str = "optimal",
    grasp: GraspLimits | None = None,
    intervals: int = INTERVALS,
    *,
    upper: np.ndarray | None = None,
    lower: np.ndarray | None = None,
    system: DualArmSystem | None = None,
) -> DistributedProfile:
    """The time-optimal rest-to-rest motion along the straight path (TOPP-RA, collocation)
    with the minimum-norm (λ = 0) or the optimal (λ free) load distribution.

    Parameters
    ----------
    distribution : "min_norm" (the paper's E⁺, eq. 4, 8) or "optimal" (F = E⁺ F_z + F_int)
    grasp : optional limits on the contact wrenches (DESIGN.md §13)
    intervals : grid intervals in s (>= 2)
    upper, lower : torque limits (6,) or (intervals + 1, 6) [N m] (default ±τmax of eq. 19)
    system : the scenario's numpy model when the caller already built it

    Raises
    ------
    InfeasibleError : no rest-to-rest motion meets the limits; the message names the grid
        point s, the arm and the limit components that cannot be met together.
    UnreachableError : the path leaves the workspace or the joint limits.
    DualArmError : bad arguments.
    """
    t0 = time.perf_counter()
    _check_distribution(distribution)
    if int(intervals) != intervals or int(intervals) < 2:
        raise DualArmError(f"intervals must be an integer >= 2, got {intervals!r}")
    scenario = as_scenario(scenario)
    system = system if system is not None else DualArmSystem(scenario)
    if system.scenario.task != scenario.task:
        raise DualArmError("system was built for another task")
    n = int(intervals) + 1
    s = np.linspace(0.0, 1.0, n)
    if np.array_equal(as_array(scenario.task.start), as_array(scenario.task.goal)):
        raise DualArmError("the task's goal equals its start: there is no motion to time")
    p = sample_path(system, s)
    up, lo = limit_arrays(n, system.limits.tau_max, upper, lower)
    weight = system.body.mass * system.body.gravity
    rows = _path_rows(p, distribution, up, lo, grasp, max(weight, 1.0))
    ds = np.diff(s)
    st = _Stages(rows, p.x_velocity, ds, s)
    k = st.k
    e_x = np.zeros(k)
    e_x[1] = 1.0
    e_u = np.zeros(k)
    e_u[0] = 1.0
    hold = _hold_still(rows)
    name = "minimum-norm" if distribution == "min_norm" else "optimal"

    def fail(i: int, xb: tuple[float, float], nxt: tuple[float, float] | None) -> None:
        raise InfeasibleError(
            f"no rest-to-rest motion along the straight path meets the limits with the {name} "
            f"load distribution: {st.diagnose(i, xb, nxt)}"
        )

    # backward: controllable sets
    K = np.zeros((n, 2))
    best = np.full((n, k), np.nan)
    res = st.solve(n - 1, -e_x, (0.0, 0.0), None)
    if res.status != 0:
        fail(n - 1, (0.0, 0.0), None)
    best[n - 1] = res.x
    for i in range(n - 2, -1, -1):
        xb = (0.0, float(p.x_velocity[i])) if i > 0 else (0.0, 0.0)
        nxt = (float(K[i + 1, 0]), float(K[i + 1, 1]))
        res = st.solve(i, -e_x, xb, nxt)
        if res.status != 0 or res.x is None:
            fail(i, xb, nxt)
        xmax = min(float(res.x[1]), xb[1])
        if K[i + 1, 0] == 0.0 and hold[i]:
            xmin = 0.0
        else:
            r2 = st.solve(i, e_x, xb, nxt)
            xmin = max(float(r2.x[1]), 0.0) if r2.status == 0 else 0.0
        K[i] = (xmin, max(xmax, xmin))
        best[i] = res.x
    # forward: greedy
    x = np.zeros(n)
    u = np.zeros(n)
    for i in range(n - 1):
        lo_n, hi_n = float(K[i + 1, 0]), float(K[i + 1, 1])
        b = best[i]
        riding = (
            x[i] == K[i, 1]
            and b[1] >= x[i] * (1 - 1e-12)
            and (b[1] + 2.0 * ds[i] * b[0] >= hi_n - 1e-9 * (1.0 + hi_n))
        )
        if riding:
            x_next = hi_n
        else:
            res = st.solve(i, -e_u, (x[i], x[i]), (lo_n, hi_n))
            if res.status != 0 or res.x is None:
                raise InfeasibleError(
                    f"TOPP-RA forward pass: no admissible acceleration at s = {s[i]:.4f} from "
                    f"ṡ² = {x[i]:.6g} (numerical trouble; try another grid)"
                )
            x_next = min(max(x[i] + 2.0 * ds[i] * float(res.x[0]), lo_n), hi_n)
        x[i + 1] = x_next
        u[i] = (x[i + 1] - x[i]) / (2.0 * ds[i])
    x[-1] = 0.0
    u[-1] = u[-2]
    if np.any(x[1:-1] <= 0.0):
        kk = int(np.argmax(x[1:-1] <= 0.0)) + 1
        raise InfeasibleError(
            f"the time-optimal path velocity vanishes at s = {s[kk]:.4f}: the path cannot be "
            "traversed within the limits"
        )
    lam, u[-1] = _central(rows, u, x)
    return _profile(p, system, rows, distribution, grasp, x, u, lam, K, st.solves + 2, t0)


def _central(rows: _Rows, u: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, float]:
    """λ (n, 3) maximising each point's smallest normalised slack at the planned (u, x) (the
    last point's arrival u free), by block-separable LPs; returns (λ, u_last)."""
    G, h = rows.G, rows.h
    n, R, k = G.shape
    # variables per point: [u (last point only), λ (optimal only), t]
    cols = [G[:, :, :1]] + ([G[:, :, 2:]] if k > 2 else []) + [np.ones((n, R, 1))]
    A = np.concatenate(cols, axis=2)
    b = h - G[:, :, 1] * x[:, None]
    b[:-1] -= G[:-1, :, 0] * u[:-1, None]
    A[:-1, :, 0] = 0.0
    m = A.shape[2]
    c = np.zeros((n, m))
    c[:, -1] = -1.0
    lo = np.full((n, m), -np.inf)
    hi = np.full((n, m), np.inf)
    lo[:-1, 0] = hi[:-1, 0] = 0.0
    hi[:, -1] = 1.0
    v, res = _block_lp(A, b, c, lo, hi)
    if v is None:
        raise DualArmError(f"internal inconsistency: the distribution LP failed ({res.message})")
    lam = v[:, 1:4] if k > 2 else np.zeros((n, 3))
    return lam, float(v[-1, 0])


def _profile(
    p: PathSamples,
    system: DualArmSystem,
    rows: _Rows,
    distribution: str,
    grasp: GraspLimits | None,
    x: np.ndarray,
    u: np.ndarray,
    lam: np.ndarray,
    K: np.ndarray,
    solves: int,
    t0: float,
) -> DistributedProfile:
    tau = p.a * u[:, None] + p.b * x[:, None] + p.c + (p.M @ lam[..., None])[..., 0]
    f_obj = (p.basis @ lam[..., None])[..., 0]
    f_base = (p.rotation @ f_obj[..., None])[..., 0]
    wrench = p.wrench_a * u[:, None] + p.wrench_b * x[:, None] + p.wrench_c + f_base
    contact = system.contact_frame_wrenches(p.z, wrench)
    v = np.concatenate([u[:, None], x[:, None]] + ([lam] if rows.G.shape[2] > 2 else []), axis=1)
    norm_slack = rows.h - (rows.G @ v[..., None])[..., 0]
    xv = p.x_velocity
    binding = []
    for i in range(len(p.s)):
        names = [rows.label(int(r)) for r in np.flatnonzero(norm_slack[i] <= BIND_TOL)]
        if xv[i] < X_CAP and x[i] >= xv[i] * (1.0 - BIND_TOL):
            names.append("joint velocity")
        binding.append("; ".join(names))
    sd = np.sqrt(np.maximum(x, 0.0))
    T = float(np.sum(2.0 * np.diff(p.s) / (sd[:-1] + sd[1:])))
    return DistributedProfile(
        distribution=distribution,
        scheme="collocation",
        s=p.s,
        x=x,
        u=u,
        lam=lam,
        internal_object=f_obj.reshape(-1, 2, 3),
        internal_base=f_base.reshape(-1, 2, 3),
        duration=T,
        tau=tau,
        qd=p.V * sd[:, None],
        wrench=wrench,
        contact=contact,
        slack=np.min(norm_slack, axis=1),
        binding=tuple(binding),
        controllable=K,
        lp_solves=solves,
        wall_time=time.perf_counter() - t0,
        grasp=grasp,
        samples=p,
    )
