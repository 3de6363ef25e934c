"""The public Python API of the README, exactly as documented, on the default scenario and
on a different robot."""

import dataclasses

import numpy as np
import pytest

import dualarm


def test_design_snippet_runs_as_written():
    sc = dualarm.load_scenario("paper")
    system = dualarm.DualArmSystem(sc)
    z = np.array([0.8, 1.5, 0.2])
    zd = np.array([0.1, -0.05, 0.3])
    zdd = np.array([0.5, 0.2, -0.4])
    q = system.joint_angles(z)
    A, B = system.velocity_maps(z, zd)
    H, C, G = system.arm_dynamics(q, A @ zd)
    Hz, Cz, gz = system.object_dynamics(z, zd)
    E = system.grasp_matrix(z)
    tau = system.inverse_dynamics(z, zd, zdd)
    assert (q.shape, A.shape, B.shape, H.shape, C.shape, G.shape) == (
        (6,),
        (6, 3),
        (6, 3),
        (6, 6),
        (6, 6),
        (6,),
    )
    assert (Hz.shape, Cz.shape, gz.shape, E.shape, tau.shape) == (
        (3, 3),
        (3, 3),
        (3,),
        (3, 6),
        (6,),
    )
    traj = dualarm.polynomial_trajectory("quintic", sc.task.start, sc.task.goal, 1.8)
    ro = dualarm.simulate(sc, traj)
    for name in ("t", "z", "zd", "z_ref", "q", "qd", "tau", "wrench"):
        assert len(getattr(ro, name)) == len(ro.t) == 1801
    res = dualarm.optimize(sc, trajectory="quintic", method="exact", seed=0)
    assert isinstance(res, dualarm.PlanResult) and res.feasible


def test_batch_axis_matches_single_calls():
    sc = dualarm.load_scenario("paper")
    s = dualarm.DualArmSystem(sc)
    z = np.array([[0.7, 1.5, 0.1], [1.0, 1.7, 0.3]])
    zd = np.array([[0.1, 0.0, 0.2], [0.0, 0.2, -0.1]])
    A, B = s.velocity_maps(z, zd)
    for k in range(2):
        A1, B1 = s.velocity_maps(z[k], zd[k])
        np.testing.assert_allclose(A[k], A1, atol=1e-14)  # same arithmetic, batched
        np.testing.assert_allclose(B[k], B1, atol=1e-14)


@pytest.mark.medium
def test_another_robot_end_to_end(tmp_path, long_arms):
    # a lighter, longer-armed robot with its own limits and task: every method still agrees
    other = long_arms.replace(
        optimizer=dataclasses.replace(
            long_arms.optimizer, population_size=12, max_generations=8, elite_count=2
        ),
    )
    f = tmp_path / "other.toml"
    f.write_text(dualarm.scenario.dumps_scenario(other))
    loaded = dualarm.load_scenario(str(f))
    assert loaded == other
    ex = dualarm.optimize(loaded, "quintic", "exact")
    bi = dualarm.optimize(loaded, "quintic", "bisect")
    ga = dualarm.optimize(loaded, "quintic", "ga", seed=1)
    # ideal plant: closed = open to the sampling and bisection tolerance (1e-5 s)
    assert bi.duration == pytest.approx(ex.duration, abs=1e-5)
    assert bi.duration <= ga.duration <= 1.05 * bi.duration  # small GA budget: within 5 %
    b = dualarm.time_optimal_bound(loaded)
    assert b.duration < ex.duration


def test_lazy_attribute_error():
    with pytest.raises(AttributeError):
        dualarm.no_such_thing  # noqa: B018
