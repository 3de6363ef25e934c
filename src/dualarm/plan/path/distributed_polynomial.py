"""The exact optimum of a polynomial time law along the straight path with the internal wrench free.

**Polynomial kinds** (:func:`distributed_polynomial_optimum`): rest to rest with the paper's
time law s = p(t/T) (eq. 14-17), τ(u) = G̃(u) + D(u)/T² + M(u) λ_u and q̇ = V(u)/T
(docs/architecture.md, *The exact optimum*; :class:`~dualarm.plan.search.path_profile.PathProfile`). With
w = 1/T² every point's limits are linear in (w, λ_u), so the largest feasible w at each u is
one small LP; all of them are one block-separable LP, T* = 1/√(min_u w_u), polished around
the tightest grid point by bounded scalar maximisation.

The rows are those of :mod:`~dualarm.plan.path.path_rows` in v = (w, λ_u) (DESIGN.md §13).

Units (SI throughout): u = t / T [1], t and T [s], w = 1/T² [1/s²], τ [N m], q̇ [rad/s],
forces [N], moments [N m]; λ mixes N and N m as arm 1's wrench does.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.model.system import DualArmSystem
from dualarm.plan.path.constraints import limit_arrays, velocity_x_max
from dualarm.plan.path.path_rows import (
    BIND_TOL,
    GraspLimits,
    _block_lp,
    _build_rows,
    _check_distribution,
    _Rows,
    _unit,
)
from dualarm.plan.path.path_samples import X_CAP, _internal_maps, internal_wrench_basis

if TYPE_CHECKING:
    from dualarm.plan.search.path_profile import PathProfile

__all__ = ["DistributedPolynomialOptimum", "distributed_polynomial_optimum"]


@dataclass(frozen=True, eq=False)
class DistributedPolynomialOptimum:
    """The exact open-loop optimum of a rest-to-rest polynomial time law (eq. 14-17) along the
    straight path with the given load distribution.

    Attributes
    ----------
    kind : "cubic" or "quintic"; distribution : "min_norm" or "optimal"
    duration : T* [s], polished; grid_duration : the grid's T* before polishing [s]
    u : (n,) normalised time t / T of the grid; w_max : (n,) largest feasible 1/T² at each u
        [1/s²]
    lam : (n, 3) λ_u at T* (arm 1's internal wrench in the object frame) [N, N, N m]
    internal_object, internal_base : (n, 2, 3) F_int per arm in the object / base frame
    tau : (n, 6) torques at T* [N m]; contact : (n, 2, 3) contact-frame wrenches at T*
    binding_u : u of the tightest point (polished); binding : the limits binding there
    """

    kind: str
    distribution: str
    duration: float
    grid_duration: float
    u: np.ndarray
    w_max: np.ndarray
    lam: np.ndarray
    internal_object: np.ndarray
    internal_base: np.ndarray
    tau: np.ndarray
    contact: np.ndarray
    binding_u: float
    binding: str
    wall_time: float
    grasp: GraspLimits | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "distribution": self.distribution,
            "duration": self.duration,
            "grid_duration": self.grid_duration,
            "grid_points": len(self.u),
            "binding_u": self.binding_u,
            "binding": self.binding,
            "wall_time": self.wall_time,
        }


class _PolyData:
    """Rows in v = (w, λ) of a polynomial time law at normalised times u (n,)."""

    def __init__(
        self,
        profile: PathProfile,
        system: DualArmSystem,
        distribution: str,
        grasp: GraspLimits | None,
        upper: np.ndarray | None,
        lower: np.ndarray | None,
    ) -> None:
        self.profile, self.system = profile, system
        self.distribution, self.grasp = distribution, grasp
        self.upper, self.lower = upper, lower
        self.basis = internal_wrench_basis(system)
        self.weight = max(system.body.mass * system.body.gravity, 1.0)

    def at(
        self, u: np.ndarray, grid: tuple[np.ndarray, ...] | None = None
    ) -> tuple[_Rows, np.ndarray, dict[str, np.ndarray]]:
        """(rows, w cap (n,), data) at u; ``grid`` = the profile's (q, G, D, V) when u is its
        grid (reused as sampled), else they are evaluated at u (``PathProfile._at``)."""
        pr, system = self.profile, self.system
        q, G, D, V = grid if grid is not None else pr._at(u)
        s, sd, sdd = (a[:, 0] for a in pr.unit.evaluate(u))
        z = pr.z0 + pr.delta * s[:, None]
        zd, zdd = pr.delta * sd[:, None], pr.delta * sdd[:, None]
        zero = np.zeros_like(z)
        _, F0 = system.inverse_dynamics(z, zero, zero, q=q, return_wrench=True)
        _, F1 = system.inverse_dynamics(z, zd, zdd, q=q, return_wrench=True)
        R6, M, Klam = _internal_maps(system, z, q, self.basis)
        cf = system.contact_frame_wrenches
        tau_lin = [D[..., None]]
        con_lin = [cf(z, F1 - F0)[..., None]]
        if self.distribution == "optimal":
            tau_lin.append(M)
            con_lin.append(Klam)
        up, lo = limit_arrays(len(u), system.limits.tau_max, self.upper, self.lower)
        rows = _build_rows(
            np.concatenate(tau_lin, axis=-1),
            G,
            up,
            lo,
            np.concatenate(con_lin, axis=-1),
            cf(z, F0),
            self.grasp,
            self.weight,
        )
        wcap = velocity_x_max(V, system.limits.qd_max, X_CAP)
        data = dict(z=z, G=G, D=D, M=M, R6=R6, F0=F0, F1=F1)
        return rows, wcap, data


def _w_lp(rows: _Rows, wcap: np.ndarray, sense: float) -> tuple[np.ndarray | None, Any]:
    """Per-point extreme w (sense -1: max, +1: min) over (w, λ) with 0 <= w <= wcap."""
    n, _, k = rows.G.shape
    c = np.zeros((n, k))
    c[:, 0] = sense
    lo = np.full((n, k), -np.inf)
    hi = np.full((n, k), np.inf)
    lo[:, 0], hi[:, 0] = 0.0, wcap
    return _block_lp(rows.G, rows.h, c, lo, hi)


def _poly_diagnosis(rows: _Rows, wcap: np.ndarray, u: np.ndarray) -> str:
    """The first u where no w in [0, w_cap] is feasible, and the limits in conflict there."""
    n, R, k = rows.G.shape
    A = np.concatenate([rows.G, -np.ones((n, R, 1))], axis=2)
    c = np.zeros((n, k + 1))
    c[:, -1] = 1.0
    lo = np.full((n, k + 1), -np.inf)
    hi = np.full((n, k + 1), np.inf)
    lo[:, 0], hi[:, 0], lo[:, -1] = 0.0, wcap, 0.0
    v, res = _block_lp(A, rows.h, c, lo, hi)
    if v is None:
        return "the feasibility LP failed"
    bad = np.flatnonzero(v[:, -1] > 1e-9)
    if len(bad) == 0:
        return "every point is feasible on its own, but not for one common duration"
    i = int(bad[0])
    duals = -res.marginals.reshape(n, R)[i]
    order = [int(r) for r in np.argsort(-duals) if duals[r] > 1e-9][:4] or [
        int(np.argmax(rows.G[i] @ v[i, :-1] - rows.h[i]))
    ]
    excess = (rows.G[i] @ v[i, :-1] - rows.h[i]) * rows.scale[i]
    parts = [f"{rows.label(r)} exceeded by {excess[r]:.4g} {_unit(rows, r)}" for r in order]
    return f"at u = {u[i]:.4f} for every duration, at best: " + "; ".join(parts)


def distributed_polynomial_optimum(
    profile: PathProfile,
    distribution: str = "optimal",
    grasp: GraspLimits | None = None,
    *,
    upper: np.ndarray | None = None,
    lower: np.ndarray | None = None,
    system: DualArmSystem | None = None,
) -> DistributedPolynomialOptimum:
    """The smallest duration T of the profile's polynomial time law (rest to rest along the
    straight path) such that at every grid u some λ_u meets the torque (and grasp) limits,
    and the velocity limits |V(u)| / T <= q̇max hold (eq. 19, DESIGN.md §13).

    With w = 1/T²: τ(u) = G̃(u) + D(u) w + M(u) λ_u and the contact wrench
    F = E⁺ (F_z at rest) + E⁺ (dynamic part at T = 1) w + F_int are linear in (w, λ_u); the
    largest feasible w at each u is one LP, all of them one block-separable LP (scipy HiGHS);
    w* = min_u w_max(u) (each point's feasible w is an interval; that w* lies in all of them is
    checked by the final λ LP at w*), T* = 1/√w*, polished near the tightest grid
    point by bounded scalar maximisation of T(u) (one LP per evaluation). λ_u at T* is the
    most central one (largest smallest normalised slack).

    Parameters
    ----------
    profile : :class:`~dualarm.plan.search.path_profile.PathProfile` of the kind (its grid u, its sampled
        q, G̃, D, V are reused)
    distribution : "min_norm" (λ = 0; then T* equals ``profile.required_duration()`` without
        grasp limits) or "optimal"
    grasp : optional contact-wrench limits; upper, lower : torque limits (6,) or (n, 6) [N m]
    system : the scenario's numpy model (built when not given)

    Raises
    ------
    InfeasibleError : no duration meets the limits (the message names u, arm and component).
    """
    from scipy.optimize import minimize_scalar

    t0 = time.perf_counter()
    _check_distribution(distribution)
    system = system if system is not None else DualArmSystem(profile.scenario)
    if len(profile.u) < 2:
        raise DualArmError("the profile needs at least 2 grid points")
    pd = _PolyData(profile, system, distribution, grasp, upper, lower)
    u = profile.u
    rows, wcap, data = pd.at(u, grid=(profile.q, profile.G, profile.D, profile.V))
    name = "minimum-norm" if distribution == "min_norm" else "optimal"

    def fail(reason: str) -> InfeasibleError:
        return InfeasibleError(
            f"no duration of the {profile.kind} time law meets the limits with the {name} "
            f"load distribution: {reason}"
        )

    vmax, _ = _w_lp(rows, wcap, -1.0)
    if vmax is None:
        raise fail(_poly_diagnosis(rows, wcap, u))
    w_max = vmax[:, 0]
    k = int(np.argmin(w_max))
    w_grid = float(w_max[k])
    if not w_grid > 0:
        raise fail(_poly_diagnosis(rows, wcap, u))

    def w_at(x: float) -> float:
        r, cap, _ = pd.at(np.array([x]))
        v, _ = _w_lp(r, cap, -1.0)
        return float(v[0, 0]) if v is not None else 0.0

    w_star, u_star = w_grid, float(u[k])
    lo_u, hi_u = u[max(k - 1, 0)], u[min(k + 1, len(u) - 1)]
    if hi_u > lo_u:
        res = minimize_scalar(w_at, bounds=(lo_u, hi_u), method="bounded", options={"xatol": 1e-12})
        if res.fun < w_star:
            w_star, u_star = float(res.fun), float(res.x)
    # λ_u at T*: the most central distribution
    n, R, kk = rows.G.shape
    A = np.concatenate([rows.G[:, :, 1:], np.ones((n, R, 1))], axis=2)
    b = rows.h - rows.G[:, :, 0] * w_star
    c = np.zeros((n, kk))
    c[:, -1] = -1.0
    lo = np.full((n, kk), -np.inf)
    hi = np.full((n, kk), np.inf)
    hi[:, -1] = 1.0
    v, res = _block_lp(A, b, c, lo, hi)
    if v is None:
        raise DualArmError(f"internal inconsistency: the distribution LP failed ({res.message})")
    if np.min(v[:, -1]) < -1e-9:  # some point's feasible w lies wholly above w*
        raise fail(_poly_diagnosis(rows, wcap, u))
    lam = v[:, :3] if kk > 1 else np.zeros((n, 3))
    # what binds at the tightest point
    r1, cap1, _ = pd.at(np.array([u_star]))
    v1, _ = _w_lp(r1, cap1, -1.0)
    binding = "joint velocity" if v1 is not None and v1[0, 0] >= cap1[0] * (1 - BIND_TOL) else ""
    if v1 is not None and not binding:
        sl = r1.h[0] - r1.G[0] @ v1[0]
        binding = "; ".join(r1.label(int(r)) for r in np.flatnonzero(sl <= BIND_TOL))
    f_obj = (pd.basis @ lam[..., None])[..., 0]
    f_base = (data["R6"] @ f_obj[..., None])[..., 0]
    tau = data["G"] + data["D"] * w_star + (data["M"] @ lam[..., None])[..., 0]
    wrench = data["F0"] + (data["F1"] - data["F0"]) * w_star + f_base
    return DistributedPolynomialOptimum(
        kind=profile.kind,
        distribution=distribution,
        duration=float(1.0 / np.sqrt(w_star)),
        grid_duration=float(1.0 / np.sqrt(w_grid)),
        u=u,
        w_max=w_max,
        lam=lam,
        internal_object=f_obj.reshape(-1, 2, 3),
        internal_base=f_base.reshape(-1, 2, 3),
        tau=tau,
        contact=system.contact_frame_wrenches(data["z"], wrench),
        binding_u=u_star,
        binding=binding,
        wall_time=time.perf_counter() - t0,
        grasp=grasp,
    )
