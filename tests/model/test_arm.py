"""ArmModel (planar 3R arm, eq. 2) against Pinocchio, finite differences and energy conservation.

Pinocchio is an independent rigid-body-dynamics implementation (recursive algorithms on a
spatial-vector model), so agreement to round-off validates H, C, G, J and the forward
kinematics written in closed form in ``dualarm.model.arm``.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dualarm.model import ArmModel

pin = pytest.importorskip("pinocchio")

N_STATES = 25  # random states per arm for the Pinocchio comparison (>= 20 asked)


# ---- helpers ----------------------------------------------------------------------------------
def _arm(paper, i: int) -> ArmModel:
    return ArmModel.from_params(paper.arms[i], paper.gravity)


def _pin_model(params, gravity: float):
    """Planar 3R chain in Pinocchio: RZ joints along x, COM at (c_j, 0, 0), armature, -y gravity.

    Returns (model, data, tip_frame_id).
    """
    model = pin.Model()
    parent = 0
    placement = pin.SE3(np.eye(3), np.array([params.base[0], params.base[1], 0.0]))
    for j in range(3):
        jid = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{j + 1}")
        inertia = pin.Inertia(
            params.link_masses[j],
            np.array([params.link_com[j], 0.0, 0.0]),
            np.diag([0.0, 0.0, params.link_inertias[j]]),  # only I_zz acts in the x-y plane
        )
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        parent = jid
        placement = pin.SE3(np.eye(3), np.array([params.link_lengths[j], 0.0, 0.0]))
    tip = pin.SE3(np.eye(3), np.array([params.link_lengths[2], 0.0, 0.0]))
    fid = model.addFrame(pin.Frame("tip", parent, 0, tip, pin.FrameType.OP_FRAME))
    model.armature = np.array(params.rotor_inertias, dtype=float)
    model.gravity.linear = np.array([0.0, -gravity, 0.0])
    return model, model.createData(), fid


def _random_states(params, rng, n: int):
    """q uniform in the joint range [rad], q̇ ~ N(0, 2) [rad/s]."""
    q = rng.uniform(params.joint_min, params.joint_max, size=(n, 3))
    qd = rng.normal(0.0, 2.0, size=(n, 3))
    return q, qd


def _wrap(a):
    return np.angle(np.exp(1j * np.asarray(a)))


# ---- Pinocchio oracle ---------------------------------------------------------------------------
@pytest.mark.parametrize("i", [0, 1])
def test_dynamics_and_kinematics_match_pinocchio(paper, i):
    params = paper.arms[i]
    arm = _arm(paper, i)
    model, data, fid = _pin_model(params, paper.gravity)
    rng = np.random.default_rng(100 + i)
    qs, qds = _random_states(params, rng, N_STATES)
    for q, qd in zip(qs, qds, strict=True):
        H_pin = pin.crba(model, data, q)
        H_pin = np.triu(H_pin) + np.triu(H_pin, 1).T  # crba fills only the upper triangle
        G_pin = pin.computeGeneralizedGravity(model, data, q)
        Cqd_pin = pin.nonLinearEffects(model, data, q, qd) - G_pin
        C_pin = pin.computeCoriolisMatrix(model, data, q, qd)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        J_pin = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[[0, 1, 5]]
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        tip = data.oMf[fid]
        fk_pin = tip.translation[:2]
        phi_pin = np.arctan2(tip.rotation[1, 0], tip.rotation[0, 0])

        # All to 1e-10 absolute: entries are O(1-30) and both sides are exact formulas, so only
        # round-off (~1e-14 observed) separates them; 1e-10 leaves 4 orders of headroom.
        np.testing.assert_allclose(arm.mass_matrix(q), H_pin, rtol=0, atol=1e-10)
        np.testing.assert_allclose(arm.gravity_vector(q), G_pin, rtol=0, atol=1e-10)
        np.testing.assert_allclose(arm.coriolis_matrix(q, qd) @ qd, Cqd_pin, rtol=0, atol=1e-10)
        # The full matrix too: for this chain Pinocchio's C is also the one with Ḣ - 2C skew and
        # coincides with our Christoffel C (observed difference ~1e-14).
        np.testing.assert_allclose(arm.coriolis_matrix(q, qd), C_pin, rtol=0, atol=1e-10)
        np.testing.assert_allclose(arm.jacobian(q), J_pin, rtol=0, atol=1e-10)
        fk = arm.forward_kinematics(q)
        np.testing.assert_allclose(fk[:2], fk_pin, rtol=0, atol=1e-10)
        # the orientation only modulo 2π (Pinocchio gives a rotation matrix)
        assert abs(_wrap(fk[2] - phi_pin)) < 1e-10


# ---- finite differences and structure ---------------------------------------------------------
@pytest.mark.parametrize("i", [0, 1])
def test_jacobian_dot_and_mass_matrix_dot_match_central_differences(paper, i):
    arm = _arm(paper, i)
    rng = np.random.default_rng(200 + i)
    qs, qds = _random_states(paper.arms[i], rng, 20)
    h = 1e-6  # truncation O(h²) ~ 1e-12; round-off ~ eps·|J| / h ~ 1e-10
    for q, qd in zip(qs, qds, strict=True):
        Jd_fd = (arm.jacobian(q + h * qd) - arm.jacobian(q - h * qd)) / (2 * h)
        Hd_fd = (arm.mass_matrix(q + h * qd) - arm.mass_matrix(q - h * qd)) / (2 * h)
        # 1e-6: the central difference is accurate to ~1e-9 here (round-off dominated, |J| ~ 2,
        # |H| ~ 10, |q̇| ~ 2; measured 5e-10 and 9e-10); 1e-6 leaves a 1000x margin and still
        # catches any wrong term (those are O(1)).
        np.testing.assert_allclose(arm.jacobian_dot(q, qd), Jd_fd, rtol=0, atol=1e-6)
        np.testing.assert_allclose(arm.mass_matrix_dot(q, qd), Hd_fd, rtol=0, atol=1e-6)


@pytest.mark.parametrize("i", [0, 1])
def test_mass_matrix_spd_and_hdot_minus_2c_skew(paper, i):
    arm = _arm(paper, i)
    rng = np.random.default_rng(300 + i)
    qs, qds = _random_states(paper.arms[i], rng, 50)
    H = arm.mass_matrix(qs)  # batched (50, 3, 3)
    # symmetric to 1e-12: both triangles come from the same cosines, so only round-off differs
    np.testing.assert_allclose(H, np.swapaxes(H, -1, -2), rtol=0, atol=1e-12)
    # positive definite: the rotor inertias alone put >= 0.5 kg m² on the diagonal
    assert np.linalg.eigvalsh(H).min() > 0.1
    N = arm.mass_matrix_dot(qs, qds) - 2 * arm.coriolis_matrix(qs, qds)
    # skew to 1e-12: exact identity, entries O(10), round-off ~1e-14
    np.testing.assert_allclose(N, -np.swapaxes(N, -1, -2), rtol=0, atol=1e-12)


# ---- energy -----------------------------------------------------------------------------------
@pytest.mark.medium
@pytest.mark.parametrize("i", [0, 1])
def test_free_motion_conserves_energy(paper, i):
    arm = _arm(paper, i)
    rng = np.random.default_rng(400 + i)
    q0 = rng.uniform(paper.arms[i].joint_min, paper.arms[i].joint_max)
    qd0 = rng.normal(0.0, 1.0, 3)

    def rhs(_t, x):
        q, qd = x[:3], x[3:]
        qdd = np.linalg.solve(
            arm.mass_matrix(q), -arm.coriolis_matrix(q, qd) @ qd - arm.gravity_vector(q)
        )
        return np.concatenate([qd, qdd])

    sol = solve_ivp(
        rhs,
        (0.0, 5.0),
        np.concatenate([q0, qd0]),
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        dense_output=False,
        t_eval=np.linspace(0.0, 5.0, 51),
    )
    assert sol.success
    e = arm.energy(sol.y[:3].T, sol.y[3:].T)
    # the potential is zero at the base height, so E can sit near 0: normalise by the energy
    # scale of the motion (|E0| or the largest kinetic energy reached, whichever is larger)
    kinetic = e - paper.gravity * np.sum(arm.mu * np.sin(arm.absolute_angles(sol.y[:3].T)), -1)
    scale = max(abs(e[0]), kinetic.max())
    assert scale > 1.0  # a real swing, not a state at rest
    # 1e-8: DOP853 at rtol = atol = 1e-12 keeps the energy to ~1e-10 J over 5 s (E ~ 20-30 J,
    # so ~5e-12 relative); a wrong C or G (not energy-consistent with H and the potential)
    # drifts by orders of magnitude more
    assert np.max(np.abs(e - e[0])) / scale < 1e-8


# ---- inverse kinematics -----------------------------------------------------------------------
@pytest.mark.parametrize("i", [0, 1])
@pytest.mark.parametrize("elbow", [-1, 1])
def test_inverse_kinematics_round_trip(paper, i, elbow):
    arm = _arm(paper, i)
    rng = np.random.default_rng(500 + i)
    # reachable poses: FK of random joint angles away from the stretched/folded singularity
    q = rng.uniform(-np.pi, np.pi, size=(200, 3))
    q = q[np.abs(np.sin(q[:, 1])) > 0.05]
    poses = arm.forward_kinematics(q)
    q_ik, c2 = arm.inverse_kinematics(poses, elbow)
    assert np.all(np.abs(c2) <= 1.0)
    assert np.all(np.sign(q_ik[:, 1]) == elbow)  # the requested branch
    back = arm.forward_kinematics(q_ik)
    # 1e-12: closed-form IK and FK in double precision, lengths O(1): errors ~1e-15
    np.testing.assert_allclose(back[:, :2], poses[:, :2], rtol=0, atol=1e-12)
    assert np.max(np.abs(_wrap(back[:, 2] - poses[:, 2]))) < 1e-12
    # the branch matching the original elbow sign gives back the original angles (mod 2π);
    # 1e-9: acos near |sin q2| = 0.05 amplifies round-off by ~1/sin q2
    same = np.sign(q[:, 1]) == elbow
    assert np.max(np.abs(_wrap(q_ik[same] - q[same]))) < 1e-9


@pytest.mark.parametrize("i", [0, 1])
def test_inverse_kinematics_unreachable_gives_nan(paper, i):
    arm = _arm(paper, i)
    far = np.array([arm.base[0] + 3.0, arm.base[1] + 3.0, 0.3])  # beyond l1 + l2 + l3 = 1.7 m
    near = np.array([arm.base[0] + 0.2, arm.base[1], 0.0])  # wrist 0.0 m from base < l1 - l2
    for pose in (far, near):
        q, c2 = arm.inverse_kinematics(pose, elbow=1)
        assert abs(c2) > 1.0
        assert np.all(np.isnan(q))
    # batched: only the unreachable row is NaN
    q, c2 = arm.inverse_kinematics(np.stack([far, arm.forward_kinematics([1.0, 1.0, 0.5])]), 1)
    assert np.isnan(q[0]).all() and np.isfinite(q[1]).all()
    assert abs(c2[0]) > 1.0 >= abs(c2[1])
