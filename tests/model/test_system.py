"""DualArmSystem on the ``paper`` scenario: Lemma 1, eq. 1 by finite differences, the grasp, the
paper's path, inverse/forward dynamics, batching, contact frames and the UnreachableError cases."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dualarm
from dualarm.model import pseudo_inverse


# ---- helpers ----------------------------------------------------------------------------------
def _ends(paper):
    return np.asarray(paper.task.start, float), np.asarray(paper.task.goal, float)


def _poses_near_path(paper, rng, n: int) -> np.ndarray:
    """(n, 3) poses on the straight start-goal segment plus small offsets (1 cm, 0.02 rad)."""
    z0, zf = _ends(paper)
    u = rng.uniform(0.0, 1.0, n)
    return z0 + u[:, None] * (zf - z0) + rng.normal(0.0, [0.01, 0.01, 0.02], (n, 3))


def _wrap(a):
    return np.angle(np.exp(1j * np.asarray(a)))


T_MOTION = 2.0  # duration of the smooth test motion [s]
WIGGLE_AMP = np.array([0.02, 0.015, 0.05])  # [m, m, rad]
WIGGLE_FREQ = np.array([2.0, 3.0, 1.5])  # [rad/s]


def _motion(paper, t: float):
    """A smooth object motion z(t) and its exact ż, z̈: straight path with a (1 - cos) time law
    plus small sinusoids."""
    z0, zf = _ends(paper)
    w = np.pi / T_MOTION
    s, sd, sdd = (1 - np.cos(w * t)) / 2, w * np.sin(w * t) / 2, w**2 * np.cos(w * t) / 2
    a, f = WIGGLE_AMP, WIGGLE_FREQ
    z = z0 + s * (zf - z0) + a * np.sin(f * t)
    zd = sd * (zf - z0) + a * f * np.cos(f * t)
    zdd = sdd * (zf - z0) - a * f**2 * np.sin(f * t)
    return z, zd, zdd


# ---- Lemma 1 ----------------------------------------------------------------------------------
def test_lemma_1(paper, paper_system):
    rng = np.random.default_rng(1)
    for z in _poses_near_path(paper, rng, 30):
        zd = rng.normal(0.0, 0.5, 3)
        A, _ = paper_system.velocity_maps(z, zd)
        q = paper_system.joint_angles(z)
        J_B = paper_system.jacobian_B(q)
        E = paper_system.grasp_matrix(z)
        # 1e-12: exact algebraic identities, entries O(1), round-off ~1e-15 (J well conditioned
        # near the path, |sin θ_i2| >= 0.5)
        np.testing.assert_allclose(A.T @ J_B.T, E, rtol=0, atol=1e-12)
        np.testing.assert_allclose(E @ pseudo_inverse(E), np.eye(3), rtol=0, atol=1e-12)
        np.testing.assert_allclose(A.T @ J_B.T @ pseudo_inverse(E), np.eye(3), rtol=0, atol=1e-12)


# ---- eq. 1 by finite differences --------------------------------------------------------------
def test_velocity_maps_match_finite_differences(paper, paper_system):
    rng = np.random.default_rng(2)
    for t in rng.uniform(0.0, T_MOTION, 8):
        z, zd, zdd = _motion(paper, t)
        q = paper_system.joint_angles(z)

        def q_at(tt, ref=q):
            return paper_system.joint_angles(_motion(paper, tt)[0], reference=ref)

        A, B = paper_system.velocity_maps(z, zd)
        # first derivative, h = 1e-5 s: truncation h²|q⃛|/6 ~ 1e-10, round-off eps|q|/h ~ 1e-10
        # (measured 1.1e-10)
        h1 = 1e-5
        qd_fd = (q_at(t + h1) - q_at(t - h1)) / (2 * h1)
        # tolerance 1e-6 [rad/s]: ~4 orders above the FD error, |q̇| ~ 1.6
        np.testing.assert_allclose(A @ zd, qd_fd, rtol=0, atol=1e-6)
        # second derivative, h = 3e-4 s balances truncation h²|q⁗|/12 ~ 1.5e-7 (|q⁗| ~ 20 here;
        # measured error 1.6e-6 at h = 1e-3) against round-off 4 eps|q|/h² ~ 5e-8, which grows
        # as 1/h² (measured 2.7e-6 at h = 3e-5)
        h2 = 3e-4
        qdd_fd = (q_at(t + h2) - 2 * q + q_at(t - h2)) / h2**2
        # tolerance 1e-5 [rad/s²]: ~60x the FD error observed (1.6e-7), |q̈| ~ 2
        np.testing.assert_allclose(A @ zdd + B @ zd, qdd_fd, rtol=0, atol=1e-5)


# ---- grasp ------------------------------------------------------------------------------------
def test_grasp_forward_kinematics_round_trip(paper, paper_system):
    rng = np.random.default_rng(3)
    for z in _poses_near_path(paper, rng, 20):
        q = paper_system.joint_angles(z)
        ee = paper_system.end_effector_poses(z)
        for i, arm in enumerate(paper_system.arms):
            fk = arm.forward_kinematics(q[3 * i : 3 * i + 3])
            # 1e-12: IK then FK in closed form, lengths O(1) m, round-off ~1e-15
            np.testing.assert_allclose(fk[:2], ee[i, :2], rtol=0, atol=1e-12)
            assert abs(_wrap(fk[2] - ee[i, 2])) < 1e-12  # angles compared modulo 2π
            back = paper_system.object_pose(q, arm=i)
            np.testing.assert_allclose(back[:2], z[:2], rtol=0, atol=1e-12)
            assert abs(_wrap(back[2] - z[2])) < 1e-12


# ---- the paper's straight path ----------------------------------------------------------------
def test_straight_path_inside_limits_continuous_and_nonsingular(paper, paper_system):
    z0, zf = _ends(paper)
    u = np.linspace(0.0, 1.0, 2001)
    Z = z0 + u[:, None] * (zf - z0)
    q = paper_system.joint_angles(Z, check_limits=True)  # (N, 3): unwrapped along the path
    assert q.shape == (2001, 6)
    assert np.all(q >= paper_system.joint_min) and np.all(q <= paper_system.joint_max)
    table1 = np.concatenate([paper.arms[0].joint_min, paper.arms[1].joint_min])
    np.testing.assert_array_equal(paper_system.joint_min, table1)
    # continuity: path step 0.47 mm / 0.26 mrad; the joints move < 1.2 mrad per sample, a 2π
    # wrap or a branch flip would jump by > 0.01 rad
    assert np.abs(np.diff(q, axis=0)).max() < 0.01
    # away from the singularity (NOTES: min |sin θ_i2| ≈ 0.53)
    assert np.abs(np.sin(q[:, [1, 4]])).min() >= 0.5
    # the path's first sample is the start configuration
    np.testing.assert_allclose(q[0], paper_system.start_configuration, rtol=0, atol=1e-12)


# ---- inverse and forward dynamics -------------------------------------------------------------
def test_inverse_dynamics_at_rest_is_static_gravity_distribution(paper, paper_system):
    rng = np.random.default_rng(4)
    zero = np.zeros(3)
    for z in _poses_near_path(paper, rng, 10):
        tau = paper_system.inverse_dynamics(z, zero, zero)
        A, _ = paper_system.velocity_maps(z, zero)
        q = paper_system.joint_angles(z)
        _, _, G = paper_system.arm_dynamics(q, np.zeros(6))
        _, _, gz = paper_system.object_dynamics(z, zero)
        # Aᵀ τ = Aᵀ G + Aᵀ J_Bᵀ E⁺ g_z = Aᵀ G + g_z (Lemma 1); 1e-10: torques O(20) N m,
        # round-off ~1e-14
        np.testing.assert_allclose(A.T @ tau, A.T @ G + gz, rtol=0, atol=1e-10)
        # and τ itself is G plus the transposed-Jacobian map of the minimum-norm grasp forces
        E = paper_system.grasp_matrix(z)
        F = np.linalg.pinv(E) @ gz
        J_B = paper_system.jacobian_B(q)
        np.testing.assert_allclose(tau, G + J_B.T @ F, rtol=0, atol=1e-10)


def test_forward_dynamics_inverts_inverse_dynamics(paper, paper_system):
    rng = np.random.default_rng(5)
    for z in _poses_near_path(paper, rng, 10):
        zd = rng.normal(0.0, 0.5, 3)
        zdd = rng.normal(0.0, 2.0, 3)
        tau, F_id = paper_system.inverse_dynamics(z, zd, zdd, return_wrench=True)
        zdd_back, F_fd = paper_system.forward_dynamics(z, zd, tau)
        # 1e-9: a 3x3 and a 6x6 well-conditioned solve on O(30) torques, round-off ~1e-13
        np.testing.assert_allclose(zdd_back, zdd, rtol=0, atol=1e-9)
        # the minimum-norm wrench F = E⁺ F_z, computed independently with an SVD pseudo-inverse
        Hz, Cz, gz = paper_system.object_dynamics(z, zd)
        F_min = np.linalg.pinv(paper_system.grasp_matrix(z)) @ (Hz @ zdd + Cz @ zd + gz)
        # 1e-8: forces O(10) N, recovered by a solve with J_Bᵀ, round-off ~1e-13
        np.testing.assert_allclose(F_id, F_min, rtol=0, atol=1e-8)
        np.testing.assert_allclose(F_fd, F_min, rtol=0, atol=1e-8)


# ---- batching ---------------------------------------------------------------------------------
def test_batched_calls_equal_single_calls(paper, paper_system):
    rng = np.random.default_rng(6)
    Z = _poses_near_path(paper, rng, 5)
    Zd = rng.normal(0.0, 0.5, (5, 3))
    Zdd = rng.normal(0.0, 2.0, (5, 3))
    Q = paper_system.joint_angles(Z)
    Qd = rng.normal(0.0, 1.0, (5, 6))
    A, B = paper_system.velocity_maps(Z, Zd)
    H, C, G = paper_system.arm_dynamics(Q, Qd)
    tau = paper_system.inverse_dynamics(Z, Zd, Zdd)
    assert A.shape == B.shape == (5, 6, 3)
    assert H.shape == C.shape == (5, 6, 6) and G.shape == (5, 6) and tau.shape == (5, 6)
    for k in range(5):
        Ak, Bk = paper_system.velocity_maps(Z[k], Zd[k])
        Hk, Ck, Gk = paper_system.arm_dynamics(Q[k], Qd[k])
        # 1e-12: the same arithmetic batched or not (batched LAPACK may round differently)
        np.testing.assert_allclose(A[k], Ak, rtol=0, atol=1e-12)
        np.testing.assert_allclose(B[k], Bk, rtol=0, atol=1e-12)
        np.testing.assert_allclose(H[k], Hk, rtol=0, atol=1e-12)
        np.testing.assert_allclose(C[k], Ck, rtol=0, atol=1e-12)
        np.testing.assert_allclose(G[k], Gk, rtol=0, atol=1e-12)
        # torques O(30) N m: 1e-10 for the same reason
        np.testing.assert_allclose(
            tau[k], paper_system.inverse_dynamics(Z[k], Zd[k], Zdd[k]), rtol=0, atol=1e-10
        )


# ---- contact frame ----------------------------------------------------------------------------
def test_pure_squeeze_in_contact_frame(paper, paper_system):
    rng = np.random.default_rng(7)
    for z in _poses_near_path(paper, rng, 5):
        F = paper_system.grasp.squeeze_wrench(z, np.array([10.0, 10.0]))
        E = paper_system.grasp_matrix(z)
        # 1e-12: the two pushes cancel exactly up to round-off (forces 10 N, lever 0.15 m)
        np.testing.assert_allclose(E @ F, np.zeros(3), rtol=0, atol=1e-12)
        cf = paper_system.contact_frame_wrenches(z, F)
        assert cf.shape == (2, 3)
        # (f, λ, m) = (+10, 0, 0) on both contacts, 1e-12 for round-off
        np.testing.assert_allclose(cf, [[10.0, 0.0, 0.0], [10.0, 0.0, 0.0]], rtol=0, atol=1e-12)


# ---- errors -----------------------------------------------------------------------------------
def test_far_pose_is_out_of_reach(paper_system):
    z = np.array([5.0, 5.0, 0.0])
    with pytest.raises(dualarm.UnreachableError, match="out of reach") as info:
        paper_system.joint_angles(z)
    assert "arm 1" in str(info.value) or "arm 2" in str(info.value)
    assert info.value.arm in (1, 2)
    # batched: the bad pose is found inside a path too
    z0 = np.asarray(paper_system.scenario.task.start)
    with pytest.raises(dualarm.UnreachableError, match="out of reach"):
        paper_system.joint_angles(np.stack([z0, z, z0]))


def test_right_arm_out_of_reach_names_arm_2(paper_system):
    # object low and to the right: arm 1's wrist is 0.58 m from its base (reachable), arm 2's
    # wrist only 0.32 m from its base, inside the hole of radius l1 - l2 = 0.5 m
    z = np.array([1.3, 1.0, 0.0])
    with pytest.raises(dualarm.UnreachableError, match=r"arm 2 .*out of reach"):
        paper_system.joint_angles(z)


def test_stretched_arm_is_singular(paper, paper_system):
    arm = paper.arms[0]
    l1, l2, l3 = arm.link_lengths
    # θ = 0, y at the base height: arm 1's end-effector sits at x + grasp_x, its wrist l3 further
    # left, so the wrist is l1 + l2 from the base when x = base_x + l1 + l2 + l3 - grasp_x.
    # Step in by 1e-12 m so that round-off cannot push cos θ_12 above 1 (|sin θ_12| ~ 2e-6).
    x = arm.base[0] + l1 + l2 + l3 - arm.grasp_point[0] - 1e-12
    z = np.array([x, arm.base[1], 0.0])
    with pytest.raises(dualarm.UnreachableError, match="singular") as info:
        paper_system.joint_angles(z)
    assert info.value.arm == 1 and "arm 1" in str(info.value)


def test_joint_limit_violation(paper, paper_system):
    # rotating the object by -2 rad at the start position drives θ_13 (by continuity) to about
    # -1.9 rad, below Table 1's -1.5 rad, while the pose stays reachable
    z = np.asarray(paper.task.start) + np.array([0.0, 0.0, -2.0])
    q = paper_system.joint_angles(z)  # no check: returns angles
    assert np.any(q < paper_system.joint_min)
    with pytest.raises(dualarm.UnreachableError, match="joint limit"):
        paper_system.joint_angles(z, check_limits=True)
    with pytest.raises(dualarm.UnreachableError, match="joint limit"):
        paper_system.joint_angles(np.stack([np.asarray(paper.task.start), z]), check_limits=True)


def test_joint_limit_in_narrowed_scenario(paper):
    # a narrow θ_21 range that excludes the goal (θ_21 ≈ 1.01 there) but keeps the start (≈ 1.76)
    arm2 = dataclasses.replace(paper.arms[1], joint_min=(1.5, -1.5, -1.5))
    system = dualarm.DualArmSystem(paper.replace(arms=(paper.arms[0], arm2)))
    system.joint_angles(np.asarray(paper.task.start), check_limits=True)
    with pytest.raises(dualarm.UnreachableError, match=r"arm 2 .*joint limit"):
        system.joint_angles(np.asarray(paper.task.goal), check_limits=True)
