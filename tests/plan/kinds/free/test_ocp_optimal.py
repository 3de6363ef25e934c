"""The free-path OCP with the load distribution free (``load_distribution = "optimal"``).

Every constraint point carries arm 1's internal wrench λ (3,) in the object frame and the
torque rows bound τ_mn + M(q, θ) λ, M = J_Bᵀ N(θ) (docs/architecture.md, *Load distribution
and grasp limits*). References here are independent of the CasADi model: the numpy model
(:class:`~dualarm.model.system.DualArmSystem`: inverse kinematics, inverse dynamics, J_B),
Lemma 1 (Aᵀ J_Bᵀ = E, so the internal torques move nothing: Aᵀ M = E N = 0), and the answers
of the min_norm OCP recorded before λ existed.

Measured on ``paper`` (shared 2-core machine): N = 8 gives T* = 0.7977 s with optimal against
1.1144 s (N = 10) with min_norm; at N = 100 the verified free motion is 0.69461 s against its own
OCP optimum 0.69418 s (+0.06 %) and topp's 0.72843 s.
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

import dualarm
from dualarm import DualArmError, DualArmSystem
from dualarm.plan.kinds.free import ocp_layout as layout
from dualarm.plan.kinds.free.ocp_model import internal_map_function, local_functions
from dualarm.plan.kinds.free.ocp_problem import FreePathProblem
from dualarm.plan.path.path_samples import internal_wrench_basis, object_to_base
from dualarm.scenario import GraspParams, as_array
from dualarm.sim import ClosedLoop

N_SMALL = 8
MIN_NORM_N = 10
MIN_NORM_T = float.fromhex("0x1.1d47dacf518e6p+0")
"""T* [s] of the min_norm OCP on paper at N = 10 (subpoints 1, nominal limits), recorded with
the code before λ was added (1.1143776661061167 s, 24 IPOPT iterations): the min_norm NLP is
the same expression graph, so the same IPOPT run, to the last bit (on this build of casadi)."""


def with_optimal(sc):
    return sc.replace(controller=dataclasses.replace(sc.controller, load_distribution="optimal"))


@pytest.fixture(scope="module")
def optimal_loop(paper) -> ClosedLoop:
    return ClosedLoop(with_optimal(paper))


@pytest.fixture(scope="module")
def small(optimal_loop):
    prob = FreePathProblem(optimal_loop, N_SMALL)
    return prob, prob.solve(optimal_loop.model.limits.tau_max)


def _numpy_internal_map(model: DualArmSystem, z: np.ndarray, q: np.ndarray) -> np.ndarray:
    """M (n, 6, 3) = J_B(q)ᵀ N(θ) from the numpy model: each column of N_obj turned into the
    base frame (forces rotate with θ, moments do not), then through J_Bᵀ."""
    N_obj = internal_wrench_basis(model)
    cols = [object_to_base(z[:, 2], np.broadcast_to(N_obj[:, c], (len(z), 6))) for c in range(3)]
    N = np.stack(cols, axis=-1)  # (n, 6, 3)
    return np.swapaxes(model.jacobian_B(q), -1, -2) @ N


def test_symbolic_internal_map_matches_numpy(paper, optimal_loop):
    """The CasADi M(z) equals the numpy J_Bᵀ N(θ) at random poses near the path to 1e-12 N m
    per unit λ: both are products of a few link lengths (<= 0.5 m) with sines and cosines,
    computed from the same pose by different routes (algebraic inverse kinematics against
    atan2 and trigonometric functions of q), so they differ by rounding only (~1e-16 relative
    to entries of order 1 m). Lemma 1 holds: Aᵀ M = 0."""
    model = optimal_loop.model
    rng = np.random.default_rng(3)
    n = 40
    z0, zf = as_array(paper.task.start), as_array(paper.task.goal)
    z = z0 + rng.uniform(0, 1, n)[:, None] * (zf - z0) + rng.normal(0, 0.03, (n, 3))
    q = model.joint_angles(z)
    M_np = _numpy_internal_map(model, z, q)
    f = internal_map_function(model, 0.1)
    M_ca = np.stack([np.array(f(z[k])) for k in range(n)])
    np.testing.assert_allclose(M_ca, M_np, rtol=0, atol=1e-12)
    assert np.abs(M_np).max() > 0.1  # not vacuous
    A, _ = model.velocity_maps(z, np.zeros_like(z), q)
    np.testing.assert_allclose(np.swapaxes(A, -1, -2) @ M_np, 0.0, atol=1e-12)


def test_hand_chained_derivatives_with_lambda(optimal_loop):
    """With λ among the local variables (16,), the hand-chained Jacobian and Hessian equal
    CasADi's own differentiation in w (rounding: 1e-9 relative to the largest entry)."""
    model = optimal_loop.model
    f_row, f_jac, f_hess = local_functions(model, 0.1, N_SMALL, internal=True)
    w = ca.SX.sym("w", 16)
    sg, qr, tm, lam = ca.SX.sym("s"), ca.SX.sym("q", 6), ca.SX.sym("t", 6), ca.SX.sym("l", 20)
    row = f_row(w, sg, qr, tm)
    jac_ad = ca.Function("j", [w, sg, qr, tm], [ca.jacobian(row, w)])
    hess_ad = ca.Function("h", [w, sg, qr, tm, lam], [ca.triu(ca.hessian(ca.dot(lam, row), w)[0])])
    rng = np.random.default_rng(1)
    z0 = as_array(optimal_loop.scenario.task.start)
    for sigma in (0.0, 0.5, 0.3):
        wv = np.concatenate(
            [[0.8], z0, rng.normal(0, 1, 3), rng.normal(0, 3, 6), rng.normal(0, 20, 3)]
        )
        args = [wv, sigma, optimal_loop.q_ref, model.limits.tau_max]
        lv = rng.normal(0, 1, 20)
        J, Ja = np.array(f_jac(*args)), np.array(jac_ad(*args))
        H, Ha = np.array(f_hess(*args, lv)), np.array(hess_ad(*args, lv))
        np.testing.assert_allclose(J, Ja, rtol=0, atol=1e-9 * np.abs(Ja).max())
        np.testing.assert_allclose(H, Ha, rtol=0, atol=1e-9 * np.abs(Ha).max())
        assert np.abs(J[:6, 13:]).max() > 0.01  # the torque rows do depend on λ


