"""The trade-off objectives on the free-path OCP's own model: energy, losses and jerk.

The integrands are those of :mod:`dualarm.sim.measures`, written on the controller's model
(the minimum-norm torque map of :func:`dualarm.plan.kinds.free.ocp_model.point_function`) at
one point of the OCP's piecewise-cubic object motion:

- ``energy``: Σ_j max(τ_j q̇_j, 0), the positive mechanical power [W], smoothed as
  ½ (P + √(P² + ε²)) (above max(P, 0) by at most ε / 2; ε = ``ENERGY_SMOOTHING`` times the
  largest |τ_j q̇_j| of the straight-path bound's motion);
- ``losses``: Σ_j (τ_j / τmax_j)², τmax the model's (nominal) limits, as the measure has it;
- ``jerk``: Σ_j q⃛_j², q⃛ = ∂q̈/∂z ż + ∂q̈/∂ż z̈ + ∂q̈/∂z̈ z⃛ with q̈ = ∂q̇/∂z ż + ∂q̇/∂ż z̈
  (q̇ = A(z) ż, eq. 1) and z⃛ the interval's constant jerk (z''_{k+1} - z''_k) / (h T³).

The integral over [0, T] is Simpson's rule on every interval (σ = 0, ½, 1 of interval k, on
that interval's cubic, so the jerk's jumps at the nodes are never straddled): the cost points
of :func:`cost_points`. Each point's integrand is a function of its local variables w = (T,
z_k, z'_k, z''_k, z''_{k+1}) (13,) (:func:`dualarm.plan.kinds.free.ocp_layout.local_index`), with
the upper triangle of its Hessian in w (for jerk, a sum of squares |q⃛|², the Gauss-Newton
2 JᵀJ of its residual), which the NLP scatters like its constraint rows. With
the optimal load distribution the cost still uses the minimum-norm torque (the OCP's internal
wrenches are feasibility certificates at the constraint points only).

Units: s, m, rad, N m, W.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from dualarm.model.system import DualArmSystem
from dualarm.plan.kinds.free.ocp_model import point_function

ENERGY_SMOOTHING = 3e-2
"""ε of the smoothed positive part, relative to the straight-path bound's largest joint power
(1e-2 took IPOPT 10 times the iterations on `paper` at 1.2 T*; 1e-3 did not converge in 1000)."""


def cost_points(N: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(interval k, fraction σ, weight) of Simpson's rule on every interval, in u ∈ [0, 1]:
    σ = 0, ½, 1 with weights h/6, 4h/6, h/6 (h = 1/N); ∫_0^T φ dt = T Σ weight φ."""
    h = 1.0 / N
    ks = np.repeat(np.arange(N), 3)
    ss = np.tile([0.0, 0.5, 1.0], N)
    ws = np.tile([h / 6.0, 4.0 * h / 6.0, h / 6.0], N)
    return ks, ss, ws


def _local_state(w: ca.SX, sigma: ca.SX, h: float) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """(z, ż, z̈, z⃛) at fraction σ of an interval from its local variables w (13,)."""
    T, nodes = w[0], w[1:13]
    d = sigma * h
    eye, zero = ca.SX.eye(3), ca.SX.zeros(3, 3)
    a3, a2 = d**3 / (6 * h), d**2 / (2 * h)
    L0 = ca.horzcat(eye, d * eye, (d**2 / 2 - a3) * eye, a3 * eye)
    L1 = ca.horzcat(zero, eye, (d - a2) * eye, a2 * eye)
    L2 = ca.horzcat(zero, zero, (1 - d / h) * eye, (d / h) * eye)
    jerk = (w[10:13] - w[7:10]) / (h * T**3)
    return L0 @ nodes, (L1 @ nodes) / T, (L2 @ nodes) / T**2, jerk


def integrand(system: DualArmSystem, objective: str, epsilon: float) -> ca.Function:
    """``phi(z, zd, zdd, zddd) -> φ``: the objective's integrand (module docstring) at one
    state."""
    z, zd, zdd, zddd = (ca.SX.sym(n, 3) for n in ("z", "zd", "zdd", "zddd"))
    tau, qd, _, _ = point_function(system)(z, zd, zdd, ca.DM.zeros(6))
    if objective == "energy":
        power = tau * qd
        phi = ca.sum1(0.5 * (power + ca.sqrt(power * power + epsilon**2)))
    elif objective == "losses":
        phi = ca.sum1((tau / ca.DM(system.limits.tau_max)) ** 2)
    elif objective == "jerk":
        return ca.Function("phi", [z, zd, zdd, zddd], [ca.sumsqr(joint_jerk(qd, z, zd, zdd, zddd))])
    else:
        raise ValueError(f"unknown objective {objective!r}")
    return ca.Function("phi", [z, zd, zdd, zddd], [phi])


def joint_jerk(qd: ca.SX, z: ca.SX, zd: ca.SX, zdd: ca.SX, zddd: ca.SX) -> ca.SX:
    """q⃛ (6,) from q̇(z, ż) by the chain rule (module docstring)."""
    qdd = ca.jacobian(qd, z) @ zd + ca.jacobian(qd, zd) @ zdd
    return ca.jacobian(qdd, z) @ zd + ca.jacobian(qdd, zd) @ zdd + ca.jacobian(qdd, zdd) @ zddd


def jerk_residual(system: DualArmSystem) -> ca.Function:
    """``r(z, zd, zdd, zddd) -> q⃛`` (6,): the jerk integrand's residual, φ = |r|²."""
    z, zd, zdd, zddd = (ca.SX.sym(n, 3) for n in ("z", "zd", "zdd", "zddd"))
    _, qd, _, _ = point_function(system)(z, zd, zdd, ca.DM.zeros(6))
    return ca.Function("r", [z, zd, zdd, zddd], [joint_jerk(qd, z, zd, zdd, zddd)])


def cost_functions(
    system: DualArmSystem, objective: str, intervals: int, epsilon: float = 0.0
) -> tuple[ca.Function, ca.Function]:
    """``value(w, sigma, omega) -> ω φ`` and ``hess(w, sigma, omega) -> ω triu(∇²_w φ)``
    (13, 13) of one cost point of weight ω (module docstring); ``epsilon`` [W] the smoothing
    of ``energy``."""
    h = 1.0 / intervals
    w, sigma, omega = ca.SX.sym("w", 13), ca.SX.sym("sigma"), ca.SX.sym("omega")
    phi = integrand(system, objective, float(epsilon))(*_local_state(w, sigma, h))
    names = ["w", "sigma", "omega"]
    value = ca.Function("cost", [w, sigma, omega], [omega * phi], names, ["phi"])
    if objective == "jerk":  # Gauss-Newton: 2 JᵀJ (the exact one is slow to build and use)
        jr = ca.jacobian(jerk_residual(system)(*_local_state(w, sigma, h)), w)
        h_phi = omega * ca.triu(2.0 * jr.T @ jr)
    else:
        h_phi = omega * ca.triu(ca.hessian(phi, w)[0])
    hess = ca.Function("cost_hess", [w, sigma, omega], [h_phi], names, ["hess"])
    return value, hess
