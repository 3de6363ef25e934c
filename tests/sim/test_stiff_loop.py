"""The integrator never decides feasibility: RK4 sub-steps chosen from the closed loop's fastest
mode (sim/kernels/stiffness.py), steps split at the reference's breaks, and the error left.

The stiff case is a ``paper`` robot without rotor inertia: the light chain under K_s = 200 has a
closed-loop mode near 5.6e3 1/s, which RK4 at dt = 1 ms cannot integrate (|λ| dt < 2.8)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import dualarm
from dualarm.model.arm import SINGULAR_TOL
from dualarm.sim import OK, ClosedLoop, simulate
from dualarm.sim.kernels.stiffness import STEP_RHO, loop_jacobian, loop_rhs
from dualarm.sim.kernels.zref import ref_eval
from dualarm.sim.scipy_twin import TwinLoop, simulate_reference
from dualarm.trajectory.polynomial import polynomial_trajectory, task_trajectory


def _with(sc, section: str, **values):
    """A copy of scenario ``sc`` with some keys of one section replaced."""
    return sc.replace(**{section: dataclasses.replace(getattr(sc, section), **values)})


def _zero_rotor(sc):
    arms = tuple(dataclasses.replace(a, rotor_inertias=(0.0, 0.0, 0.0)) for a in sc.arms)
    return sc.replace(name="zero-rotor", arms=arms)


@pytest.fixture(scope="module")
def zero_rotor():
    return _zero_rotor(dualarm.load_scenario("paper"))


# ---- the estimate and the choice --------------------------------------------------------------
def test_substeps_are_one_on_the_shipped_scenarios_and_six_without_rotors(zero_rotor):
    paper = ClosedLoop(dualarm.load_scenario("paper"))
    # continuous control: the feedback modes of K_s through the reduced inertia (measured 330 /s,
    # |λ| dt = 0.33): one step per sample, so results are those of the plain RK4 loop
    assert 250.0 < paper.fastest_mode < 450.0 and paper.substeps == 1
    # digital control (1 kHz hold): the integrator sees the plant alone (measured 3.1 /s)
    realistic = ClosedLoop(dualarm.load_scenario("realistic"))
    assert realistic.fastest_mode < 50.0 and realistic.substeps == 1
    # no rotor inertia: measured 5571 /s, |λ| dt = 5.6 -> 6 steps of 1/6 ms
    light = ClosedLoop(zero_rotor)
    assert 4000.0 < light.fastest_mode < 8000.0
    assert light.substeps == math.ceil(light.fastest_mode * light.dt / STEP_RHO)
    assert light.substeps == 6


def test_compiled_right_hand_side_matches_the_numpy_model(zero_rotor):
    rng = np.random.default_rng(11)
    for sc in (dualarm.load_scenario("realistic"), zero_rotor):
        loop, twin = ClosedLoop(sc), TwinLoop(sc)
        args = (loop.geo, loop.dyn_c, loop.dyn_p, loop.fric, loop.gains, SINGULAR_TOL)
        z0, zf = np.asarray(sc.task.start), np.asarray(sc.task.goal)
        for u in rng.uniform(0.0, 1.0, 5):
            z = z0 + u * (zf - z0) + rng.normal(0.0, 0.01, 3)
            zd, zr = rng.normal(0.0, 0.3, 3), z0 + u * (zf - z0)
            zrd, zrdd = rng.normal(0.0, 0.3, 3), rng.normal(0.0, 1.0, 3)
            tau, zdd = np.zeros(6), np.empty(3)
            assert loop_rhs(*args, z, zd, zr, zrd, zrdd, tau, True, zdd) == OK
            q = twin.angles(z, twin.q_start)
            out = twin.controller(z, zd, zr, zrd, zrdd, q=q)
            want, _ = twin.dynamics(z, zd, q, out.tau)
            # 1e-9: the same model, written out vs through the model API (round-off on z̈ of
            # order 10-1000 m/s² under the feedback)
            np.testing.assert_allclose(tau, out.tau, rtol=1e-10, atol=1e-9)
            np.testing.assert_allclose(zdd, want, rtol=1e-10, atol=1e-9)


def test_fastest_mode_is_the_numpy_linearisation(zero_rotor):
    # the same central differences on the numpy model (the scipy twin's pieces) at the start
    loop, twin = ClosedLoop(zero_rotor), TwinLoop(zero_rotor)
    args = (loop.geo, loop.dyn_c, loop.dyn_p, loop.fric, loop.gains, SINGULAR_TOL)
    z = np.asarray(zero_rotor.task.start, float)
    y0 = np.concatenate([z, np.zeros(3)])

    def f(y):
        q = twin.angles(y[:3], twin.q_start)
        tau = twin.controller(y[:3], y[3:], z, np.zeros(3), np.zeros(3), q=q).tau
        return twin.dynamics(y[:3], y[3:], q, tau)[0]

    jac = np.zeros((6, 6))
    jac[:3, 3:] = np.eye(3)
    for c in range(6):
        e = np.zeros(6)
        e[c] = 1e-6
        jac[3:, c] = (f(y0 + e) - f(y0 - e)) / 2e-6
    got = loop_jacobian(args, z, np.zeros(3), True)
    lam_np = np.sort(np.abs(np.linalg.eigvals(jac)))
    lam = np.sort(np.abs(np.linalg.eigvals(got)))
    # 1e-6 relative: differences of round-off-level model differences over a 1e-6 step
    np.testing.assert_allclose(lam, lam_np, rtol=1e-6)


def test_too_stiff_a_loop_is_a_scenario_error(zero_rotor):
    sc = _with(zero_rotor, "controller", Ks=(1e6,) * 6)
    with pytest.raises(dualarm.ScenarioError, match=r"steps of at most [0-9.e-]+ s") as info:
        ClosedLoop(sc)
    assert "\n" not in str(info.value)


# ---- the stiff robot: stable with sub-steps, the planner unaffected ---------------------------
def test_zero_rotor_robot_needs_and_gets_substeps(zero_rotor):
    tr = task_trajectory(zero_rotor, "quintic", 1.62)
    one = simulate(zero_rotor, tr, closed_loop=ClosedLoop(zero_rotor, substeps=1))
    auto = simulate(zero_rotor, tr)
    assert one.status_code != OK or not np.all(np.abs(one.e_p) < 1e-3)  # RK4 at 1 ms blows up
    assert auto.completed
    assert np.abs(auto.e_p).max() < 1e-9  # exact tracking on the ideal plant (measured 4e-12)


@pytest.mark.medium
def test_zero_rotor_bisect_equals_the_exact_optimum(zero_rotor):
    bisect = dualarm.optimize(zero_rotor, trajectory="quintic", method="bisect")
    exact = dualarm.optimize(zero_rotor, trajectory="quintic", method="exact", loop="open")
    assert bisect.feasible
    # 1e-5 s: the closed loop on the ideal plant tracks exactly, so its optimum is the open
    # loop's up to the bisection tolerance and the integration error (measured 1.8e-7 s)
    assert abs(bisect.duration - exact.duration) < 1e-5


# ---- the error left: step doubling ------------------------------------------------------------
@pytest.mark.parametrize("name", ["paper", "realistic", "zero-rotor"])
def test_step_doubling_bounds_the_torque_error(name):
    sc = (
        _zero_rotor(dualarm.load_scenario("paper"))
        if name == "zero-rotor"
        else dualarm.load_scenario(name)
    )
    loop = ClosedLoop(sc)
    fine = ClosedLoop(sc, substeps=2 * loop.substeps)
    # the open-loop optima of paper (quintic 1.62 s, cubic 1.82 s), where feasibility is decided,
    # and 0.2 s of rest after the motion
    for kind, T in (("quintic", 1.62), ("cubic", 1.8205)):
        tr = task_trajectory(sc, kind, T)
        a = simulate(sc, tr, t_end=T + 0.2, closed_loop=loop)
        b = simulate(sc, tr, t_end=T + 0.2, closed_loop=fine)
        assert a.completed and b.completed
        # Richardson: the error of the coarse run is (16/15) |a - b| for a 4th-order method.
        # Below 1e-6 of the torque limit (measured: paper 3.5e-7, realistic 2e-12, no rotors
        # 8e-8); faster motions on paper reach 1.1e-6 at 1 s and 1.9e-6 at 0.8 s
        err = 16.0 / 15.0 * float(np.abs(a.tau - b.tau).max())
        assert err < 1e-6 * float(a.limits["torque_max"].min()), (kind, err)


# ---- steps split at the reference's breaks ----------------------------------------------------
def test_reference_sides_at_a_break():
    tr = polynomial_trajectory("cubic", (0.0, 0.0, 0.0), (1.0, 0.5, 0.2), 1.0)
    out = np.empty((3, 3))
    want = np.stack(tr.evaluate(1.0))
    for side in (0, -1):  # at the end: the left limit, as Trajectory.evaluate
        ref_eval(tr.breaks, tr.coefs, 1.0, out[0], out[1], out[2], side)
        np.testing.assert_array_equal(out, want)
    assert np.all(np.abs(want[2]) > 0.5)  # the cubic ends with a jump of z̈_d to zero
    ref_eval(tr.breaks, tr.coefs, 1.0, out[0], out[1], out[2], 1)  # right limit: at rest
    np.testing.assert_array_equal(out[0], want[0])
    np.testing.assert_array_equal(out[1:], 0.0)
    ref_eval(tr.breaks, tr.coefs, 0.0, out[0], out[1], out[2], -1)  # before the start: at rest
    np.testing.assert_array_equal(out[1:], 0.0)
    # an interior break of a two-piece reference: left limit from the first piece
    from dualarm.trajectory import from_samples

    t = np.array([0.0, 0.5, 1.0])
    sp = from_samples(t, np.stack([t**2, t, t], axis=1))
    ref_eval(sp.breaks, sp.coefs, 0.5, out[0], out[1], out[2], -1)
    left = np.stack([np.polyval(sp.coefs[0, :, ::-1][a], 0.5) for a in range(3)])
    np.testing.assert_allclose(out[0], left, rtol=0, atol=1e-15)
    ref_eval(sp.breaks, sp.coefs, 0.5, out[0], out[1], out[2], 1)
    np.testing.assert_array_equal(out, np.stack(sp.evaluate(0.5)))


@pytest.mark.slow
def test_cubic_ending_between_samples_matches_the_twin(paper):
    # T = 0.5205 s falls between two 1-ms samples: the step across it integrates up to T with
    # the cubic's z̈_d and on from T at rest (before: the whole step with the cubic's z̈_d, ~1e-5 m
    # of tracking error and ~1 N m of torque error on the ideal plant)
    tr = task_trajectory(paper, "cubic", 0.5205)
    kern = simulate(paper, tr, t_end=0.6)
    twin = simulate_reference(paper, tr, t_end=0.6, atol=1e-10)
    assert kern.completed
    # 1e-8 m and 1e-3 N m: RK4's own error on this fast cubic (the commanded torques reach
    # ~300 N m; measured 2e-10 m and 3e-5 N m at T = 0.8205)
    assert np.abs(kern.z - twin.z).max() < 1e-8
    assert np.abs(kern.e_p).max() < 1e-8
    assert np.abs(kern.tau - twin.tau).max() < 1e-3
