"""The numpy/scipy twin (sim/scipy_twin.py) against the compiled kernel (sim/kernels/).

The twin integrates the same closed loop with scipy's DOP853 at rtol 1e-10, built only from the
model API (DualArmSystem, HybridController, Grasp). Agreement is checked on the realistic plant
without noise (digital control, friction, heavier object, saturation), on the ideal paper plant
under continuous control, with seeded noise, and with a 5-ms controller period.

The scipy runs are the slow part (about a second of CPU per 0.1 s of simulated time): each runs
once per module through a fixture and is kept short (0.2-1.5 s of simulated time).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dualarm
from dualarm.model.system import DualArmSystem
from dualarm.sim import kernels
from dualarm.sim.kernels.layout import pack_geometry
from dualarm.sim.kernels.plant import estimate as kernel_estimate
from dualarm.sim.scipy_twin import (
    TwinWorkspaceError,
    estimate_object_state,
    sample_times,
    simulate_reference,
)
from dualarm.sim.simulate import ClosedLoop, simulate
from dualarm.trajectory.polynomial import polynomial_trajectory, task_trajectory

E0 = (0.01, -0.01, 0.02)  # initial pose error [m, m, rad]


def _with(sc, section: str, **values):
    """A copy of scenario ``sc`` with some keys of one section replaced."""
    return sc.replace(**{section: dataclasses.replace(getattr(sc, section), **values)})


def _gap(a, b, key: str) -> float:
    """max |a.key - b.key| over the rollout."""
    return float(np.abs(getattr(a, key) - getattr(b, key)).max())


# ---- runs (module scope: the scipy integrations take seconds) ---------------------------------
@pytest.fixture(scope="module")
def quiet_realistic():
    """realistic without sensor noise: 1 kHz ZOH control, friction, 1.2x object, saturation;
    a 1.5-s quintic, kernel and twin."""
    sc = _with(
        dualarm.load_scenario("realistic"), "plant", joint_angle_noise=0.0, joint_velocity_noise=0.0
    )
    tr = task_trajectory(sc, "quintic", 1.5)
    return simulate(sc, tr), simulate_reference(sc, tr)


@pytest.fixture(scope="module")
def paper_from_error():
    """Ideal paper plant, continuous control, from an initial error; the first 0.6 s of a 1-s
    quintic. Kernel at dt = 1e-3 and 5e-4 (every other sample), and the twin."""
    sc = _with(dualarm.load_scenario("paper"), "plant", initial_error=E0)
    tr = task_trajectory(sc, "quintic", 1.0)
    kern = simulate(sc, tr, t_end=0.6)
    fine = simulate(_with(sc, "simulation", dt=5e-4), tr, t_end=0.6)
    # atol 1e-10 on states of order 1 (m, rad, m/s): four orders below the 1e-6 agreement
    # asked for, and a third fewer steps than 1e-12 near the rest states
    ref = simulate_reference(sc, tr, t_end=0.6, atol=1e-10)
    return kern, fine, ref


@pytest.fixture(scope="module")
def noisy_realistic():
    """realistic as shipped (seeded noise on q, q̇): the first 0.3 s of a 1.5-s quintic."""
    sc = dualarm.load_scenario("realistic")
    tr = task_trajectory(sc, "quintic", 1.5)
    return simulate(sc, tr, t_end=0.3), simulate_reference(sc, tr, t_end=0.3)


@pytest.fixture(scope="module")
def digital_paper():
    """paper with a 5-ms controller period (dt = 1 ms) from an initial error, first 0.5 s."""
    sc = _with(dualarm.load_scenario("paper"), "plant", control_period=0.005, initial_error=E0)
    tr = task_trajectory(sc, "quintic", 1.0)
    return simulate(sc, tr, t_end=0.5), simulate_reference(sc, tr, t_end=0.5)


# ---- building blocks --------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("t0", "t_end", "dt"),
    [(0.0, 1.0, 1e-3), (0.0, 1.0005, 1e-3), (0.3, 2.0, 1e-3), (0.0, 0.7, 3e-4)],
)
def test_sample_times_are_the_kernels(paper, t0, t_end, dt):
    # the grid both implementations record on is the one the compiled kernel steps through
    from dualarm.trajectory import polynomial_trajectory

    sc = _with(paper, "simulation", dt=dt)
    loop = ClosedLoop(sc)
    tr = polynomial_trajectory("quintic", sc.task.start, sc.task.goal, 2.5, t0=t0)
    bm, _ = loop.run([tr], t_end=t_end, record=False)
    t = sample_times(t0, t_end, dt)
    assert bm.samples[0] == len(t)
    assert t[0] == t0 and t[-1] == t_end and np.all(np.diff(t) <= dt * (1 + 1e-9))


def test_estimate_is_exact_for_consistent_measurements(paper, paper_system):
    rng = np.random.default_rng(3)
    z0, zf = np.asarray(paper.task.start), np.asarray(paper.task.goal)
    for u in rng.uniform(0.0, 1.0, 10):
        z = z0 + u * (zf - z0)
        zd = rng.normal(0.0, 0.5, 3)
        q = paper_system.joint_angles(z)
        A, _ = paper_system.velocity_maps(z, zd, q)
        zh, zdh = estimate_object_state(paper_system, q, A @ zd)
        # 1e-12: forward kinematics undoes inverse kinematics up to round-off (entries O(1))
        np.testing.assert_allclose(zh, z, rtol=0, atol=1e-12)
        np.testing.assert_allclose(zdh, zd, rtol=0, atol=1e-12)


def test_estimate_matches_the_kernel(paper, paper_system):
    rng = np.random.default_rng(4)
    geo = pack_geometry(paper_system)
    q0 = paper_system.start_configuration
    for _ in range(20):
        # inconsistent (noisy) measurements: the two arms disagree and the estimate averages
        q = q0 + rng.normal(0.0, 0.05, 6)
        qd = rng.normal(0.0, 1.0, 6)
        zh, zdh = np.empty(3), np.empty(3)
        kernel_estimate(q, qd, geo, zh, zdh)
        z_ref, zd_ref = estimate_object_state(paper_system, q, qd)
        # 1e-12: the same formulas, written out vs through the model API (round-off)
        np.testing.assert_allclose(z_ref, zh, rtol=0, atol=1e-12)
        np.testing.assert_allclose(zd_ref, zdh, rtol=0, atol=1e-12)


def _turned_configuration(system, theta: float) -> tuple[np.ndarray, np.ndarray]:
    """Object pose with rotation ``theta`` beyond ±π and joint angles as an unwrapped history
    would carry them: each arm's joint sum is the object's θ plus the whole turns it has at the
    start configuration (2π for arm 1 of ``paper``, 0 for arm 2)."""
    z = np.array([0.9, 1.45, theta])
    q = system.joint_angles(z)
    q0, th0 = system.start_configuration, system.scenario.task.start[2]
    for i, grasp_angle in enumerate(system.grasp.angles):
        turns = np.round((q0[3 * i : 3 * i + 3].sum() - grasp_angle - th0) / (2 * np.pi))
        have = q[3 * i : 3 * i + 3].sum() - grasp_angle
        q[3 * i] += 2 * np.pi * turns + theta - have  # a whole number of turns
    return z, q


def test_reference_estimate_keeps_theta_beyond_pi(paper, paper_system):
    z, q = _turned_configuration(paper_system, 3.3)
    zh, _ = estimate_object_state(paper_system, q, np.zeros(6))
    np.testing.assert_allclose(zh, z, rtol=0, atol=1e-12)  # round-off


def test_kernel_estimate_keeps_theta_beyond_pi(paper, paper_system):
    z, q = _turned_configuration(paper_system, 3.3)
    zh, zdh = np.empty(3), np.empty(3)
    kernel_estimate(q, np.zeros(6), pack_geometry(paper_system), zh, zdh)
    np.testing.assert_allclose(zh, z, rtol=0, atol=1e-12)  # kernel gives θ = 3.3 - 2π


def test_reference_rejects_a_bad_end_time(paper):
    tr = task_trajectory(paper, "quintic", 1.0)
    with pytest.raises(dualarm.SimulationError, match="end time"):
        simulate_reference(paper, tr, t_end=0.0)


# ---- the twin on its own ------------------------------------------------------------------------
@pytest.mark.slow
def test_reference_torque_is_inverse_dynamics_on_the_ideal_plant(paper, paper_system):
    tr = task_trajectory(paper, "quintic", 1.0)
    ref = simulate_reference(paper, tr, t_end=0.2, atol=1e-10)  # the worst error is at 0.09 s
    kern = simulate(paper, tr, t_end=0.2)
    tau_id = paper_system.inverse_dynamics(ref.z_ref, ref.zd_ref, ref.zdd_ref)
    # 1e-7 N m: DOP853 at rtol 1e-10 leaves ż errors of ~1e-10 m/s, amplified ~1e3 by the
    # feedback (measured 2e-9); the kernel's 3e-5 at dt = 1e-3 is therefore its RK4 truncation
    assert np.abs(ref.tau - tau_id).max() < 1e-7
    assert np.abs(ref.e_p).max() < 1e-11  # measured 2e-14
    # kernel vs twin at zero error: 5e-5 N m, the kernel's RK4 error (test_simulate.py;
    # measured 3.2e-5), and z to 1e-9 (measured 2.4e-10)
    assert _gap(kern, ref, "tau") < 5e-5
    assert _gap(kern, ref, "z") < 1e-9


@pytest.mark.slow
def test_reference_lyapunov_function_does_not_increase(paper_from_error):
    _, _, ref = paper_from_error
    V = ref.V
    # V̇ = -(A s0)ᵀ K_s (A s0) <= 0 along the accurate (DOP853) solution; sampled increases are
    # allowed only at the integration-error level, 1e-9 V(0) (V(0) = 0.54 J)
    assert V[0] > 0.1
    assert np.all(np.diff(V) <= 1e-9 * V[0])
    assert V[-1] < 1e-3 * V[0]  # s0 decays at the K_s rate (tens of ms)


# ---- kernel vs twin ---------------------------------------------------------------------------
@pytest.mark.slow
def test_kernel_matches_reference_on_realistic_without_noise(quiet_realistic):
    kern, ref = quiet_realistic
    assert kern.completed and ref.completed
    np.testing.assert_array_equal(kern.t, ref.t)
    assert np.any(np.abs(kern.tau) > kern.limits["torque_max"])  # saturation is exercised
    # z: the brief asks 1e-6 over the whole run; the agreement is far better (measured 9e-14):
    # with the torque held between 1-ms samples the RK4 step integrates the smooth open-loop
    # arm dynamics (time scale ~1 s), whose truncation error is negligible, and the feedback
    # happens at the samples in both. 1e-9 m / rad leaves room for DOP853's own rtol 1e-10
    assert _gap(kern, ref, "z") < 1e-9
    assert _gap(kern, ref, "zd") < 1e-8  # measured 7e-13
    assert _gap(kern, ref, "q") < 1e-8  # measured 3e-13
    # torques: the controller maps state differences to torque with gain ~1e3 N m s:
    # 1e-6 N m (measured 8e-11)
    assert _gap(kern, ref, "tau") < 1e-6
    assert _gap(kern, ref, "tau_applied") < 1e-6
    assert _gap(kern, ref, "wrench") < 1e-6  # measured 4e-11 N
    assert _gap(kern, ref, "V") < 1e-9  # measured 6e-14 J


@pytest.mark.slow
def test_kernel_matches_reference_on_the_ideal_plant_continuous(paper_from_error):
    kern, fine, ref = paper_from_error
    assert len(kern.t) == len(ref.t) == 601
    np.testing.assert_allclose(fine.t[::2], ref.t, rtol=0, atol=1e-14)  # the same instants
    # z: 1e-6 (measured 4e-8). With continuous control RK4 also integrates the stiff feedback
    # (closed-loop rates up to ~330/s, i.e. λ dt = 0.33 at dt = 1e-3) through the initial
    # transient; its truncation error dominates the comparison ...
    dz, dz_fine = _gap(kern, ref, "z"), float(np.abs(fine.z[::2] - ref.z).max())
    assert dz < 1e-6
    # ... torques: 2e-2 N m (measured 6e-3, the ż error ~1e-5 m/s of the transient times the
    # feedback gain), on commands of up to 190 N m during the transient
    dtau, dtau_fine = _gap(kern, ref, "tau"), float(np.abs(fine.tau[::2] - ref.tau).max())
    assert dtau < 2e-2
    # ... which halving dt divides by ~2^4 = 16: 4th-order RK4 truncation, not a model
    # difference (measured ratios 18.4 for z and 18.3 for τ)
    assert 10.0 < dz / dz_fine < 25.0
    assert 10.0 < dtau / dtau_fine < 25.0
    assert _gap(kern, ref, "V") < 1e-4  # measured 1.2e-5 J against V(0) = 0.54 J


@pytest.mark.slow
def test_kernel_matches_reference_with_noise(noisy_realistic):
    kern, ref = noisy_realistic
    # the twin uses the same noise rows (noise_sequence, row = controller sample) and the same
    # estimate; other noise rows change this run by 4e-5 m in z and 3.7 N m in τ (another
    # seed). Measured: z 6e-14, τ 7e-11 (as without noise, the 1-kHz hold)
    assert _gap(kern, ref, "z") < 1e-9
    assert _gap(kern, ref, "tau") < 1e-6
    assert _gap(kern, ref, "V") < 1e-9


@pytest.mark.slow
def test_kernel_matches_reference_with_a_5ms_controller(digital_paper):
    kern, ref = digital_paper
    # torque held over 5 samples in both (exact, by construction in the twin)
    blocks = ref.tau[:500].reshape(100, 5, 6)
    np.testing.assert_array_equal(blocks, np.repeat(blocks[:, :1], 5, axis=1))
    # z: 1e-9 (measured 2e-12); τ: 1e-5 N m (measured 3e-7: the ż error ~4e-10 m/s after the
    # 5-ms holds, through the ~1e3 feedback gain)
    assert _gap(kern, ref, "z") < 1e-9
    assert _gap(kern, ref, "tau") < 1e-5
    assert _gap(kern, ref, "wrench") < 1e-5


@pytest.mark.slow
def test_reference_raises_where_the_kernel_stops_at_the_workspace(paper):
    far = polynomial_trajectory("quintic", paper.task.start, [3.0, 1.85, 0.0], 0.5)
    kern = simulate(paper, far)
    assert kern.status_code == kernels.WORKSPACE
    with pytest.raises(TwinWorkspaceError) as info:
        simulate_reference(paper, far, atol=1e-10)
    assert isinstance(info.value, dualarm.SimulationError)
    assert isinstance(info.value.__cause__, dualarm.UnreachableError)
    # the kernel records its last good sample t_k and fails inside the step [t_k, t_k + dt];
    # the twin fails at the first DOP853 stage past the boundary: the same step, 2 dt slack
    # (measured: kernel's last sample 0.272 s, twin 0.27259 s)
    dt = paper.simulation.dt
    assert kern.t[-1] - 2 * dt <= info.value.time <= kern.t[-1] + 2 * dt


def test_reference_model_is_the_plant(paper):
    """The twin's plant carries the scenario's mass scales, its controller the nominal model."""
    from dualarm.sim.scipy_twin import TwinLoop

    sc = _with(paper, "plant", object_mass_scale=1.2, link_mass_scale=0.9)
    loop = TwinLoop(sc)
    assert loop.plant.body.mass == pytest.approx(1.2 * paper.object.mass, rel=1e-15)
    assert loop.model.body.mass == paper.object.mass
    assert loop.plant.arms[0].masses[0] == pytest.approx(0.9 * paper.arms[0].link_masses[0])
    assert loop.controller.system is loop.model
    assert isinstance(loop.plant, DualArmSystem)
