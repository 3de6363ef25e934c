"""Tests of planning with the internal wrench free, dualarm.plan.path.distributed_path.

Measured on ``paper`` (2-core machine, 400 intervals, collocation): min_norm 1.163179 s (toppra
with the same collocation grid: 1.163179 s, 2.5e-7 apart; toppra's interpolation bound at 1000
points: 1.16377 s, 0.05 % above); optimal 0.715678 s (the independent reference of NOTES.md:
0.7157 s); with normal_force [0, 60], friction 0.8, moment_max 5: optimal 1.246307 s (notes:
1.246 s), min_norm infeasible. Second robot (bases at y = 0.7, links 1.4 x heavier, object
4 kg): min_norm 2.7933 s, optimal 0.9047 s. Quintic exact open loop: min_norm 1.62100 s (the
same as PathProfile), optimal 1.00759 s; cubic 1.81820 s / 1.09573 s. The tolerances below are
drawn from these numbers.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.linalg import null_space
from scipy.optimize import linprog

from dualarm import DualArmError, DualArmSystem, InfeasibleError
from dualarm.plan.kinds.topp.phase_lp import PathLP
from dualarm.plan.path.distributed_path import (
    DistributedProfile,
    GraspLimits,
    distributed_polynomial_optimum,
    distributed_time_optimal,
    internal_torque_map,
    internal_wrench_basis,
    object_to_base,
)
from dualarm.plan.path.toppra_bound import time_optimal_bound
from dualarm.plan.search.path_profile import PathProfile
from dualarm.scenario import as_array
from dualarm.sim import ClosedLoop

GRASP = GraspLimits(normal_force=(0.0, 60.0), friction=0.8, moment_max=5.0)


@pytest.fixture(scope="module")
def system(paper) -> DualArmSystem:
    return DualArmSystem(paper)


@pytest.fixture(scope="module")
def min_norm(paper, system) -> DistributedProfile:
    return distributed_time_optimal(paper, "min_norm", system=system)


@pytest.fixture(scope="module")
def optimal(paper, system) -> DistributedProfile:
    return distributed_time_optimal(paper, "optimal", system=system)


@pytest.fixture(scope="module")
def grasped(paper, system) -> DistributedProfile:
    return distributed_time_optimal(paper, "optimal", GRASP, system=system)


def _second_robot(paper):
    """Arms' bases lowered to y = 0.7 m, links 1.4 x heavier, a 4 kg object."""
    arms = tuple(
        dataclasses.replace(
            a,
            base=(a.base[0], 0.7),
            link_masses=tuple(1.4 * m for m in a.link_masses),
            link_inertias=tuple(1.4 * i for i in a.link_inertias),
        )
        for a in paper.arms
    )
    return paper.replace(arms=arms, object=dataclasses.replace(paper.object, mass=4.0))


def _states(sc, s, x, u):
    """z, ż, z̈ along the straight path at s with ṡ² = x, s̈ = u."""
    z0 = as_array(sc.task.start)
    delta = as_array(sc.task.goal) - z0
    sd = np.sqrt(np.maximum(x, 0.0))
    return z0 + s[:, None] * delta, sd[:, None] * delta, u[:, None] * delta


def _independent(system, sc, prof):
    """τ and the contact wrenches from DualArmSystem.inverse_dynamics plus J_Bᵀ F_int, with
    F_int turned to the base frame here."""
    z, zd, zdd = _states(sc, prof.s, prof.x, prof.u)
    tau, F = system.inverse_dynamics(z, zd, zdd, return_wrench=True)
    fint = object_to_base(z[:, 2], prof.internal_object.reshape(-1, 6))
    JB = system.jacobian_B(system.joint_angles(z))
    tau = tau + (np.swapaxes(JB, -1, -2) @ fint[..., None])[..., 0]
    return z, tau, F + fint, fint


