"""The static torque check (issue 19, item 6): holding the object still, G + J_Bᵀ E⁺ g_z."""

from __future__ import annotations

import numpy as np

import dualarm
from dualarm.model.statics import static_overload, static_torque


def test_static_torque_is_the_inverse_dynamics_at_rest(paper, paper_system):
    z = np.asarray(paper.task.goal, dtype=float)
    tau = static_torque(paper_system, z)
    q = paper_system.joint_angles(z)
    _, _, G = paper_system.arm_dynamics(q, np.zeros(6))
    E = paper_system.grasp_matrix(z)
    _, _, gz = paper_system.object_dynamics(z, np.zeros(3))
    # τ = G + J_Bᵀ E⁺ g_z: the wrench F = J_B⁻ᵀ (τ - G) is the minimum-norm split of the weight
    F = np.linalg.solve(paper_system.jacobian_B(q).T, tau - G)
    np.testing.assert_allclose(F, np.linalg.pinv(E) @ gz, atol=1e-10)  # [N, N m]: rounding
    assert static_overload(paper_system, paper.task.start, paper.task.goal) is None


def test_a_limit_just_below_the_static_torque_is_reported_with_distinct_digits(paper):
    system = dualarm.DualArmSystem(paper)
    tau = static_torque(system, np.asarray(paper.task.goal, dtype=float))
    need = abs(tau[0])
    limit = need - 1e-4  # 0.1 mN m short: "20.31 N m, beyond the limit 20.31 N m" before
    arms = [a.__class__(**{**a.__dict__, "torque_max": (limit, 30.0, 30.0)}) for a in paper.arms]
    weak = paper.replace(arms=tuple(arms))
    o = static_overload(dualarm.DualArmSystem(weak), weak.task.start, weak.task.goal)
    assert o is not None and (o.arm, o.joint) == (1, 1) and o.limit == limit
    text = o.describe()
    needs = text.split("needs ")[1].split(" N m")[0]
    beyond = text.split("beyond its limit ")[1].split(" N m")[0]
    assert needs != beyond and float(needs) > float(beyond), text
