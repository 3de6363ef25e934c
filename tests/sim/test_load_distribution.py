"""The load distribution executed by the controller and the grasp limits (DESIGN §13).

References: scipy's HiGHS LP for the closed-form minimax distribution; the ideal plant's rigid
motion (an internal wrench in null(E) must leave z(t) unchanged and change τ by exactly
J_Bᵀ F_int); the numpy/scipy twin of the closed loop; the numpy grasp margins of the recorded
contact wrenches against the kernel's own tracking.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.optimize import linprog

import dualarm
from dualarm.control.distribution import internal_torque_map, minimax_internal
from dualarm.errors import ScenarioError
from dualarm.model.system import DualArmSystem
from dualarm.scenario import GraspParams, dumps_scenario, load_scenario
from dualarm.sim.scipy_twin import simulate_reference
from dualarm.sim.simulate import ClosedLoop, simulate
from dualarm.trajectory.polynomial import task_trajectory

GRASP = GraspParams(normal_force=(0.0, 60.0), friction=0.8, moment_max=5.0)


def _optimal(sc, grasp=None):
    c = dataclasses.replace(sc.controller, load_distribution="optimal")
    return sc.replace(controller=c, grasp=grasp)


def _other_robot():
    """Longer, lighter arms with their own torque limits and goal."""
    sc = load_scenario("paper")
    arms = tuple(
        dataclasses.replace(
            a,
            link_lengths=(1.0, 0.6, 0.2),
            link_com=(0.5, 0.3, 0.1),
            link_masses=(2.0, 1.0, 0.5),
            torque_max=(25.0, 20.0, 15.0),
        )
        for a in sc.arms
    )
    return sc.replace(
        name="long-arms", arms=arms, task=dataclasses.replace(sc.task, goal=(1.2, 1.9, 0.4))
    )


@pytest.mark.parametrize("robot", ["paper", "other"])
def test_minimax_equals_the_lp_optimum(robot):
    sc = load_scenario("paper") if robot == "paper" else _other_robot()
    m = DualArmSystem(sc)
    tr = task_trajectory(sc, "quintic", 1.1)
    t = np.linspace(0.0, 1.1, 41)
    z, zd, zdd = tr.evaluate(t)
    q = m.joint_angles(z)
    tau0 = m.inverse_dynamics(z, zd, zdd, q)
    M = internal_torque_map(m, q, z[:, 2])
    w = m.limits.tau_max
    lam, rho = minimax_internal(tau0, M, w)
    for k in range(len(t)):
        b, A = tau0[k] / w, M[k] / w[:, None]
        ub = np.vstack([np.c_[A, -np.ones(6)], np.c_[-A, -np.ones(6)]])
        res = linprog(
            [0, 0, 0, 1], A_ub=ub, b_ub=np.r_[-b, b], bounds=[(None, None)] * 3 + [(0, None)],
            method="highs",
        )  # fmt: skip
        # HiGHS' optimality tolerance is ~1e-9 relative; the closed form is exact to rounding
        assert rho[k] == pytest.approx(res.fun, abs=1e-8)
        assert np.max(np.abs(b + A @ lam[k])) == pytest.approx(rho[k], abs=1e-12)
    # the distribution helps: the peak torque ratio drops below the E⁺ one
    assert rho.max() < np.max(np.abs(tau0) / w) - 0.05


def test_internal_wrench_changes_torque_not_motion_on_the_ideal_plant():
    sc = load_scenario("paper")
    tr = task_trajectory(sc, "quintic", 1.3)
    r0 = simulate(sc, tr)
    r1 = simulate(_optimal(sc), tr)
    # the rigid motion is the same: F_int ∈ null(E) moves nothing (rounding only)
    assert np.abs(r1.z - r0.z).max() < 1e-9
    assert r1.internal_wrench is not None and r0.internal_wrench is None
    E = DualArmSystem(sc).grasp_matrix(r1.z)
    assert np.abs((E @ r1.internal_wrench[..., None])[..., 0]).max() < 1e-9
    JBt = np.swapaxes(DualArmSystem(sc).jacobian_B(r1.q), -1, -2)
    dtau = (JBt @ r1.internal_wrench[..., None])[..., 0]
    assert np.abs(r1.tau - r0.tau - dtau).max() < 1e-9  # measured 5e-14
    # and the torques are lower: E⁺ breaks the limit at this duration, optimal does not
    assert not r0.feasible and r1.feasible
    assert np.abs(r1.tau).max() < np.abs(r0.tau).max() - 3.0


@pytest.mark.slow
def test_kernel_and_twin_agree_with_the_distribution():
    # digital control, friction, heavier object, saturation: the twin builds its own table
    sc = dualarm.load_scenario("realistic")
    plant = dataclasses.replace(sc.plant, joint_angle_noise=0.0, joint_velocity_noise=0.0)
    sc = _optimal(sc.replace(plant=plant))
    tr = task_trajectory(sc, "quintic", 0.4)
    kern, ref = simulate(sc, tr), simulate_reference(sc, tr)
    # the same tolerances as the min_norm twin test (DOP853 at rtol 1e-10 against RK4)
    assert np.abs(kern.z - ref.z).max() < 1e-8
    assert np.abs(kern.tau - ref.tau).max() < 1e-5
    assert np.abs(kern.wrench - ref.wrench).max() < 1e-5


@pytest.mark.medium
def test_kernel_grasp_margins_equal_the_recorded_ones():
    sc = load_scenario("paper").replace(grasp=GRASP)
    loop = ClosedLoop(_optimal(sc, GRASP))
    trs = [task_trajectory(sc, "quintic", T) for T in (2.5, 3.0)]
    bm, _ = loop.run(trs, record=False)
    assert bm.margin.shape == (2, 4, 6)
    for b, tr in enumerate(trs):
        ro = simulate(loop.scenario, tr, closed_loop=loop)
        np.testing.assert_allclose(bm.margin[b], ro.margins.margin, rtol=0, atol=1e-12)
        assert ro.margins.feasible  # the optimal distribution holds the object in the limits
        c = ro.contact
        assert c[:, :, 0].min() >= 0.0 and c[:, :, 0].max() <= 60.0
        assert np.all(np.abs(c[:, :, 1]) <= 0.8 * c[:, :, 0])
        assert np.abs(c[:, :, 2]).max() <= 5.0


def test_min_norm_cannot_hold_the_object_in_the_grasp_limits():
    # at rest each arm carries half the weight tangentially with no normal force
    sc = load_scenario("paper").replace(grasp=GRASP)
    ro = simulate(sc, task_trajectory(sc, "quintic", 3.0))
    assert not ro.feasible
    b = ro.margins.binding
    assert b.kind == "grasp" and b.component == "friction"
    assert "grasp tangential force of arm" in b.describe()
    assert b.to_dict()["component"] == "friction" and "joint" not in b.to_dict()
    # the JSON margins gain a grasp entry only with grasp limits
    assert "grasp" in ro.margins.by_kind
    assert "grasp" not in simulate("paper", task_trajectory(sc, "quintic", 3.0)).margins.by_kind


def test_the_lane_kernel_refuses_what_it_does_not_run():
    loop = ClosedLoop(_optimal(load_scenario("paper")))
    tr = task_trajectory(loop.scenario, "quintic", 2.0)
    with pytest.raises(dualarm.errors.SimulationError, match="lane kernel"):
        loop.run([tr, tr], record=False, kernel="lanes")


def test_scenario_keys_round_trip_and_bad_values(tmp_path):
    sc = _optimal(load_scenario("paper"), GRASP)
    f = tmp_path / "g.toml"
    f.write_text(dumps_scenario(sc))
    assert load_scenario(f) == sc
    text = dumps_scenario(load_scenario("paper"))
    bad = {
        'load_distribution = "min_norm"': ('load_distribution = "best"', "load_distribution"),
    }
    for old, (new, key) in bad.items():
        f.write_text(text.replace(old, new))
        with pytest.raises(ScenarioError, match=key):
            load_scenario(f)
    for section, key in [
        ("normal_force = [60.0, 0.0]", "grasp.normal_force"),
        ("friction = -0.5", "grasp.friction"),
        ("moment_max = 0", "grasp.moment_max"),
        ("squeeze = 3.0", "grasp.squeeze"),
        ("normal_force = [0.0]", "grasp.normal_force"),
    ]:
        f.write_text(text + f"\n[grasp]\n{section}\n")
        with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
            load_scenario(f)
    f.write_text(text + "\n[grasp]\n")
    with pytest.raises(ScenarioError, match="empty section"):
        load_scenario(f)


def test_exported_plan_carries_the_distributed_torque_and_internal_wrench(tmp_path):
    from dualarm.report.plan_export import INTERNAL_COLUMNS, write_plan_csv
    from dualarm.sim.robot_plan import robot_plan

    sc = load_scenario("paper")
    tr = task_trajectory(sc, "quintic", 1.3)
    p0 = robot_plan(ClosedLoop(sc), tr)
    p1 = robot_plan(ClosedLoop(_optimal(sc)), tr)
    assert p0.internal_wrench is None
    m = DualArmSystem(sc)
    JBt = np.swapaxes(m.jacobian_B(p1.q), -1, -2)
    np.testing.assert_allclose(
        p1.tau, p0.tau + (JBt @ p1.internal_wrench[..., None])[..., 0], rtol=0, atol=1e-9
    )
    E = m.grasp_matrix(p1.z)
    assert np.abs((E @ p1.internal_wrench[..., None])[..., 0]).max() < 1e-9
    # at the controller's own samples the plan is the controller's table, turned by θ
    ro = simulate(_optimal(sc), tr)
    np.testing.assert_allclose(p1.internal_wrench, ro.internal_wrench, rtol=0, atol=1e-6)
    path = write_plan_csv(tmp_path / "plan.csv", p1)
    header = path.read_text().splitlines()[0].split(",")
    assert header[-6:] == list(INTERNAL_COLUMNS) and len(header) == 40
    assert len(write_plan_csv(tmp_path / "p0.csv", p0).read_text().splitlines()[0].split(",")) == 34