# ------------------------------------------------------------------------------ the bound
def test_min_norm_reproduces_toppra(paper, min_norm):
    """Within 0.1 % of toppra's bound at 1000 points (interpolation; 0.05 % measured: the two
    discretisations differ at first order in the grid) and, on the same 401-point grid with
    toppra's collocation, within 1e-5 (2.5e-7 measured; toppra's seidel solver tolerance)."""
    bound = time_optimal_bound(paper, grid_points=1000)
    assert min_norm.duration == pytest.approx(bound.duration, rel=1e-3)
    assert np.all(min_norm.lam == 0.0) and np.all(min_norm.internal_base == 0.0)
    loop = ClosedLoop(paper)
    lim = loop.model.limits
    import toppra.algorithm as algo
    from toppra.constraint import DiscretizationType, LinearConstraint

    from dualarm.plan.path.straight_path import StraightPath, path_coefficients

    s = min_norm.s
    a, b, c, V = path_coefficients(loop, s)
    F = np.vstack([np.eye(6), -np.eye(6)])
    g = np.concatenate([lim.tau_max, lim.tau_max])

    class Torque(LinearConstraint):
        def __init__(self):
            super().__init__()
            self.dof = 3
            self.set_discretization_type(DiscretizationType.Collocation)

        def compute_constraint_params(self, path, gridpoints):
            n = len(s)
            return a, b, c, np.broadcast_to(F, (n, 12, 6)), np.broadcast_to(g, (n, 12)), None, None

    class Velocity(LinearConstraint):
        def __init__(self):
            super().__init__()
            self.dof = 3

        def compute_constraint_params(self, path, gridpoints):
            xm = np.minimum(np.min(lim.qd_max / np.abs(V), axis=1), 1e8) ** 2
            return None, None, None, None, None, None, np.stack([np.zeros(len(s)), xm], 1)

    z0 = as_array(paper.task.start)
    path = StraightPath(z0, as_array(paper.task.goal) - z0)
    inst = algo.TOPPRA([Torque(), Velocity()], path, gridpoints=s, solver_wrapper="seidel")
    _, sd, _ = inst.compute_parameterization(0.0, 0.0)
    T = float(np.sum(2.0 * np.diff(s) / (sd[:-1] + sd[1:])))
    assert min_norm.duration == pytest.approx(T, rel=1e-5)
    assert min_norm.wall_time < 10.0  # ~1.0-1.3 s measured; generous on a shared machine


def test_optimal_matches_the_independent_reference(optimal, min_norm):
    """Within 0.5 % of NOTES.md's independent 0.7157 s (0.003 % measured)."""
    assert optimal.duration == pytest.approx(0.7157, rel=5e-3)
    assert optimal.duration < 0.65 * min_norm.duration
    # the notes: internal forces below ~40-45 N, moments below ~20 N m
    assert np.abs(optimal.internal_object[..., :2]).max() < 60.0
    assert np.abs(optimal.internal_object[..., 2]).max() < 30.0
    assert any("torque" in b for b in optimal.binding)
    assert optimal.x[0] == optimal.x[-1] == 0.0 and np.all(optimal.x[1:-1] > 0)
    d = optimal.to_dict()
    assert d["distribution"] == "optimal" and d["grid_points"] == 401


@pytest.mark.parametrize("which", ["min_norm", "optimal", "grasped"])
def test_returned_distribution_meets_the_limits(request, paper, system, which):
    """Independent evaluation at every grid point: DualArmSystem.inverse_dynamics (minimum
    norm) plus J_Bᵀ F_int. The LP solutions are vertices, so only rounding remains: |τ| within
    τmax (1 + 1e-9); the returned τ equals the independent one to 1e-8 N m; E F_int = 0 to
    1e-9 N (N m); the contact wrenches within the grasp limits to 1e-7 N."""
    prof = request.getfixturevalue(which)
    z, tau, F, fint = _independent(system, paper, prof)
    tmax = system.limits.tau_max
    assert np.all(np.abs(tau) <= tmax * (1 + 1e-9))
    np.testing.assert_allclose(tau, prof.tau, rtol=0, atol=1e-8)
    E = system.grasp_matrix(z)
    assert np.abs((E @ fint[..., None])[..., 0]).max() < 1e-9
    np.testing.assert_allclose(fint.reshape(-1, 2, 3), prof.internal_base, rtol=0, atol=1e-9)
    # the internal wrench turns with the object; moments stay
    np.testing.assert_allclose(prof.internal_object[..., 2], prof.internal_base[..., 2], atol=0)
    qd = system.velocity_maps(z, _states(paper, prof.s, prof.x, prof.u)[1])[0]
    assert np.all(np.abs(prof.qd) <= system.limits.qd_max)
    assert qd.shape == (len(prof.s), 6, 3)
    cf = system.contact_frame_wrenches(z, F)
    np.testing.assert_allclose(cf, prof.contact, rtol=0, atol=1e-8)
    if which == "grasped":
        f, t, m = cf[..., 0], cf[..., 1], cf[..., 2]
        assert np.all(f >= -1e-7) and np.all(f <= 60.0 + 1e-7)
        assert np.all(np.abs(t) <= 0.8 * f + 1e-7)
        assert np.all(np.abs(m) <= 5.0 + 1e-7)
        assert any("grasp" in b for b in prof.binding)


