"""The lane kernel (sim/kernels/lanes*.py) against the scalar kernel (rollout_one): every rollout
of a batch bit for bit its single run, on every plant option, with mixed durations, early stops,
failures, sub-steps and break splits; masking, thread count and per-rollout plants."""

from __future__ import annotations

import dataclasses

import numba
import numpy as np
import pytest

import dualarm
from dualarm.sim import OK, VIOLATION, WORKSPACE, ClosedLoop
from dualarm.sim.simulate import REC_KEYS
from dualarm.trajectory import from_samples
from dualarm.trajectory.polynomial import polynomial_trajectory, task_trajectory
from dualarm.trajectory.trajectory import Trajectory

E0 = (0.01, -0.01, 0.02)  # initial pose error [m, m, rad]


def _with(sc, section: str, **values):
    """A copy of scenario ``sc`` with some keys of one section replaced."""
    return sc.replace(**{section: dataclasses.replace(getattr(sc, section), **values)})


def _zero_rotor(sc):
    arms = tuple(dataclasses.replace(a, rotor_inertias=(0.0, 0.0, 0.0)) for a in sc.arms)
    return sc.replace(name="zero-rotor", arms=arms)


def _scenarios():
    paper = dualarm.load_scenario("paper")
    return {
        "paper": paper,
        "initial-error": _with(paper, "plant", initial_error=E0),
        "noise-continuous": _with(
            paper, "plant", joint_angle_noise=1e-4, joint_velocity_noise=1e-3, noise_seed=3
        ),
        "zoh-5ms": _with(paper, "plant", control_period=0.005, initial_error=E0),
        "realistic": dualarm.load_scenario("realistic"),
        "saturation-friction-masses": _with(
            paper,
            "plant",
            torque_saturation=True,
            viscous_friction=(0.3, 0.2, 0.1, 0.3, 0.2, 0.1),
            object_mass_scale=1.3,
            link_mass_scale=0.8,
        ),
        "squeeze": _with(paper, "controller", internal_force=(15.0, 25.0)),
        "zero-rotor-substeps": _zero_rotor(paper),
    }


def _references(sc, rng):
    """Mixed references: kinds, durations between samples, later starts, a many-piece spline,
    one that leaves the workspace, one too fast for the torque limits."""
    z0, zf = sc.task.start, sc.task.goal
    t = np.linspace(0.0, 1.3, 12)  # knots between samples: steps split at each
    u = (t / 1.3) ** 2 * (3 - 2 * t / 1.3)
    spline = from_samples(t, np.asarray(z0) + u[:, None] * (np.asarray(zf) - z0))
    # two rest-to-rest cubics: z̈_d jumps at t = 0.5 s, a sample (stage 0 from the right limit)
    zm = 0.5 * (np.asarray(z0) + np.asarray(zf))
    a, b = polynomial_trajectory("cubic", z0, zm, 0.5), polynomial_trajectory("cubic", zm, zf, 0.7)
    two = Trajectory("two cubics", np.array([0.0, 0.5, 1.2]), np.concatenate([a.coefs, b.coefs]))
    refs = [
        task_trajectory(sc, "quintic", 1.0 + rng.uniform(0.0, 0.5)),
        task_trajectory(sc, "cubic", 0.8205),
        polynomial_trajectory("quintic", z0, zf, 0.7, t0=0.3),
        task_trajectory(sc, "cubic", 1.5),
        spline,
        two,
        polynomial_trajectory("quintic", z0, [3.0, 1.85, 0.0], 0.6),  # leaves the workspace
        task_trajectory(sc, "quintic", 0.6),  # breaks the torque limits
        task_trajectory(sc, "quintic", 0.9),
        task_trajectory(sc, "cubic", 1.1),
        polynomial_trajectory("cubic", z0, zf, 0.5, t0=0.1),
        task_trajectory(sc, "quintic", 2.5),  # within the limits
    ]
    ends = [tr.breaks[-1] + rng.choice([0.0, 0.0123, 0.2]) for tr in refs]
    return refs, ends


def _assert_same(batch, singles, label):
    (bm, rec), parts = batch, singles
    for b, (bm1, rec1) in enumerate(parts):
        for f in ("margin", "index", "value", "status", "samples", "times"):
            np.testing.assert_array_equal(getattr(bm, f)[b], getattr(bm1, f)[0], f"{label} {f}")
        if rec is not None:
            for k in REC_KEYS:
                np.testing.assert_array_equal(rec[k][b], rec1[k][0], f"{label} {k} rollout {b}")


@pytest.mark.medium
@pytest.mark.parametrize("name", list(_scenarios()))
@pytest.mark.parametrize("stop", [False, True])
def test_lane_kernel_is_the_scalar_kernel_bit_for_bit(name, stop):
    sc = _scenarios()[name]
    loop = ClosedLoop(sc)
    refs, ends = _references(sc, np.random.default_rng(len(name) + stop))
    for record in (True, False):
        batch = loop.run(refs, ends, record=record, stop_on_violation=stop)
        n = batch[0].samples
        singles = []
        for tr, e in zip(refs, ends, strict=True):
            one = loop.run([tr], e, record=record, stop_on_violation=stop)  # rollout_one
            if record:  # pad to the batch's sample count, as the batch records
                one = (one[0], {k: _pad(v, batch[1][k].shape[1]) for k, v in one[1].items()})
            singles.append(one)
        _assert_same(batch, singles, f"{name} stop={stop} record={record}")
    status = batch[0].status
    # the batch mixes outcomes: runs to the end and (unless the torque saturates) leaves the
    # workspace, or stops early
    if stop:
        assert np.any(status == VIOLATION)
    else:
        assert np.any(status == OK)
        assert sc.plant.torque_saturation or np.any(status == WORKSPACE)
    assert np.all(n <= [loop.n_samples(tr.t0, e) for tr, e in zip(refs, ends, strict=True)])


