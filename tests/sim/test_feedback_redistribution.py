"""The command redistributed online over the internal wrench (``[controller]
redistribute_feedback = true``, DESIGN §13).

References: the numpy closed-form minimax (:func:`~dualarm.control.distribution.
minimax_internal`) and scipy's HiGHS for the compiled per-step minimax; the rigid-chain fact
(Lemma 1) that a torque J_Bᵀ F_int moves nothing, so on a plant that differs from the model
only by its start the motion is the planned-only motion and every torque ratio can only drop;
the numpy/scipy twin of the closed loop.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.optimize import linprog

from dualarm.control.distribution import minimax_internal
from dualarm.errors import ScenarioError
from dualarm.scenario import dumps_scenario, load_scenario
from dualarm.sim.kernels.redistribute import WORK_R, redistribute
from dualarm.sim.scipy_twin import simulate_reference
from dualarm.sim.simulate import ClosedLoop, simulate
from dualarm.trajectory.polynomial import task_trajectory


def _scenario(sc, redistribute_feedback=True):
    c = dataclasses.replace(
        sc.controller, load_distribution="optimal", redistribute_feedback=redistribute_feedback
    )
    return sc.replace(controller=c)


def test_the_compiled_minimax_equals_numpy_and_highs():
    rng = np.random.default_rng(3)
    lim = np.zeros((4, 6))
    for _ in range(20):
        J = rng.normal(size=(2, 3, 3))
        r = rng.normal(size=(2, 2))
        lim[3] = rng.uniform(5.0, 50.0, 6)
        tau = rng.normal(scale=40.0, size=6)
        out = tau.copy()
        ratio = redistribute(out, J, r, lim, np.empty(WORK_R), True)
        # the same internal-torque map built independently: arm 2 carries -f and
        # -m + d x f (d = r_2 - r_1), each arm's torque is J_iᵀ F_i
        d = r[1] - r[0]
        N = np.zeros((6, 3))
        N[:3] = np.eye(3)
        N[3:5, :2] = -np.eye(2)
        N[5] = [-d[1], d[0], -1.0]
        M = np.zeros((6, 3))
        M[:3] = J[0].T @ N[:3]
        M[3:] = J[1].T @ N[3:]
        tm = lim[3]
        _, ref = minimax_internal(tau[None], M[None], tm)
        assert ratio == pytest.approx(ref[0], rel=1e-10)  # two closed forms, rounding only
        assert np.max(np.abs(out) / tm) == pytest.approx(ratio, rel=1e-10)
        # HiGHS: min ρ s.t. |τ + M λ| <= ρ τmax
        A = np.vstack([np.hstack([M / tm[:, None], -np.ones((6, 1))]),
                       np.hstack([-M / tm[:, None], -np.ones((6, 1))])])  # fmt: skip
        b = np.concatenate([-tau / tm, tau / tm])
        lp = linprog([0, 0, 0, 1], A_ub=A, b_ub=b, bounds=[(None, None)] * 3 + [(0, None)])
        assert ratio == pytest.approx(lp.fun, abs=1e-8)  # HiGHS's optimality tolerance
        # the change is an internal torque: M λ for some λ
        lam = np.linalg.lstsq(M, out - tau, rcond=None)[0]
        np.testing.assert_allclose(M @ lam, out - tau, atol=1e-9)
    off = tau.copy()
    assert redistribute(off, J, r, lim, np.empty(WORK_R), False) == 0.0
    assert np.array_equal(off, tau)


@pytest.fixture(scope="module")
def kicked():
    """``paper`` whose plant starts 3 mm / 5 mrad off the reference: the feedback kicks."""
    sc = load_scenario("paper")
    plant = dataclasses.replace(sc.plant, initial_error=(0.003, -0.003, 0.005))
    return sc.replace(plant=plant)


def test_the_motion_is_unchanged_and_no_torque_ratio_grows(kicked):
    tr = task_trajectory(kicked, "quintic", 1.2)
    planned = simulate(_scenario(kicked, False), tr)
    online = simulate(_scenario(kicked, True), tr)
    # the plant is the model: an internal torque moves nothing (to RK4 rounding)
    np.testing.assert_allclose(online.z, planned.z, atol=1e-9)
    tm = planned.limits["torque_max"]
    rp = np.max(np.abs(planned.tau) / tm, axis=1)
    ro = np.max(np.abs(online.tau) / tm, axis=1)
    assert np.all(ro <= rp + 1e-9)  # the planned command is a candidate of each minimax
    assert ro.max() < rp.max() - 0.05  # and the kick at t = 0 is spread (measured 1.3 -> 1.0)
    # the difference is internal: Aᵀ Δτ = 0 (Lemma 1) at every sample
    loop = ClosedLoop(_scenario(kicked, True))
    for k in range(0, len(online.t), 97):
        A, _ = loop.model.velocity_maps(online.z[k], online.zd[k], online.q[k])
        dtau = online.tau[k] - planned.tau[k]
        assert np.abs(A.T @ dtau).max() < 1e-8 * (1 + np.abs(dtau).max())


@pytest.mark.slow
def test_kernel_and_twin_agree_with_online_redistribution():
    # digital control (the command is held over each period: a smooth right-hand side for
    # both integrators), friction, a heavier object, saturation, the initial-error kick
    sc = load_scenario("realistic")
    plant = dataclasses.replace(sc.plant, joint_angle_noise=0.0, joint_velocity_noise=0.0)
    sc = _scenario(sc.replace(plant=plant), True)
    tr = task_trajectory(sc, "quintic", 0.15)
    kern, ref = simulate(sc, tr), simulate_reference(sc, tr)
    # the tolerances of the min_norm twin test (DOP853 at rtol 1e-10 against RK4)
    assert np.abs(kern.z - ref.z).max() < 1e-8
    assert np.abs(kern.tau - ref.tau).max() < 1e-5


def test_bad_combinations_are_scenario_errors(tmp_path):
    sc = load_scenario("paper")
    ok = _scenario(sc)
    f = tmp_path / "ok.toml"
    f.write_text(dumps_scenario(ok))
    assert load_scenario(str(f)).controller == ok.controller  # the key round-trips
    text = dumps_scenario(ok)
    assert 'load_distribution = "optimal"' in text
    f.write_text(text.replace('load_distribution = "optimal"', 'load_distribution = "min_norm"'))
    with pytest.raises(ScenarioError, match=r"controller.redistribute_feedback.*optimal"):
        load_scenario(str(f))
    f.write_text(text + "\n[grasp]\nnormal_force = [0.0, 60.0]\n")
    with pytest.raises(ScenarioError, match=r"redistribute_feedback.*grasp"):
        load_scenario(str(f))
    with pytest.raises(ScenarioError, match=r"redistribute_feedback"):
        sc.replace(controller=dataclasses.replace(sc.controller, redistribute_feedback=True))