def test_grasp_limits(paper, system, grasped):
    """About NOTES.md's 1.246 s (0.5 %; 0.02 % measured); min_norm has no motion at all and
    says where and why."""
    assert grasped.duration == pytest.approx(1.246, rel=5e-3)
    with pytest.raises(
        InfeasibleError, match=r"minimum-norm.*s = \d\.\d{4}.*grasp friction of arm [12]"
    ):
        distributed_time_optimal(paper, "min_norm", GRASP, system=system)


# ------------------------------------------------------------------------------ optimality
def _feasible(system, sc, s, x, u, free: bool) -> bool:
    """Point feasibility from the model alone: some μ with |τ_min-norm + J_Bᵀ N μ| <= τmax,
    N = null(E(z)) by SVD here (not the module's basis)."""
    z, zd, zdd = _states(sc, np.array([s]), np.array([x]), np.array([u]))
    tau0 = system.inverse_dynamics(z, zd, zdd)[0]
    tmax = system.limits.tau_max
    if not free:
        return bool(np.all(np.abs(tau0) <= tmax * (1 + 1e-9)))
    N = null_space(system.grasp_matrix(z[0]))
    M = system.jacobian_B(system.joint_angles(z[0])).T @ N
    res = linprog(
        np.zeros(3),
        A_ub=np.vstack([M, -M]),
        b_ub=np.concatenate([tmax - tau0, tmax + tau0]),
        bounds=[(None, None)] * 3,
        method="highs",
    )
    return res.status == 0


@pytest.mark.parametrize("distribution", ["min_norm", "optimal"])
def test_coarse_profile_cannot_be_raised_anywhere(paper, system, distribution):
    """20 intervals: raising ṡ² by 1 % at any interior grid point (none is at a velocity limit)
    makes point i-1 or i infeasible under the collocation constraints, checked independently."""
    prof = distributed_time_optimal(paper, distribution, intervals=20, system=system)
    free = distribution == "optimal"
    s, x, ds = prof.s, prof.x, np.diff(prof.s)
    for i in range(len(s) - 1):  # the profile itself is feasible
        assert _feasible(system, paper, s[i], x[i], (x[i + 1] - x[i]) / (2 * ds[i]), free)
    for i in range(1, len(s) - 1):
        assert "joint velocity" not in prof.binding[i]
        y = x.copy()
        y[i] *= 1.01
        ok = [
            _feasible(system, paper, s[k], y[k], (y[k + 1] - y[k]) / (2 * ds[k]), free)
            for k in (i - 1, i)
        ]
        assert not all(ok), f"ṡ² at s = {s[i]} could be 1 % higher"


