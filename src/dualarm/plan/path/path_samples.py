"""The straight path sampled for the load-distribution LPs: internal wrench basis, frames, τ maps.

Along the straight path z(s) = z0 + s (zf - z0), s ∈ [0, 1] (z' = Δ, z'' = 0; DESIGN.md §13,
docs/architecture.md, *Load distribution and grasp limits*):

    τ(s) = a(s) s̈ + b(s) ṡ² + c(s) + M(s) λ,      M(s) = J_B(q(s))ᵀ N(θ(s))   (6 x 3)
    F(s) = F_a(s) s̈ + F_b(s) ṡ² + F_c(s) + N(θ(s)) λ                           (contact wrench)
    q̇ = V(s) ṡ,  V = A(z) Δ                                                   (eq. 1)

with a, b, c and F_a, F_b, F_c from the minimum-norm inverse dynamics of the numpy model
(:class:`~dualarm.model.system.DualArmSystem`, eq. 2-4), exactly as in
:mod:`dualarm.plan.path.toppra_bound` (τ is affine in z̈ and a quadratic form in ż).

**Internal wrench coordinates.** The grasp points are fixed in the object frame, so null(E)
there is constant: λ = (λ_1, λ_2, λ_3) is *arm 1's* internal wrench in the object frame
(force along x_v, force along y_v, moment), and arm 2's is the one that cancels it,
(-λ_1, -λ_2, -λ_3 - d_y λ_1 + d_x λ_2) with d = p_2 - p_1 (:func:`internal_wrench_basis`,
``N_obj`` (6, 3)). In the base frame the force components turn with R(θ), the moment does not:
N(θ) = blockdiag(R(θ), 1, R(θ), 1) N_obj. In each arm's contact frame (normal along the last
link into the object, tangent the normal turned +90°, moment; DESIGN.md §3) the internal
wrench is a constant linear map of λ.

Units (SI throughout): s [1], x = ṡ² [1/s²], τ [N m], q̇ [rad/s], forces [N], moments [N m];
λ mixes N and N m as arm 1's wrench does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualarm.model.grasp import to_base_frame
from dualarm.model.system import DualArmSystem
from dualarm.plan.path.constraints.velocity_limit import X_CAP, velocity_x_max
from dualarm.scenario import as_array

__all__ = [
    "X_CAP",
    "PathSamples",
    "internal_torque_map",
    "internal_wrench_basis",
    "object_to_base",
    "sample_path",
]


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
    return to_base_frame(wrench, theta)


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
    xv = velocity_x_max(V, system.limits.qd_max, X_CAP)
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


def internal_torque_map(system: DualArmSystem, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(M (n, 6, 3) = J_Bᵀ N(θ), N_obj (6, 3)) at the straight path's points s (n,): the joint
    torques [N m] per unit λ (arm 1's internal wrench in the object frame), for the phase LP
    (:class:`~dualarm.plan.kinds.topp.phase_lp.PathLP` with ``distribution="optimal"``)."""
    sc = system.scenario
    z0 = as_array(sc.task.start)
    z = z0 + np.asarray(s, dtype=float)[:, None] * (as_array(sc.task.goal) - z0)
    q = system.joint_angles(z)
    basis = internal_wrench_basis(system)
    _, M, _ = _internal_maps(system, z, q, basis)
    return M, basis
