"""The compiled closed loop (sim/kernels/ through simulate, simulate_batch and ClosedLoop.run) on
its own: exact tracking on the ideal plant, convergence and the Lyapunov function from an initial
error, the sample grid, batching, seeded noise, saturation, the early stop and the margins,
leaving the workspace, the contact wrench, the internal squeeze and digital control.

The comparison with the scipy twin is in test_scipy_twin.py."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dualarm
from dualarm.sim import kernels
from dualarm.sim.packed_loop import control_steps
from dualarm.sim.plant_batch import noise_sequence
from dualarm.sim.simulate import ClosedLoop, simulate, simulate_batch
from dualarm.trajectory.polynomial import polynomial_trajectory, task_trajectory

E0 = np.array([0.01, -0.01, 0.02])  # initial pose error [m, m, rad]
RECORDED = ("t", "z", "zd", "z_ref", "q", "qd", "tau", "tau_applied", "wrench", "contact", "V")


def _with(sc, section: str, **values):
    """A copy of scenario ``sc`` with some keys of one section replaced."""
    return sc.replace(**{section: dataclasses.replace(getattr(sc, section), **values)})


def _torque_error(system, ro) -> float:
    """max |τ - inverse dynamics at the reference states| over a rollout [N m]."""
    tau_id = system.inverse_dynamics(ro.z_ref, ro.zd_ref, ro.zdd_ref)
    return float(np.abs(ro.tau - tau_id).max())


def _margins(ro):
    """(3, N, 6) normalised margins of eq. 19 at every sample, as the kernel defines them."""
    lim = ro.limits
    m_q = np.minimum(ro.q - lim["joint_min"], lim["joint_max"] - ro.q)
    m_v = 1.0 - np.abs(ro.qd) / lim["velocity_max"]
    m_t = 1.0 - np.abs(ro.tau) / lim["torque_max"]
    return np.stack([m_q, m_v, m_t])


# ---- ideal plant: the closed loop reproduces the inverse dynamics ----------------------------
def test_ideal_torque_is_inverse_dynamics_at_fine_step(paper, paper_system):
    sc = _with(paper, "simulation", dt=1e-4)
    ro = simulate(sc, task_trajectory(sc, "quintic", 1.0))
    assert ro.completed and len(ro.t) == 10001
    # 1e-8 N m: with zero initial error the exact closed loop tracks the reference exactly and
    # eq. 12 reduces to the inverse dynamics; what remains is RK4 truncation, ~(dt)^4, which is
    # 3e-5 at dt = 1e-3 (next test), so ~3e-9 at dt = 1e-4 (measured 2.8e-9)
    assert _torque_error(paper_system, ro) < 1e-8
    # 1e-9 m / rad: tracking error (measured 2e-14)
    assert np.abs(ro.e_p).max() < 1e-9


def test_ideal_torque_at_paper_step_is_limited_by_rk4(paper, paper_system):
    tr = task_trajectory(paper, "quintic", 1.0)
    ro = simulate(paper, tr)
    ro_half = simulate(_with(paper, "simulation", dt=5e-4), tr)
    err, err_half = _torque_error(paper_system, ro), _torque_error(paper_system, ro_half)
    # 5e-5 N m at dt = 1e-3 (measured 3.2e-5): RK4's global error in ż is ~8e-8 m/s there and the
    # controller feeds ż errors back through K_s A (|K_s A| <= 200 x 5.6 ~ 1e3 N m s/m), so the
    # torque is off by a few 1e-5 (the brief's 2e-5 guess assumed a 1e-8 ż error: too tight)
    assert err < 5e-5
    # halving dt divides the error by ~2^4 = 16 (measured 17.3): the whole discrepancy is the
    # 4th-order truncation of RK4, not a modelling difference between kernel and numpy model
    assert 10.0 < err / err_half < 25.0
    # 1e-9: tracking error at dt = 1e-3 (measured 2.4e-10)
    assert np.abs(ro.e_p).max() < 1e-9


# ---- from an initial error: convergence and eq. 13 -------------------------------------------
def test_initial_error_converges_and_lyapunov_function_does_not_increase(paper):
    sc = _with(paper, "plant", initial_error=tuple(E0))
    ro = simulate(sc, task_trajectory(sc, "quintic", 1.0), t_end=3.0)  # 2 s of rest at the goal
    assert ro.completed and ro.t[-1] == 3.0
    # z(0) = z0 + initial error exactly (1e-15: one addition)
    np.testing.assert_allclose(ro.e_p[0], -E0, rtol=0, atol=1e-15)
    # 1 % of the initial error: e_p decays like exp(-γ t), γ = 10/s (measured 6e-13 relative)
    assert np.linalg.norm(ro.e_p[-1]) < 0.01 * np.linalg.norm(E0)
    # V̇ = -(A s0)ᵀ K_s (A s0) <= 0 on the ideal plant. The samples may increase only by the
    # integration error: RK4 truncation of the moving reference keeps s ~1e-8, i.e. V ~1e-15 J
    # against V(0) = 0.54 J; allow 1e-9 V(0) (measured largest increase 2.5e-16 V(0))
    V = ro.V
    assert V[0] > 0.1
    assert np.all(np.diff(V) <= 1e-9 * V[0])
    # and it does go to zero (measured V(3 s) = 3e-27 J)
    assert V[-1] < 1e-12 * V[0]


# ---- the sample grid --------------------------------------------------------------------------
def test_samples_end_at_t_end_with_a_shorter_last_step(paper):
    tr = task_trajectory(paper, "quintic", 1.0)
    ro = simulate(paper, tr, t_end=1.0005)
    assert len(ro.t) == 1002 and ro.t[-1] == 1.0005
    # 1e-15 s: t0 + k dt by one multiplication
    np.testing.assert_allclose(np.diff(ro.t)[:-1], 1e-3, rtol=0, atol=1e-15)
    np.testing.assert_allclose(ro.t[-1] - ro.t[-2], 5e-4, rtol=0, atol=1e-15)
    # a start time t0 != 0 shifts the grid
    tr1 = polynomial_trajectory("cubic", paper.task.start, paper.task.goal, 1.0, t0=0.25)
    ro1 = simulate(paper, tr1)
    assert ro1.t[0] == 0.25 and ro1.t[-1] == 1.25 and len(ro1.t) == 1001


# ---- batching -----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["paper", "realistic"])
def test_batch_equals_single_calls(name):
    sc = dualarm.load_scenario(name)
    z0, zf = sc.task.start, sc.task.goal
    trajs = [
        task_trajectory(sc, "quintic", 1.0),
        task_trajectory(sc, "cubic", 1.5),
        polynomial_trajectory("quintic", z0, zf, 0.7, t0=0.3),
        task_trajectory(sc, "cubic", 2.2),
    ]
    ends = [1.2, 1.5, 1.0005, 2.2]
    for t_end in (None, ends):
        batch = simulate_batch(sc, trajs, t_end=t_end)
        for b, tr in enumerate(trajs):
            one = simulate(sc, tr, t_end=None if t_end is None else t_end[b])
            assert batch[b].status_code == one.status_code == kernels.OK
            for key in RECORDED:
                # bit-identical: the batch runs the same per-trajectory kernel on the same
                # inputs (and the same noise rows), only in parallel
                np.testing.assert_array_equal(getattr(batch[b], key), getattr(one, key), key)


# ---- seeded noise -------------------------------------------------------------------------------
def test_noise_sequence_is_a_prefix_stable_function_of_the_seed():
    p = dualarm.load_scenario("realistic").plant
    long = noise_sequence(p, 5000)
    assert long.shape == (5000, 12)
    np.testing.assert_array_equal(noise_sequence(p, 10), long[:10])
    np.testing.assert_array_equal(noise_sequence(p, 1500), long[:1500])  # across a block
    np.testing.assert_array_equal(noise_sequence(p, 5000), long)
    # scale: std of 5000 normal samples is within 5 % of sigma (its standard error is 1 %)
    std = long.std(axis=0)
    np.testing.assert_allclose(std[:6], p.joint_angle_noise, rtol=0.05)
    np.testing.assert_allclose(std[6:], p.joint_velocity_noise, rtol=0.05)
    other = noise_sequence(dataclasses.replace(p, noise_seed=1), 10)
    assert not np.any(other == long[:10])


def test_noise_kept_between_runs_equals_a_fresh_draw(monkeypatch):
    """The kept standard normals (plant_batch._standard_normals) are the generator's own
    stream: short then long, long then short, and after the cache has dropped a seed."""
    from dualarm.sim import plant_batch as pb

    p = dataclasses.replace(dualarm.load_scenario("realistic").plant, noise_seed=12345)

    def fresh(n: int) -> np.ndarray:
        rng = np.random.default_rng(p.noise_seed)
        blocks = -(-n // pb.NOISE_BLOCK)
        raw = np.concatenate([rng.standard_normal((pb.NOISE_BLOCK, 12)) for _ in range(blocks)])
        scale = np.r_[np.full(6, p.joint_angle_noise), np.full(6, p.joint_velocity_noise)]
        return raw[:n] * scale

    for n in (700, 3000, 1024, 5000):
        np.testing.assert_array_equal(noise_sequence(p, n), fresh(n))
    monkeypatch.setattr(pb, "NOISE_CACHE_BYTES", 1)  # keeps one seed only
    for seed in (1, 2, 12345):
        noise_sequence(dataclasses.replace(p, noise_seed=seed), 2500)
    assert list(pb._DRAWN) == [12345]
    np.testing.assert_array_equal(noise_sequence(p, 4100), fresh(4100))
    noise_sequence(p, 10)[:] = 0.0  # a caller's copy: the kept draws are untouched
    np.testing.assert_array_equal(noise_sequence(p, 10), fresh(10))


def test_same_seed_same_rollout_other_seed_other_rollout():
    sc = dualarm.load_scenario("realistic")
    tr = task_trajectory(sc, "quintic", 1.5)
    a = simulate(sc, tr)
    b = simulate(sc, tr)
    c = simulate(dualarm.load_scenario("realistic"), tr)  # fresh scenario object, fresh loop
    for key in RECORDED:
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), key)
        np.testing.assert_array_equal(getattr(a, key), getattr(c, key), key)
    d = simulate(_with(sc, "plant", noise_seed=7), tr)
    quiet = simulate(_with(sc, "plant", joint_angle_noise=0.0, joint_velocity_noise=0.0), tr)
    assert a.completed and d.completed and quiet.completed
    for other in (d, quiet):
        dz = np.abs(other.z - a.z).max()
        # different noise, different run (from the first controller sample on) ...
        assert dz > 0 and np.abs(other.tau[0] - a.tau[0]).max() > 0
        # ... but the same motion within the noise's effect: 1e-3 m (measured 5e-5)
        assert dz < 1e-3


# ---- torque saturation --------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["paper", "realistic"])  # continuous / 1 kHz digital control
def test_saturation_clips_the_command(name):
    sc = _with(dualarm.load_scenario(name), "plant", torque_saturation=True)
    ro = simulate(sc, task_trajectory(sc, "quintic", 0.8))  # too fast for 30 N m
    tmax = ro.limits["torque_max"]
    assert ro.completed
    assert np.any(np.abs(ro.tau) > tmax)  # the command exceeds the limit somewhere ...
    np.testing.assert_array_equal(ro.tau_applied, np.clip(ro.tau, -tmax, tmax))  # ... is clipped
    assert np.all(np.abs(ro.tau_applied) <= tmax)


def test_no_saturation_applies_the_command(paper):
    ro = simulate(paper, task_trajectory(paper, "quintic", 0.8))
    assert np.any(np.abs(ro.tau) > ro.limits["torque_max"])
    np.testing.assert_array_equal(ro.tau_applied, ro.tau)


# ---- early stop and margins ---------------------------------------------------------------------
def test_stop_on_violation_and_margins(paper):
    tr = task_trajectory(paper, "quintic", 0.8)
    full = simulate(paper, tr)
    stopped = simulate(paper, tr, stop_on_violation=True)
    assert full.completed
    assert stopped.status_code == kernels.VIOLATION
    n = len(stopped.t)
    assert 1 < n < len(full.t)
    for key in RECORDED:  # the same run up to the stop, bit for bit
        np.testing.assert_array_equal(getattr(stopped, key), getattr(full, key)[:n], key)
    worst = _margins(stopped).min(axis=(0, 2))  # (N,) worst margin per sample
    assert worst[-1] < 0 and np.all(worst[:-1] >= 0)  # stopped at the first violation

    loop = ClosedLoop(paper)
    for ro, stop in ((full, False), (stopped, True)):
        bm, rec = loop.run([tr], record=False, stop_on_violation=stop)
        assert rec is None
        assert bm.status[0] == ro.status_code and bm.samples[0] == len(ro.t)
        m = _margins(ro)
        # exact: the kernel and numpy do the same float operations on the same recorded values
        np.testing.assert_array_equal(bm.margin[0], m.min(axis=1))
        np.testing.assert_array_equal(bm.index[0], m.argmin(axis=1))  # first occurrence
        values = np.stack([ro.q, ro.qd, ro.tau])  # (3, N, 6)
        idx = bm.index[0]
        np.testing.assert_array_equal(
            bm.value[0], np.take_along_axis(values, idx[:, None], 1)[:, 0]
        )
        np.testing.assert_array_equal(bm.times[0], ro.t[idx])


# ---- leaving the workspace ----------------------------------------------------------------------
def test_leaving_the_workspace_stops_with_a_status(paper):
    far = polynomial_trajectory("quintic", paper.task.start, [3.0, 1.85, 0.0], 1.0)
    ro = simulate(paper, far)  # never an exception
    assert ro.status_code == kernels.WORKSPACE and not ro.completed
    n_grid = ClosedLoop(paper).n_samples(0.0, 1.0)
    assert 1 < len(ro.t) < n_grid
    for key in RECORDED:
        assert np.all(np.isfinite(getattr(ro, key))), key
    # the last recorded pose is still reachable; the reference is then well outside the reach
    # of arm 1 (links 1-2 reach 1.5 m from the wrist, the wrist sits 0.35 m inside the object)
    dualarm.DualArmSystem(paper).joint_angles(ro.z[-1])
    bm, _ = ClosedLoop(paper).run([far], record=False)
    assert bm.status[0] == kernels.WORKSPACE and bm.samples[0] == len(ro.t)


# ---- contact wrenches ---------------------------------------------------------------------------
def test_contact_wrench_balances_the_object(paper):
    ro = simulate(paper, task_trajectory(paper, "quintic", 1.0))
    plant = dualarm.DualArmSystem.plant(paper)
    E = plant.grasp_matrix(ro.z)
    Hz, _, gz = plant.object_dynamics(ro.z, ro.zd)
    EF = (E @ ro.wrench[..., None])[..., 0]
    zdd, F = plant.forward_dynamics(ro.z, ro.zd, ro.tau_applied, q=ro.q)
    # 1e-9 N: the kernel's wrench is the numpy forward dynamics' (measured 5e-14, round-off on
    # wrenches of ~50 N)
    np.testing.assert_allclose(ro.wrench, F, rtol=0, atol=1e-9)
    # 1e-10 N: E F = H_z z̈ + g_z (eq. 3, C_z = 0) holds to round-off at the plant's own z̈
    np.testing.assert_allclose(EF, (Hz @ zdd[..., None])[..., 0] + gz, rtol=0, atol=1e-10)
    # 1e-4 N along the reference: at zero error z̈ = z̈_d up to RK4 truncation (<= 3e-5 m/s²
    # at dt = 1e-3, times the 2.5 kg object; measured 6e-6 N)
    np.testing.assert_allclose(EF, (Hz @ ro.zdd_ref[..., None])[..., 0] + gz, rtol=0, atol=1e-4)
    # contact frame: (f, λ, m) per arm, f along the normal into the object
    assert ro.contact.shape == (len(ro.t), 2, 3)
    n = plant.grasp.normals(ro.z)  # (N, 2, 2)
    f = np.sum(ro.wrench.reshape(-1, 2, 3)[..., :2] * n, axis=-1)
    np.testing.assert_allclose(ro.contact[..., 0], f, rtol=0, atol=1e-12)  # round-off
    # at rest at the start each arm carries half the weight, with no squeeze (minimum norm):
    # 1e-9 N, round-off of the 6x6 solve
    mg = paper.object.mass * paper.gravity
    np.testing.assert_allclose(ro.wrench[0, [1, 4]], mg / 2, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ro.contact[0, :, 0], 0.0, rtol=0, atol=1e-9)


def test_internal_squeeze_is_in_the_null_space_of_E(paper):
    tr = task_trajectory(paper, "quintic", 1.0)
    plain = simulate(paper, tr)
    squeeze = simulate(_with(paper, "controller", internal_force=(20.0, 20.0)), tr)
    # 1e-9 m: the squeeze changes τ by J_Bᵀ F_int with E F_int = 0, so Aᵀ τ and the motion are
    # unchanged (measured 2e-21: the same arithmetic up to round-off)
    np.testing.assert_allclose(squeeze.z, plain.z, rtol=0, atol=1e-9)
    assert np.abs(squeeze.tau - plain.tau).max() > 1.0  # the arms do work harder ...
    # ... to push 20 N more along each normal; tangential forces and moments unchanged
    # (1e-9 N: round-off, measured 5e-14)
    df = squeeze.contact - plain.contact
    np.testing.assert_allclose(df[..., 0], 20.0, rtol=0, atol=1e-9)
    np.testing.assert_allclose(df[..., 1:], 0.0, rtol=0, atol=1e-9)
    E = dualarm.DualArmSystem(paper).grasp_matrix(plain.z)
    dF = squeeze.wrench - plain.wrench
    np.testing.assert_allclose((E @ dF[..., None])[..., 0], 0.0, rtol=0, atol=1e-9)


# ---- digital control ----------------------------------------------------------------------------
def test_digital_control_holds_the_torque(paper):
    sc = _with(paper, "plant", control_period=0.005, initial_error=tuple(E0))
    assert control_steps(sc.plant, sc.simulation.dt) == 5
    ro = simulate(sc, task_trajectory(sc, "quintic", 1.0))
    assert ro.completed and len(ro.t) == 1001
    blocks = ro.tau[:1000].reshape(200, 5, 6)
    # exact: the command of sample 5m is held over samples 5m..5m+4 (zero-order hold) ...
    np.testing.assert_array_equal(blocks, np.repeat(blocks[:, :1], 5, axis=1))
    np.testing.assert_array_equal(ro.V[:1000].reshape(200, 5), np.repeat(ro.V[:1000:5, None], 5, 1))
    # ... and changes from one controller sample to the next
    assert np.all(np.abs(np.diff(blocks[:, 0], axis=0)).max(axis=1) > 0)
    np.testing.assert_array_equal(ro.tau_applied, ro.tau)
    # the loop still pulls the 1-2 cm initial error in: below 1 mm / 1 mrad at the end
    # (measured 7e-5; the 5-ms hold lags, up to 7e-3 during the motion)
    assert np.abs(ro.e_p[-1]).max() < 1e-3


def test_kernel_reference_matches_trajectory_evaluate():
    # the kernel's piecewise-polynomial evaluation (bisection over the breaks) against the
    # numpy one, on a 199-piece spline, inside, on the breaks and outside the motion
    from dualarm.sim.kernels.zref import ref_eval
    from dualarm.trajectory import from_samples

    t = np.linspace(0.0, 2.0, 200)
    z = np.stack([np.sin(t), np.cos(2 * t), t**3], axis=1)
    tr = from_samples(t, z)
    rng = np.random.default_rng(5)
    times = np.concatenate([rng.uniform(-0.5, 2.5, 300), t])
    out = np.empty((3, 3))
    for ti in times:
        ref_eval(tr.breaks, tr.coefs, ti, out[0], out[1], out[2])
        want = np.stack(tr.evaluate(ti))
        np.testing.assert_allclose(out, want, rtol=0, atol=1e-12)  # same Horner arithmetic


def test_compiled_inverse_dynamics_matches_the_model():
    # the kernel's open-loop inverse dynamics (ClosedLoop.inverse_dynamics) against the
    # numpy model along a path with velocities and accelerations: rounding only (1e-10 N m)
    from dualarm.trajectory import task_trajectory

    sc = dualarm.load_scenario("paper")
    tr = task_trajectory(sc, "cubic", 1.3)
    z, zd, zdd = tr.evaluate(np.linspace(0.0, 1.3, 301))
    q, qd, tau = ClosedLoop(sc).inverse_dynamics(z, zd, zdd)
    model = dualarm.DualArmSystem(sc)
    np.testing.assert_allclose(q, model.joint_angles(z), rtol=0, atol=1e-12)
    A, _ = model.velocity_maps(z, zd)
    np.testing.assert_allclose(qd, (A @ zd[..., None])[..., 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(tau, model.inverse_dynamics(z, zd, zdd), rtol=0, atol=1e-10)


def test_rollout_extras_are_the_numpy_models_bit_for_bit(paper):
    # the compiled pass behind simulate_batch (sample times, reference, contact frame) against
    # sample_times, Trajectory.evaluate and contact_frame_wrenches: the same arithmetic, so
    # equal, for one- and many-piece references, early stops and an end past the motion
    from dualarm.sim.sampling import sample_times
    from dualarm.trajectory import from_samples

    t = np.linspace(0.0, 1.6, 120)
    spline = from_samples(t, task_trajectory(paper, "quintic", 1.6)(t))
    refs = [task_trajectory(paper, "quintic", d) for d in (0.5, 1.3, 2.1)] + [spline]
    model = dualarm.DualArmSystem(paper)
    loop = ClosedLoop(paper)
    for t_end, stop in ((None, True), (2.2337, False)):
        for ro in simulate_batch(paper, refs, t_end=t_end, stop_on_violation=stop):
            end = ro.trajectory.breaks[-1] if t_end is None else t_end
            want_t = sample_times(ro.trajectory.t0, end, loop.dt)[: len(ro.t)]
            np.testing.assert_array_equal(ro.t, want_t)
            for got, want in zip(
                (ro.z_ref, ro.zd_ref, ro.zdd_ref), ro.trajectory.evaluate(ro.t), strict=True
            ):
                np.testing.assert_array_equal(got, want)
            np.testing.assert_array_equal(ro.contact, model.contact_frame_wrenches(ro.z, ro.wrench))


def test_shared_loop_is_keyed_on_the_scenarios_value(paper):
    from dualarm.sim.simulate import shared_loop

    again = dualarm.load_scenario("paper")  # another object, the same value
    assert again is not paper and shared_loop(again) is shared_loop(paper)
    other = _with(paper, "plant", viscous_friction=(0.1,) * 6)
    assert shared_loop(other) is not shared_loop(paper)
    assert shared_loop(other).scenario == other