def test_agrees_with_one_global_lp(paper, system):
    """The same collocation problem as one LP over every x_i and μ_i (null(E) by SVD, torque
    coefficients from DualArmSystem), max Σ x_i: the greedy TOPP-RA profile is the largest
    point by point, so both agree (1e-6 relative in T; LP tolerances)."""
    n_int = 20
    prof = distributed_time_optimal(paper, "optimal", intervals=n_int, system=system)
    s = prof.s
    n = len(s)
    z, _, _ = _states(paper, s, np.zeros(n), np.zeros(n))
    z0 = as_array(paper.task.start)
    delta = as_array(paper.task.goal) - z0
    dirn = np.broadcast_to(delta, z.shape)
    zero = np.zeros_like(z)
    c = system.inverse_dynamics(z, zero, zero)
    a = system.inverse_dynamics(z, zero, dirn) - c
    b = system.inverse_dynamics(z, dirn, zero) - c
    q = system.joint_angles(z)
    JB = system.jacobian_B(q)
    tmax = system.limits.tau_max
    # variables: x_0..x_{n-1}, u_last, μ (3 per point)
    nv = n + 1 + 3 * n
    A, rhs = [], []
    ds = np.diff(s)
    for i in range(n):
        N = null_space(system.grasp_matrix(z[i]))
        M = JB[i].T @ N
        row = np.zeros((6, nv))
        if i < n - 1:  # u_i = (x_{i+1} - x_i) / (2 Δs)
            row[:, i] += b[i] - a[i] / (2 * ds[i])
            row[:, i + 1] += a[i] / (2 * ds[i])
        else:
            row[:, i] += b[i]
            row[:, n] += a[i]
        row[:, n + 1 + 3 * i : n + 4 + 3 * i] = M
        A += [row, -row]
        rhs += [tmax - c[i], tmax + c[i]]
    bounds = [(0.0, 0.0)] + [(0.0, None)] * (n - 2) + [(0.0, 0.0)] + [(None, None)] * (1 + 3 * n)
    obj = np.zeros(nv)
    obj[:n] = -1.0
    res = linprog(obj, A_ub=np.vstack(A), b_ub=np.concatenate(rhs), bounds=bounds, method="highs")
    assert res.status == 0
    x = res.x[:n]
    sd = np.sqrt(np.maximum(x, 0.0))
    T = float(np.sum(2 * ds / (sd[:-1] + sd[1:])))
    assert prof.duration == pytest.approx(T, rel=1e-6)
    np.testing.assert_allclose(prof.x, x, rtol=1e-6, atol=1e-9)


# ----------------------------------------------------------------------------- other robot
def test_second_robot_optimal_beats_min_norm(paper):
    """On a heavier robot the free distribution is about 3 x faster (2.79 vs 0.90 s measured),
    and its λ meets the limits there too (same independent check, 1e-9 relative)."""
    sc = _second_robot(paper)
    system = DualArmSystem(sc)
    mn = distributed_time_optimal(sc, "min_norm", intervals=100, system=system)
    op = distributed_time_optimal(sc, "optimal", intervals=100, system=system)
    assert op.duration < 0.5 * mn.duration
    _, tau, _, _ = _independent(system, sc, op)
    assert np.all(np.abs(tau) <= system.limits.tau_max * (1 + 1e-9))


# --------------------------------------------------------------------------- other inputs
def test_internal_basis_is_in_the_null_space(system):
    N = internal_wrench_basis(system)
    for th in (0.0, 0.3, -1.2):
        z = np.array([0.9, 1.5, th])
        E = system.grasp_matrix(z)
        R = object_to_base(th, N.T).T
        assert np.abs(E @ R).max() < 1e-12
    assert np.linalg.matrix_rank(N) == 3
    M, basis = internal_torque_map(system, np.linspace(0, 1, 5))
    assert M.shape == (5, 6, 3) and np.array_equal(basis, N)


def test_bad_arguments_raise(paper, system):
    with pytest.raises(DualArmError, match="intervals"):
        distributed_time_optimal(paper, "optimal", intervals=1, system=system)
    with pytest.raises(DualArmError, match="distribution"):
        distributed_time_optimal(paper, "squeeze", system=system)
    with pytest.raises(DualArmError, match="normal_force"):
        GraspLimits((60.0, 0.0))
    with pytest.raises(DualArmError, match="friction"):
        GraspLimits((0.0, 60.0), friction=-0.1)
    with pytest.raises(DualArmError, match="moment_max"):
        GraspLimits((0.0, 60.0), moment_max=-1.0)
    tmax = system.limits.tau_max
    with pytest.raises(DualArmError, match="lower limit above"):
        distributed_time_optimal(paper, "optimal", intervals=10, upper=-tmax, lower=tmax)
    with pytest.raises(DualArmError, match="shape"):
        distributed_time_optimal(paper, "optimal", intervals=10, upper=np.ones(5))
    with pytest.raises(InfeasibleError, match="torque"):  # gravity needs ~68 % of joint 1
        distributed_time_optimal(
            paper, "min_norm", intervals=10, upper=0.5 * tmax, lower=-0.5 * tmax
        )