@pytest.mark.medium
def test_small_ocp_lambda_keeps_torques_inside(small):
    """N = 8: at every constraint point the OCP's λ keeps the numpy model's τ_mn + M λ inside
    τmax (IPOPT's tolerance, 1e-6), some joint saturates there, and τ_mn alone would not be
    inside: λ is what makes the motion feasible. It beats the min_norm OCP by far."""
    prob, sol = small
    assert sol.success and prob.internal
    assert prob.nx == layout.size(N_SMALL) + 3 * prob.n_points
    assert sol.internal.shape == (prob.n_points, 3)
    model = DualArmSystem(prob.closed_loop.scenario)
    tr = sol.trajectory()
    z, zd, zdd = tr.evaluate(prob.eval_u * sol.duration)
    q = model.joint_angles(z)
    tau_mn = model.inverse_dynamics(z, zd, zdd, q=q)
    M = _numpy_internal_map(model, z, q)
    tau = tau_mn + (M @ sol.internal[:, :, None])[:, :, 0]
    tmax = model.limits.tau_max
    ratio = np.abs(tau) / tmax
    assert ratio.max() <= 1.0 + 1e-6
    assert ratio.max() >= 0.999
    assert np.max(np.abs(tau_mn) / tmax) > 1.05
    assert sol.duration < 0.75 * MIN_NORM_T


def test_min_norm_unchanged(paper):
    """min_norm builds the NLP of before (no λ, the same rows) and IPOPT returns the same T*
    to the last bit."""
    loop = ClosedLoop(paper)
    prob = FreePathProblem(loop, MIN_NORM_N)
    assert not prob.internal and prob.nx == layout.size(MIN_NORM_N)
    sol = prob.solve(loop.model.limits.tau_max)
    assert sol.internal is None and sol.iterations == 24
    assert sol.duration == MIN_NORM_T


def test_grasp_limits_refused(paper):
    """optimal with [grasp] limits: one clear DualArmError before any work (exit 2 in the CLI)."""
    sc = with_optimal(paper).replace(
        grasp=GraspParams(normal_force=(0.0, 60.0), friction=0.8, moment_max=5.0)
    )
    with pytest.raises(DualArmError, match=r"\[grasp\] limits with load_distribution"):
        FreePathProblem(ClosedLoop(sc), N_SMALL)


@pytest.mark.slow
def test_free_optimal_beats_topp_and_meets_its_own_optimum(paper):
    """``optimize(paper, "free")`` with optimal (N = 100): verified on the closed loop, faster
    than topp with optimal (0.72843 s) and its straight-path bound (0.71701 s), within 2 % of
    its own OCP optimum (measured 0.69461 s against 0.69418 s)."""
    res = dualarm.optimize(with_optimal(paper), "free")
    assert res.feasible and res.load_distribution == "optimal"
    d = res.details
    assert res.duration < 0.72843 and d["ocp"]["bound_duration"] == pytest.approx(0.71701, abs=1e-4)
    assert res.duration <= 1.02 * d["free_path_bound"]
    assert d["ocp"]["within_limits"]


@pytest.mark.slow
def test_free_optimal_on_long_arms(long_arms):
    """The long-arms robot (tests/conftest.py: 1.0/0.6/0.2 m links, 25 N m
    motors, goal (1.2, 1.9, 0.4)) with optimal: verified, faster than its straight-path bound
    with optimal, within 2 % of its own OCP optimum (measured 0.67587 s against 0.67536 s; topp
    0.71900 s, straight bound 0.69513 s)."""
    sc = long_arms
    res = dualarm.optimize(with_optimal(sc), "free")
    d = res.details
    assert res.feasible and res.duration < d["ocp"]["bound_duration"]
    assert res.duration <= 1.02 * d["free_path_bound"]
