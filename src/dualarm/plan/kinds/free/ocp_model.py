"""The controller's open-loop torque map written symbolically in CasADi, for the free-path OCP.

This is the symbolic twin of :mod:`dualarm.model` (arm.py, grasp.py, body.py, system.py) and of
the compiled :meth:`dualarm.sim.ClosedLoop.inverse_dynamics`: at one object state (z, ż, z̈)

- closed-form 3R inverse kinematics on each arm's elbow branch, with the cosines and sines of
  the absolute link angles φ = S q obtained algebraically (no trigonometric function of q):
  the wrist w = p_ee - l3 (cos φ3, sin φ3) - base, cos q2 = (|w|² - l1² - l2²) / (2 l1 l2),
  sin q2 = elbow √(1 - cos² q2), (cos φ1, sin φ1) from w rotated back by the elbow;
- q̇ = A ż, q̈ = A z̈ + B ż with A_i = J_i⁻¹ E_iᵀ, B_i = J_i⁻¹ (Ė_iᵀ - J̇_i A_i) (eq. 1);
- H = Sᵀ D S + diag(rotor), D_ab = M_ab cos(φa - φb) + δ_ab I_a, C q̇ = Sᵀ C_φ φ̇ with
  (C_φ)_ab = M_ab sin(φa - φb) φ̇_b, G = Sᵀ (g μ_a cos φa) (eq. 2, rotor inertia on diag H);
- the object wrench F_z = H_z z̈ + g_z (eq. 3, C_z = 0) shared by the minimum-norm
  distribution F = E⁺ F_z, E⁺ = Eᵀ (E Eᵀ)⁻¹ (eq. 4, 8), and τ = H q̈ + C q̇ + G + J_Bᵀ F;
- for the optimal load distribution, the torque of a unit internal wrench M = J_Bᵀ N(θ),
  N(θ) = blockdiag(R(θ), 1, R(θ), 1) N_obj (:func:`internal_map_function`), so that the
  torque rows bound τ + M λ (docs/architecture.md, *Load distribution and grasp limits*).

Joint angles (only needed for the joint limits) are q = q_ref + atan2(sin(q - q_ref),
cos(q - q_ref)) with cos q, sin q of each relative angle from the absolute ones and q_ref a
given reference (the OCP passes the straight path's angles at the same instant): this is the
unwrapping by continuity of :meth:`DualArmSystem.joint_angles` as long as the motion stays
within π of the reference in every joint, which the planner re-checks with the numpy model.

Units: m, rad, s, kg, N, N m.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from dualarm.model.system import DualArmSystem

__all__ = ["internal_map_function", "local_functions", "point_function", "reach_bounds"]


def _inv3(m: ca.SX) -> ca.SX:
    """Inverse of a symbolic 3x3 matrix by cofactors."""
    c00 = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
    c01 = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
    c02 = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
    det = m[0, 0] * c00 + m[0, 1] * c01 + m[0, 2] * c02
    adj = ca.vertcat(
        ca.horzcat(
            c00, m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2], m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]
        ),
        ca.horzcat(
            c01, m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0], m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]
        ),
        ca.horzcat(
            c02, m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1], m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
        ),
    )
    return adj / det


def _e_transpose(rx: ca.SX, ry: ca.SX) -> ca.SX:
    """E_iᵀ (3, 3): v_i = E_iᵀ ż for contact offset r = (rx, ry)."""
    return ca.vertcat(ca.horzcat(1, 0, -ry), ca.horzcat(0, 1, rx), ca.horzcat(0, 0, 1))


def _arm(system: DualArmSystem, i: int, z: ca.SX, zd: ca.SX, zdd: ca.SX, s2_floor: float):
    """Kinematics of arm i at (z, ż, z̈): a dict of symbolic quantities."""
    arm = system.arms[i]
    l1, l2, l3 = (float(v) for v in arm.lengths)
    bx, by = (float(v) for v in arm.base)
    gx, gy = (float(v) for v in system.grasp.points[i])
    ga = float(system.grasp.angles[i])
    elbow = float(system.elbows[i])
    ct, st = ca.cos(z[2]), ca.sin(z[2])
    rx = ct * gx - st * gy
    ry = st * gx + ct * gy
    c3 = ct * np.cos(ga) - st * np.sin(ga)
    s3 = st * np.cos(ga) + ct * np.sin(ga)
    wx = z[0] + rx - l3 * c3 - bx
    wy = z[1] + ry - l3 * s3 - by
    w2 = wx * wx + wy * wy
    c2 = (w2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    # outside the reach constraint the square root is floored (IPOPT's trial points only)
    s2 = elbow * ca.sqrt(ca.fmax(1.0 - c2 * c2, s2_floor))
    k1 = l1 + l2 * c2
    k2 = l2 * s2
    c1 = (k1 * wx + k2 * wy) / w2
    s1 = (k1 * wy - k2 * wx) / w2
    cp2 = c1 * c2 - s1 * s2
    sp2 = s1 * c2 + c1 * s2
    cos_phi = [c1, cp2, c3]
    sin_phi = [s1, sp2, s3]
    lengths = (l1, l2, l3)
    # Jacobian columns k: (-Σ_{j>=k} l_j sin φ_j, Σ_{j>=k} l_j cos φ_j, 1)
    jx = [-sum(lengths[j] * sin_phi[j] for j in range(k, 3)) for k in range(3)]
    jy = [sum(lengths[j] * cos_phi[j] for j in range(k, 3)) for k in range(3)]
    J = ca.vertcat(ca.horzcat(*jx), ca.horzcat(*jy), ca.horzcat(1, 1, 1))
    Ji = _inv3(J)
    A = Ji @ _e_transpose(rx, ry)
    qd = A @ zd
    phid = [qd[0], qd[0] + qd[1], qd[0] + qd[1] + qd[2]]
    jdx = [-sum(lengths[j] * cos_phi[j] * phid[j] for j in range(k, 3)) for k in range(3)]
    jdy = [-sum(lengths[j] * sin_phi[j] * phid[j] for j in range(k, 3)) for k in range(3)]
    Jd = ca.vertcat(ca.horzcat(*jdx), ca.horzcat(*jdy), ca.horzcat(0, 0, 0))
    thd = zd[2]
    Edt = ca.vertcat(ca.horzcat(0, 0, -thd * rx), ca.horzcat(0, 0, -thd * ry), ca.horzcat(0, 0, 0))
    B = Ji @ (Edt - Jd @ A)
    qdd = A @ zdd + B @ zd
    # relative angles: cos/sin of q1 = φ1, q2 = φ2 - φ1, q3 = φ3 - φ2
    cq = [c1, c2, c3 * cp2 + s3 * sp2]
    sq = [s1, s2, s3 * cp2 - c3 * sp2]
    return dict(
        J=J,
        qd=qd,
        qdd=qdd,
        phid=phid,
        cos_phi=cos_phi,
        sin_phi=sin_phi,
        rx=rx,
        ry=ry,
        c2=c2,
        cq=cq,
        sq=sq,
    )


def _arm_torque(system: DualArmSystem, i: int, k: dict, F: ca.SX) -> ca.SX:
    """τ_i = H q̈ + C q̇ + G + J_iᵀ F_i of arm i (eq. 2)."""
    arm = system.arms[i]
    M, inertia, rotor, gmu = arm.M, arm.inertias, arm.rotors, arm.gravity * arm.mu
    c, s, phid, qdd = k["cos_phi"], k["sin_phi"], k["phid"], k["qdd"]
    # absolute-angle accelerations φ̈ = S q̈
    phidd = [qdd[0], qdd[0] + qdd[1], qdd[0] + qdd[1] + qdd[2]]
    gen = []  # generalised forces in absolute angles: D φ̈ + C_φ φ̇ + g_φ
    for a in range(3):
        acc = inertia[a] * phidd[a] + gmu[a] * c[a]
        for b in range(3):
            if a == b:
                acc = acc + M[a, a] * phidd[a]
                continue
            cab = c[a] * c[b] + s[a] * s[b]
            sab = s[a] * c[b] - c[a] * s[b]
            acc = acc + M[a, b] * (cab * phidd[b] + sab * phid[b] * phid[b])
        gen.append(acc)
    # back to relative joints: Sᵀ (reverse cumulative sum), plus the rotor inertia
    tau = [gen[0] + gen[1] + gen[2], gen[1] + gen[2], gen[2]]
    tau = ca.vertcat(*[tau[j] + rotor[j] * qdd[j] for j in range(3)])
    return tau + k["J"].T @ F


def _point_expressions(system: DualArmSystem, z, zd, zdd, q_ref, s2_floor: float):
    """τ (6), q̇ (6), q (6), cos q_i2 (2) at one state, symbolic."""
    kin = [_arm(system, i, z, zd, zdd, s2_floor) for i in range(2)]
    body = system.body
    Fz = ca.vertcat(
        body.mass * zdd[0], body.mass * zdd[1] + body.mass * body.gravity, body.inertia * zdd[2]
    )
    E = ca.horzcat(*[_e_transpose(k["rx"], k["ry"]).T for k in kin])  # (3, 6)
    F = E.T @ (_inv3(E @ E.T) @ Fz)
    tau = ca.vertcat(*[_arm_torque(system, i, kin[i], F[3 * i : 3 * i + 3]) for i in range(2)])
    qd = ca.vertcat(kin[0]["qd"], kin[1]["qd"])
    q = []
    for i, k in enumerate(kin):
        for j in range(3):
            r = q_ref[3 * i + j]
            cr, sr = ca.cos(r), ca.sin(r)
            dc = k["cq"][j] * cr + k["sq"][j] * sr
            ds = k["sq"][j] * cr - k["cq"][j] * sr
            q.append(r + ca.atan2(ds, dc))
    c2 = ca.vertcat(kin[0]["c2"], kin[1]["c2"])
    return tau, qd, ca.vertcat(*q), c2


def point_function(system: DualArmSystem, sin_margin: float = 0.0) -> ca.Function:
    """CasADi function ``point(z, zd, zdd, q_ref) -> (tau, qd, q, c2)`` of one state.

    Parameters
    ----------
    system : the controller's model (``ClosedLoop.model``)
    sin_margin : the square root in sin q_i2 is floored at ``(sin_margin / 2)²`` below which
        the reach constraint already excludes the state (0: no floor beyond 1e-12)

    Inputs z, zd, zdd (3,) object pose, velocity, acceleration; q_ref (6,) the joint angles
    to unwrap next to. Outputs τ (6,) [N m] the minimum-norm inverse dynamics, q̇ (6,) [rad/s],
    q (6,) [rad], and cos q_i2 (2,) of each arm's elbow.
    """
    if any(arm.n != 3 for arm in system.arms):
        raise ValueError("the free-path model needs 3-link arms")
    z, zd, zdd = ca.SX.sym("z", 3), ca.SX.sym("zd", 3), ca.SX.sym("zdd", 3)
    q_ref = ca.SX.sym("q_ref", 6)
    floor = max(1e-12, 0.25 * float(sin_margin) ** 2)
    tau, qd, q, c2 = _point_expressions(system, z, zd, zdd, q_ref, floor)
    return ca.Function(
        "point",
        [z, zd, zdd, q_ref],
        [tau, qd, q, c2],
        ["z", "zd", "zdd", "q_ref"],
        ["tau", "qd", "q", "c2"],
    )


def reach_bounds(system: DualArmSystem, sin_margin: float) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) (2,) bounds on cos q_i2 that keep each wrist inside its annulus and
    |sin q_i2| >= ``sin_margin``: |cos q_i2| <= √(1 - sin_margin²).

    cos q2 = (|w|² - l1² - l2²) / (2 l1 l2) runs from -1 at |w| = |l1 - l2| to 1 at
    |w| = l1 + l2, so the bounds are the annulus |w| ∈ [|l1 - l2| + ε1, l1 + l2 - ε2] with the
    ε that these cosines imply.
    """
    c = float(np.sqrt(1.0 - float(sin_margin) ** 2))
    return np.full(2, -c), np.full(2, c)


