"""Planning along the straight path with the internal contact wrench free (load distribution).

The controller of the paper shares the object wrench by the minimum-norm rule F = E⁺ F_z
(eq. 4, 8; DESIGN.md §3). Any internal wrench F_int ∈ null(E) may be added: it changes no
motion of the rigid chain (E F_int = 0, and by Lemma 1, Aᵀ J_Bᵀ F_int = E F_int = 0) but adds
the joint torques J_Bᵀ F_int (eq. 2; DESIGN.md §13). Along the straight path
z(s) = z0 + s (zf - z0), s ∈ [0, 1] (z' = Δ, z'' = 0):

    τ(s) = a(s) s̈ + b(s) ṡ² + c(s) + M(s) λ,      M(s) = J_B(q(s))ᵀ N(θ(s))   (6 x 3)
    F(s) = F_a(s) s̈ + F_b(s) ṡ² + F_c(s) + N(θ(s)) λ                           (contact wrench)
    q̇ = V(s) ṡ,  V = A(z) Δ                                                   (eq. 1)

with a, b, c and F_a, F_b, F_c from the minimum-norm inverse dynamics of the numpy model
(:class:`~dualarm.model.system.DualArmSystem`, eq. 2-4), exactly as in
:mod:`dualarm.plan.bound` (τ is affine in z̈ and a quadratic form in ż).

**Internal wrench coordinates.** The grasp points are fixed in the object frame, so null(E)
there is constant: λ = (λ_1, λ_2, λ_3) is *arm 1's* internal wrench in the object frame
(force along x_v, force along y_v, moment), and arm 2's is the one that cancels it,
(-λ_1, -λ_2, -λ_3 - d_y λ_1 + d_x λ_2) with d = p_2 - p_1 (:func:`internal_wrench_basis`,
``N_obj`` (6, 3)). In the base frame the force components turn with R(θ), the moment does not:
N(θ) = blockdiag(R(θ), 1, R(θ), 1) N_obj. In each arm's contact frame (normal along the last
link into the object, tangent the normal turned +90°, moment; DESIGN.md §3) the internal
wrench is a constant linear map of λ.

**Constraints** (eq. 19 and DESIGN.md §13), all linear in (u = s̈, x = ṡ², λ) at each grid point:
lower_j <= τ_j <= upper_j; 0 <= x <= min_j (q̇max_j / |V_j|)²; and with :class:`GraspLimits`,
f_min <= f_i <= f_max, |t_i| <= μ f_i, |m_i| <= m_max for each arm i. ``distribution =
"min_norm"`` fixes λ = 0 (the paper's controller); ``"optimal"`` leaves λ free at every point.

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

**Polynomial kinds** (:func:`distributed_polynomial_optimum`): rest to rest with the paper's
time law s = p(t/T) (eq. 14-17), τ(u) = G̃(u) + D(u)/T² + M(u) λ_u and q̇ = V(u)/T
(docs/architecture.md, *The exact optimum*; :class:`~dualarm.plan.search.path_profile.PathProfile`). With
w = 1/T² every point's limits are linear in (w, λ_u), so the largest feasible w at each u is
one small LP; all of them are one block-separable LP, T* = 1/√(min_u w_u), polished around
the tightest grid point by bounded scalar maximisation.

Units (SI throughout): s [1], t and T [s], x = ṡ² and u = s̈ [1/s²], τ [N m], q̇ [rad/s], forces
[N], moments [N m]; λ mixes N and N m as arm 1's wrench does.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.model.system import DualArmSystem
from dualarm.scenario import Scenario, as_array, as_scenario

if TYPE_CHECKING:
    from dualarm.plan.search.path_profile import PathProfile

__all__ = [
    "DISTRIBUTIONS",
    "INTERVALS",
    "DistributedPolynomialOptimum",
    "DistributedProfile",
    "GraspLimits",
    "PathSamples",
    "distributed_polynomial_optimum",
    "distributed_time_optimal",
    "internal_torque_map",
    "internal_wrench_basis",
    "object_to_base",
    "sample_path",
]

DISTRIBUTIONS = ("min_norm", "optimal")
INTERVALS = 400
"""Default grid intervals in s (the independent reference of NOTES.md uses 400)."""
X_CAP = 1e8
"""Upper bound on ṡ² [1/s²] (and on w = 1/T² [1/s²]) where no velocity limit binds."""
BIND_TOL = 1e-6
"""A limit binds where its normalised slack is at most this (relative to the limit)."""
_COMPONENTS = ("normal", "friction", "moment")


# ------------------------------------------------------------------------------------ inputs
@dataclass(frozen=True)
class GraspLimits:
    """Limits on each arm's contact wrench in its contact frame (DESIGN.md §13).

    normal_force : (f_min, f_max) [N] on the normal force f_i (> 0 pushes into the object);
        f_max may be ``inf``
    friction : μ >= 0 with |t_i| <= μ f_i, or None (no friction limit)
    moment_max : m_max >= 0 [N m] with |m_i| <= m_max, or None
    """

    normal_force: tuple[float, float]
    friction: float | None = None
    moment_max: float | None = None

    def __post_init__(self) -> None:
        lo, hi = (float(v) for v in self.normal_force)
        if np.isnan(lo) or np.isnan(hi) or lo > hi or lo == np.inf:
            raise DualArmError(
                f"grasp normal_force must be [min, max] with min <= max, got {self.normal_force}"
            )
        if self.friction is not None and not (np.isfinite(self.friction) and self.friction >= 0):
            raise DualArmError(f"grasp friction must be finite and >= 0, got {self.friction}")
        if self.moment_max is not None and not (
            self.moment_max >= 0 and not np.isnan(self.moment_max)
        ):
            raise DualArmError(f"grasp moment_max must be >= 0, got {self.moment_max}")
        object.__setattr__(self, "normal_force", (lo, hi))


def grasp_limits_of(scenario: Scenario) -> GraspLimits | None:
    """The scenario's ``[grasp]`` limits as :class:`GraspLimits` (None without them)."""
    g = scenario.grasp
    if g is None:
        return None
    lo, hi, _, _ = g.bounds()
    return GraspLimits((lo, hi), g.friction, g.moment_max)