def _pad(a, n):
    out = np.full((1, n, *a.shape[2:]), np.nan)
    out[:, : a.shape[1]] = a
    return out


def test_a_failing_lane_does_not_disturb_its_neighbours(paper):
    loop = ClosedLoop(paper)
    good = task_trajectory(paper, "quintic", 1.2)
    bad = polynomial_trajectory("quintic", paper.task.start, [3.0, 1.85, 0.0], 0.4)
    alone, _ = loop.run([good, good], record=False)
    for mix in ([bad, good], [good, bad, good, bad, bad, good, good, bad, good]):
        bm, _ = loop.run(mix, record=False)
        for b, tr in enumerate(mix):
            want = alone if tr is good else loop.run([bad], record=False)[0]
            assert bm.status[b] == want.status[0]
            np.testing.assert_array_equal(bm.margin[b], want.margin[0])
            np.testing.assert_array_equal(bm.samples[b], want.samples[0])


def test_thread_count_does_not_change_results():
    sc = dualarm.load_scenario("realistic")
    loop = ClosedLoop(sc)
    refs = [task_trajectory(sc, "quintic", 0.8 + 0.05 * i) for i in range(19)]
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = loop.run(refs, record=True)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        many = loop.run(refs, record=True)
    finally:
        numba.set_num_threads(old)
    for f in ("margin", "index", "value", "status", "samples"):
        np.testing.assert_array_equal(getattr(one[0], f), getattr(many[0], f), f)
    for k in REC_KEYS:
        np.testing.assert_array_equal(one[1][k], many[1][k], k)


def test_one_reference_on_many_plants_equals_each_plants_own_loop():
    base = dualarm.load_scenario("realistic")
    rng = np.random.default_rng(8)
    plants = [
        _with(
            base,
            "plant",
            object_mass_scale=float(rng.uniform(0.8, 1.4)),
            link_mass_scale=float(rng.uniform(0.9, 1.1)),
            viscous_friction=tuple(rng.uniform(0.0, 0.5, 6)),
            initial_error=tuple(rng.normal(0.0, 0.005, 3)),
            noise_seed=int(rng.integers(0, 1000)),  # each plant its own noise
        )
        for _ in range(11)
    ]
    assert base.plant.has_noise
    tr = task_trajectory(base, "quintic", 1.7)
    loop = ClosedLoop(base)
    packed = loop.plant_batch(plants)
    assert len(packed) == 11 and packed.dynamics.shape == (11, len(loop.dyn_p))
    bm, rec = loop.run([tr], record=True, plants=packed)
    again, _ = loop.run([tr], record=False, plants=plants)  # scenarios packed on the fly
    np.testing.assert_array_equal(again.margin, bm.margin)
    scalar, _ = loop.run([tr], record=False, plants=packed, kernel="scalar")
    np.testing.assert_array_equal(scalar.margin, bm.margin)
    for b, sc in enumerate(plants):
        own_bm, own_rec = ClosedLoop(sc).run([tr], record=True)
        np.testing.assert_array_equal(bm.margin[b], own_bm.margin[0])
        np.testing.assert_array_equal(bm.status[b], own_bm.status[0])
        for k in REC_KEYS:
            np.testing.assert_array_equal(rec[k][b], own_rec[k][0], k)
    assert len({float(m) for m in bm.margin[:, 2].min(axis=1)}) == 11  # the plants differ
    other = _with(base, "plant", joint_angle_noise=0.0)
    with pytest.raises(dualarm.SimulationError, match="beyond the plant keys"):
        loop.plant_batch([other])


def test_references_with_more_coefficients_use_the_scalar_batch(paper):
    # a degree-8 polynomial (9 coefficients, above the lane kernel's KMAX = 8): the scalar batch
    # kernel runs it, with the same results as single runs
    quintic = task_trajectory(paper, "quintic", 1.2)
    padded = Trajectory("padded", quintic.breaks, np.concatenate(
        [quintic.coefs, np.zeros((1, 3, 3))], axis=2))  # fmt: skip
    loop = ClosedLoop(paper)
    bm, _ = loop.run([padded, quintic], record=False)
    one, _ = loop.run([quintic], record=False)
    np.testing.assert_array_equal(bm.margin[0], one.margin[0])
    np.testing.assert_array_equal(bm.margin[1], one.margin[0])


def test_kernel_choice_changes_nothing(paper):
    loop = ClosedLoop(_with(paper, "plant", initial_error=E0))
    refs = [task_trajectory(paper, "quintic", 1.0 + 0.1 * i) for i in range(3)]
    lanes = loop.run(refs, record=True, kernel="lanes")
    scalar = loop.run(refs, record=True, kernel="scalar")
    one = loop.run(refs[:1], record=True, kernel="lanes")  # a block with one busy lane
    single = loop.run(refs[:1], record=True)  # rollout_one
    for a, b in ((lanes, scalar), (one, single)):
        np.testing.assert_array_equal(a[0].margin, b[0].margin)
        for k in REC_KEYS:
            np.testing.assert_array_equal(a[1][k], b[1][k], k)
    with pytest.raises(dualarm.SimulationError, match="unknown kernel"):
        loop.run(refs, kernel="gpu")