def _rotation6(theta: ca.SX) -> ca.SX:
    """blockdiag(R(θ), 1, R(θ), 1) (6, 6): object-frame arm wrenches to the base frame."""
    c, s = ca.cos(theta), ca.sin(theta)
    R = ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))
    return ca.diagcat(R, R)


def internal_map_function(system: DualArmSystem, sin_margin: float = 0.0) -> ca.Function:
    """CasADi function ``internal_map(z) -> M`` (6, 3): the joint torques [N m] of a unit
    internal wrench λ, M = J_Bᵀ N(θ) with N(θ) = blockdiag(R(θ), 1, R(θ), 1) N_obj
    (docs/architecture.md, *Load distribution and grasp limits*; the symbolic twin of
    :func:`dualarm.plan.path.path_samples._internal_maps`).

    λ is arm 1's internal wrench (f_x, f_y, m) in the object frame, N_obj the constant basis
    of null(E) of :func:`~dualarm.plan.path.path_samples.internal_wrench_basis`; J_i the arm
    Jacobians of the same closed-form inverse kinematics as :func:`point_function` (eq. 1).
    J_Bᵀ F_int moves nothing (Lemma 1), so τ_mn + M λ is the torque of any load distribution.
    """
    from dualarm.plan.path.path_samples import internal_wrench_basis

    z = ca.SX.sym("z", 3)
    zero = ca.SX.zeros(3)
    floor = max(1e-12, 0.25 * float(sin_margin) ** 2)
    J = [_arm(system, i, z, zero, zero, floor)["J"] for i in range(2)]
    N = _rotation6(z[2]) @ ca.DM(internal_wrench_basis(system))
    M = ca.vertcat(J[0].T @ N[0:3, :], J[1].T @ N[3:6, :])
    return ca.Function("internal_map", [z], [M], ["z"], ["M"])