def test_shrunk_limits_along_s_are_honoured(paper, system):
    """Limits (n, 6) varying along s, as the topp kind's learned margins: slower, and met
    (1e-9 relative)."""
    n = 101
    tmax = system.limits.tau_max
    up = np.broadcast_to(tmax * np.linspace(1.0, 0.9, n)[:, None], (n, 6))
    prof = distributed_time_optimal(
        paper, "optimal", intervals=n - 1, upper=up, lower=-up, system=system
    )
    full = distributed_time_optimal(paper, "optimal", intervals=n - 1, system=system)
    assert prof.duration > full.duration
    assert np.all(np.abs(prof.tau) <= up * (1 + 1e-9))


# -------------------------------------------------------------------------- polynomial laws
@pytest.mark.medium
@pytest.mark.parametrize("kind", ["cubic", "quintic"])
def test_polynomial_optimum(paper, system, kind):
    """min_norm equals PathProfile's exact optimum (1e-9 relative: the same G̃, D, V and the
    same polish); optimal is faster and its λ_u meets the limits at every grid u (1e-9)."""
    profile = PathProfile(ClosedLoop(paper), kind, n=2001)
    T_ref = profile.required_duration()[0]
    mn = distributed_polynomial_optimum(profile, "min_norm", system=system)
    assert mn.duration == pytest.approx(T_ref, rel=1e-9)
    op = distributed_polynomial_optimum(profile, "optimal", system=system)
    assert op.duration < 0.7 * mn.duration
    # independent: τ of the time law at T* plus J_Bᵀ F_int
    T = op.duration
    s, sd, sdd = (v[:, 0] for v in profile.unit.evaluate(op.u))
    z0 = as_array(paper.task.start)
    delta = as_array(paper.task.goal) - z0
    z = z0 + s[:, None] * delta
    tau = system.inverse_dynamics(z, sd[:, None] * delta / T, sdd[:, None] * delta / T**2)
    fint = object_to_base(z[:, 2], op.internal_object.reshape(-1, 6))
    tau = (
        tau
        + (np.swapaxes(system.jacobian_B(system.joint_angles(z)), -1, -2) @ fint[..., None])[..., 0]
    )
    assert np.all(np.abs(tau) <= system.limits.tau_max * (1 + 1e-9))
    np.testing.assert_allclose(tau, op.tau, rtol=0, atol=1e-8)
    assert op.binding
    # grasp limits: min_norm has none, optimal does
    with pytest.raises(InfeasibleError, match="grasp friction"):
        distributed_polynomial_optimum(profile, "min_norm", GRASP, system=system)
    g = distributed_polynomial_optimum(profile, "optimal", GRASP, system=system)
    assert g.duration > op.duration
    f, t = g.contact[..., 0], g.contact[..., 1]
    assert np.all(f >= -1e-7) and np.all(np.abs(t) <= 0.8 * f + 1e-7)


# --------------------------------------------------------------------------------- phase LP
def test_phase_lp_with_the_distribution_free(paper, optimal):
    """The spline LP with λ at its 1001 grid points: within 0.5 % of TOPP-RA's optimal
    (0.7151 vs 0.7157 s measured: its grid is finer), its λ meets the torque limits at every
    grid point (1e-9 relative), and min_norm returns no λ."""
    loop = ClosedLoop(paper)
    tmax = loop.model.limits.tau_max
    assert PathLP(loop).solve(tmax, -tmax).internal is None
    lp = PathLP(loop, distribution="optimal")
    prof = lp.solve(tmax, -tmax)
    assert prof.duration == pytest.approx(optimal.duration, rel=5e-3)
    system = loop.model
    z0 = as_array(paper.task.start)
    delta = as_array(paper.task.goal) - z0
    z = z0 + lp.s[:, None] * delta
    tau = system.inverse_dynamics(z, prof.sd[:, None] * delta, prof.sdd[:, None] * delta)
    M, N = internal_torque_map(system, lp.s)
    tau = tau + (M @ prof.internal[..., None])[..., 0]
    assert np.all(np.abs(tau) <= tmax * (1 + 1e-9))
    np.testing.assert_allclose(prof.internal_wrench.reshape(-1, 6), prof.internal @ N.T, atol=1e-12)
    with pytest.raises(DualArmError, match="distribution"):
        PathLP(loop, distribution="squeeze")