def _check_distribution(distribution: str) -> None:
    if distribution not in DISTRIBUTIONS:
        raise DualArmError(
            f"distribution must be one of {', '.join(DISTRIBUTIONS)}, got {distribution!r}"
        )


# ------------------------------------------------------------------------- internal wrenches
def internal_wrench_basis(system: DualArmSystem) -> np.ndarray:
    """N_obj : (6, 3), columns spanning null(E) in the object frame: λ is arm 1's internal
    wrench (f_x, f_y, m) in the object frame, arm 2 carries the cancelling one.

    E_obj N_obj = 0 exactly (E of eq. 4 at θ = 0, DESIGN.md §3)."""
    p = np.asarray(system.grasp.points, dtype=float)
    dx, dy = p[1] - p[0]
    return np.array(
        [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [-1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
            [-dy, dx, -1.0],
        ]
    )


def _rotation6(theta: np.ndarray) -> np.ndarray:
    """(..., 6, 6) blockdiag(R(θ), 1, R(θ), 1): object-frame contact wrenches to base frame."""
    theta = np.asarray(theta, dtype=float)
    c, s = np.cos(theta), np.sin(theta)
    R = np.zeros(theta.shape + (6, 6))
    for k in (0, 3):
        R[..., k, k] = c
        R[..., k, k + 1] = -s
        R[..., k + 1, k] = s
        R[..., k + 1, k + 1] = c
        R[..., k + 2, k + 2] = 1.0
    return R


def object_to_base(theta: np.ndarray | float, wrench: np.ndarray) -> np.ndarray:
    """(..., 6) contact wrenches [f_x, f_y, m] x 2 turned from the object frame to the base
    frame at object angle θ [rad] (forces rotate by R(θ), moments do not)."""
    wrench = np.asarray(wrench, dtype=float)
    return (_rotation6(theta) @ wrench[..., None])[..., 0]


# ---------------------------------------------------------------------------- path samples
@dataclass(frozen=True, eq=False)
class PathSamples:
    """The straight path's data on a grid s (n,), from the numpy model.

    z (n, 3), q (n, 6); a, b, c (n, 6) [N m] of τ = a s̈ + b ṡ² + c (minimum norm); M (n, 6, 3)
    internal-wrench torques; V (n, 6) [rad] of q̇ = V ṡ; wrench_a, wrench_b, wrench_c (n, 6) the
    minimum-norm contact wrench's coefficients in the base frame; contact_a, contact_b,
    contact_c (n, 2, 3) the same in each arm's contact frame (f, t, m); contact_lam (n, 2, 3, 3)
    the contact-frame wrench per unit λ; rotation (n, 6, 6) object to base frame; basis N_obj;
    x_velocity (n,) the velocity limit on ṡ².
    """

    s: np.ndarray
    z: np.ndarray
    q: np.ndarray
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    M: np.ndarray
    V: np.ndarray
    wrench_a: np.ndarray
    wrench_b: np.ndarray
    wrench_c: np.ndarray
    contact_a: np.ndarray
    contact_b: np.ndarray
    contact_c: np.ndarray
    contact_lam: np.ndarray
    rotation: np.ndarray
    basis: np.ndarray
    x_velocity: np.ndarray
    """(n,) the velocity limit on x = ṡ²: min_j (q̇max_j / |V_j|)² [1/s²], capped at X_CAP."""


def _internal_maps(
    system: DualArmSystem, z: np.ndarray, q: np.ndarray, basis: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rotation (n,6,6), M = J_Bᵀ N (n,6,3), contact-frame map of λ (n,2,3,3))."""
    R6 = _rotation6(z[:, 2])
    N = R6 @ basis
    M = np.swapaxes(system.jacobian_B(q), -1, -2) @ N
    zz = np.repeat(z[:, None, :], 3, axis=1)  # (n, 3 columns, 3)
    K = system.contact_frame_wrenches(zz, np.swapaxes(N, -1, -2))  # (n, 3 cols, 2, 3)
    return R6, M, np.moveaxis(K, 1, -1)


def sample_path(system: DualArmSystem, s: np.ndarray) -> PathSamples:
    """Sample the task's straight path at s (n,) with the numpy model (vectorised).

    Raises UnreachableError where the path leaves the workspace or the joint limits.
    """
    sc = system.scenario
    z0 = as_array(sc.task.start)
    delta = as_array(sc.task.goal) - z0
    s = np.asarray(s, dtype=float)
    z = z0 + s[:, None] * delta
    q = system.joint_angles(z, check_limits=True)
    zero = np.zeros_like(z)
    dirn = np.broadcast_to(delta, z.shape).copy()
    tc, Fc = system.inverse_dynamics(z, zero, zero, q=q, return_wrench=True)
    ta, Fa = system.inverse_dynamics(z, zero, dirn, q=q, return_wrench=True)
    tb, Fb = system.inverse_dynamics(z, dirn, zero, q=q, return_wrench=True)
    A, _ = system.velocity_maps(z, dirn, q)
    V = (A @ delta[:, None])[..., 0]
    basis = internal_wrench_basis(system)
    R6, M, Klam = _internal_maps(system, z, q, basis)
    cf = system.contact_frame_wrenches
    with np.errstate(divide="ignore"):
        xv = np.minimum(np.min((system.limits[2] / np.abs(V)) ** 2, axis=1), X_CAP)
    return PathSamples(
        s=s,
        z=z,
        q=q,
        a=ta - tc,
        b=tb - tc,
        c=tc,
        M=M,
        V=V,
        wrench_a=Fa - Fc,
        wrench_b=Fb - Fc,
        wrench_c=Fc,
        contact_a=cf(z, Fa - Fc),
        contact_b=cf(z, Fb - Fc),
        contact_c=cf(z, Fc),
        contact_lam=Klam,
        rotation=R6,
        basis=basis,
        x_velocity=xv,
    )


# ------------------------------------------------------------------------- constraint rows
@dataclass(frozen=True, eq=False)
class _Rows:
    """G v <= h at each of n points, normalised by ``scale`` (n, R): G (n, R, k), h (n, R)."""

    G: np.ndarray
    h: np.ndarray
    scale: np.ndarray
    labels: tuple[tuple[str, int, str, str], ...]

    def label(self, r: int) -> str:
        kind, arm, comp, side = self.labels[r]
        if kind == "torque":
            return f"torque of arm {arm} joint {comp} ({side} limit)"
        return f"grasp {comp} of arm {arm} ({side})"


def _unit(rows: _Rows, r: int) -> str:
    kind, _, comp, _ = rows.labels[r]
    return "N m" if kind == "torque" or comp == "moment" else "N"


def _limit_arrays(
    n: int, tmax: np.ndarray, upper: np.ndarray | None, lower: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    up = tmax if upper is None else np.asarray(upper, dtype=float)
    lo = -tmax if lower is None else np.asarray(lower, dtype=float)
    try:
        up = np.broadcast_to(up, (n, 6))
        lo = np.broadcast_to(lo, (n, 6))
    except ValueError:
        raise DualArmError(
            f"torque limits must have shape (6,) or ({n}, 6), got {np.shape(upper)} and "
            f"{np.shape(lower)}"
        ) from None
    if not (np.all(np.isfinite(up)) and np.all(np.isfinite(lo))):
        raise DualArmError("torque limits must be finite")
    if np.any(lo > up):
        k, j = np.argwhere(lo > up)[0]
        raise DualArmError(
            f"torque lower limit above the upper one at grid point {k}, joint {j}: "
            f"{lo[k, j]:g} > {up[k, j]:g} N m"
        )
    return up, lo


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
    and the contact-frame wrench contact_lin v + contact_const (n, 2, 3, k), (n, 2, 3)."""
    n = tau_lin.shape[0]
    Gs = [tau_lin, -tau_lin]
    hs = [upper - tau_const, tau_const - lower]
    tscale = np.maximum(np.maximum(np.abs(upper), np.abs(lower)), 1e-9)
    scales = [tscale, tscale]
    labels: list[tuple[str, int, str, str]] = []
    for side in ("upper", "lower"):
        labels += [("torque", j // 3 + 1, str(j % 3 + 1), side) for j in range(6)]
    if grasp is not None:
        fmin, fmax = grasp.normal_force
        fs = max(force_scale, *(abs(v) for v in (fmin, fmax) if np.isfinite(v)))
        for i in range(2):
            f, t, m = (contact_lin[:, i, k] for k in range(3))
            f0, t0, m0 = (contact_const[:, i, k] for k in range(3))
            one = np.ones(n)
            rows = []
            if np.isfinite(fmin):
                rows.append((-f, f0 - fmin, fs, "normal", "min"))
            if np.isfinite(fmax):
                rows.append((f, fmax - f0, fs, "normal", "max"))
            if grasp.friction is not None:
                mu = grasp.friction
                rows.append((t - mu * f, mu * f0 - t0, fs, "friction", "+t"))
                rows.append((-t - mu * f, mu * f0 + t0, fs, "friction", "-t"))
            if grasp.moment_max is not None:
                ms = max(grasp.moment_max, 1e-3 * fs)
                rows.append((m, grasp.moment_max - m0, ms, "moment", "+"))
                rows.append((-m, grasp.moment_max + m0, ms, "moment", "-"))
            for g, h, sc, comp, side in rows:
                Gs.append(g[:, None, :])
                hs.append(h[:, None])
                scales.append(sc * one[:, None])
                labels.append(("grasp", i + 1, comp, side))
    G = np.concatenate(Gs, axis=1)
    h = np.concatenate(hs, axis=1)
    scale = np.concatenate(scales, axis=1)
    return _Rows(G / scale[..., None], h / scale, scale, tuple(labels))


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
    from scipy.optimize import linprog

    return linprog(c, A_ub=A, b_ub=b, bounds=bounds, method="highs")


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
    up, lo = _limit_arrays(n, system.limits[3], upper, lower)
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
        names = [rows.label(r) for r in np.flatnonzero(norm_slack[i] <= BIND_TOL)]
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


# ------------------------------------------------------------------- polynomial time laws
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
        up, lo = _limit_arrays(len(u), system.limits[3], self.upper, self.lower)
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
        with np.errstate(divide="ignore"):
            wcap = np.minimum(np.min((system.limits[2] / np.abs(V)) ** 2, axis=1), X_CAP)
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
        binding = "; ".join(r1.label(r) for r in np.flatnonzero(sl <= BIND_TOL))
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


def internal_torque_map(system: DualArmSystem, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(M (n, 6, 3) = J_Bᵀ N(θ), N_obj (6, 3)) at the straight path's points s (n,): the joint
    torques [N m] per unit λ (arm 1's internal wrench in the object frame), for the phase LP
    (:class:`~dualarm.plan.phase_lp.PathLP` with ``distribution="optimal"``)."""
    sc = system.scenario
    z0 = as_array(sc.task.start)
    z = z0 + np.asarray(s, dtype=float)[:, None] * (as_array(sc.task.goal) - z0)
    q = system.joint_angles(z)
    basis = internal_wrench_basis(system)
    _, M, _ = _internal_maps(system, z, q, basis)
    return M, basis