def local_functions(
    system: DualArmSystem, sin_margin: float, intervals: int, *, internal: bool = False
) -> tuple[ca.Function, ca.Function, ca.Function]:
    """The NLP's constraint row (20,) of one point from its local variables w = (T, z_k, z'_k,
    z''_k, z''_{k+1}) (13,), its fraction σ in the interval, q_ref (6,) and τmax (6,);
    with its Jacobian (20, 13) and the upper triangle of the Hessian of λᵀ row (13, 13).

    The row is φ(s) of the physical state s = (z, z'/T, z''/T²) at the point, and the
    point's (z, z', z'') = L(σ) w[1:] is linear in the nodes, so the derivatives are
    chained by hand from those of φ in s (9 variables): about a third of the work of
    differentiating in w directly.

    ``internal`` (the optimal load distribution): w gains the point's internal wrench λ (3,)
    [N, N, N m] (w is then (16,)) and the torque rows become (τ_mn + M(z) λ) / τmax
    (:func:`internal_map_function`); φ is then differentiated in (s, λ) (12 variables) and λ
    enters w unchanged.
    """
    h = 1.0 / intervals
    nw = 16 if internal else 13
    w = ca.SX.sym("w", nw)
    sigma, q_ref, tmax = ca.SX.sym("sigma"), ca.SX.sym("q_ref", 6), ca.SX.sym("tmax", 6)
    lam = ca.SX.sym("lam", 20)
    T, nodes = w[0], w[1:13]
    d = sigma * h
    eye, zero = ca.SX.eye(3), ca.SX.zeros(3, 3)
    a3, a2 = d**3 / (6 * h), d**2 / (2 * h)
    L0 = ca.horzcat(eye, d * eye, (d**2 / 2 - a3) * eye, a3 * eye)
    L1 = ca.horzcat(zero, eye, (d - a2) * eye, a2 * eye)
    L2 = ca.horzcat(zero, zero, (1 - d / h) * eye, (d / h) * eye)
    y0, y1, y2 = L0 @ nodes, L1 @ nodes, L2 @ nodes
    sv = ca.SX.sym("s", 9)
    point = point_function(system, sin_margin)
    tau, qd, q, c2 = point(sv[0:3], sv[3:6], sv[6:9], q_ref)
    if internal:
        lv = ca.SX.sym("l", 3)
        tau = tau + internal_map_function(system, sin_margin)(sv[0:3]) @ lv
        sv_all = ca.vertcat(sv, lv)
    else:
        sv_all = sv
    phi = ca.vertcat(tau / tmax, qd, q, c2)
    phi_fn = ca.Function(
        "phi",
        [sv_all, q_ref, tmax, lam],
        [phi, ca.jacobian(phi, sv_all), ca.hessian(ca.dot(lam, phi), sv_all)[0]],
    )
    s = ca.vertcat(y0, y1 / T, y2 / T**2)
    if internal:
        s = ca.vertcat(s, w[13:16])
    row, Jp, Hp = phi_fn(s, q_ref, tmax, lam)
    Js = ca.horzcat(
        ca.vertcat(ca.SX.zeros(3), -y1 / T**2, -2 * y2 / T**3),
        ca.vertcat(L0, L1 / T, L2 / T**2),
    )
    if internal:
        Js = ca.diagcat(Js, eye)  # λ enters (s, λ) unchanged
    jac = Jp @ Js
    # second derivatives of s in w: only those involving T are nonzero
    gs = Jp.T @ lam
    g1, g2 = gs[3:6], gs[6:9]
    h_tt = ca.dot(g1, 2 * y1 / T**3) + ca.dot(g2, 6 * y2 / T**4)
    h_tn = -(L1.T @ g1) / T**2 - 2 * (L2.T @ g2) / T**3
    second = ca.vertcat(ca.horzcat(h_tt, h_tn.T), ca.horzcat(h_tn, ca.SX.zeros(12, 12)))
    if internal:
        second = ca.diagcat(second, ca.SX.zeros(3, 3))
    hess = ca.triu(Js.T @ Hp @ Js + second)
    args, names = [w, sigma, q_ref, tmax], ["w", "sigma", "q_ref", "tmax"]
    # the row itself without the λ-dependent parts
    row_only = ca.substitute(row, lam, ca.DM.zeros(20))
    jac_only = ca.substitute(jac, lam, ca.DM.zeros(20))
    f_row = ca.Function("row", args, [row_only], names, ["row"])
    f_jac = ca.Function("row_jac", args, [jac_only], names, ["jac"])
    f_hess = ca.Function("row_hess", [*args, lam], [hess], [*names, "lam"], ["hess"])
    return f_row, f_jac, f_hess
