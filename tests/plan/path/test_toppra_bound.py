"""Tests of the time-optimal bound (toppra) along the task's straight path,
dualarm.plan.path.toppra_bound.

Numbers measured on ``paper`` (2-core machine) that the tolerances below are drawn from:
duration 1.16478 s (500 grid points), 1.16377 s (1000), 1.16325 s (2000), 1.16299 s (4000):
first-order convergence, 500 vs 1000 differ by 0.087 %. Fine re-check at 1000 points:
max |τ|/τmax = 1 + 3e-7, max |q̇|/v_max = 0.47. Polynomial optima: cubic 1.8182 s, quintic
1.6210 s (open loop exact and closed-loop bisection agree to 1e-6 s on ``paper``).
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import dualarm.plan.path.toppra_bound as bound_mod
from dualarm import DualArmError, DualArmSystem, InfeasibleError, UnreachableError
from dualarm.plan import optimize
from dualarm.plan.path.toppra_bound import (
    TimeOptimalBound,
    closed_loop_check,
    path_coefficients,
    time_optimal_bound,
)
from dualarm.scenario import as_array
from dualarm.sim import ClosedLoop


@pytest.fixture(scope="module")
def bound(paper) -> TimeOptimalBound:
    return time_optimal_bound(paper, grid_points=1000)


def _path(sc, s):
    z0 = as_array(sc.task.start)
    delta = as_array(sc.task.goal) - z0
    return z0 + np.asarray(s)[:, None] * delta, delta


# --------------------------------------------------------------------------- decomposition


def test_decomposition_matches_inverse_dynamics(paper):
    """τ(s, ṡ, s̈) = a s̈ + b ṡ² + c holds exactly (τ is affine in z̈ and a quadratic form in ż
    along the fixed path): only rounding remains, ~1e-13 N m on torques of ~50 N m, so 1e-9 N m
    is a tight but safe tolerance."""
    rng = np.random.default_rng(0)
    s = rng.uniform(0.0, 1.0, 200)
    sd = rng.uniform(0.0, 3.0, 200)
    sdd = rng.uniform(-20.0, 20.0, 200)
    a, b, c, V = path_coefficients(ClosedLoop(paper), s)
    z, delta = _path(paper, s)
    _, qd, tau = ClosedLoop(paper).inverse_dynamics(z, sd[:, None] * delta, sdd[:, None] * delta)
    pred = a * sdd[:, None] + b * sd[:, None] ** 2 + c
    np.testing.assert_allclose(pred, tau, rtol=0, atol=1e-9)
    np.testing.assert_allclose(V * sd[:, None], qd, rtol=0, atol=1e-9)
    assert np.abs(tau).max() > 10.0  # the check is not vacuous


def test_coefficients_match_python_model(paper):
    """The compiled coefficients agree with the numpy model's inverse dynamics (an independent
    implementation): 1e-9 N m, rounding only."""
    s = np.linspace(0.0, 1.0, 7)
    a, b, c, _ = path_coefficients(ClosedLoop(paper), s)
    z, delta = _path(paper, s)
    model = DualArmSystem(paper)
    q = ClosedLoop(paper).model.joint_angles(z)
    zero = np.zeros_like(z)
    d = np.broadcast_to(delta, z.shape)
    c_py = model.inverse_dynamics(z, zero, zero, q=q)
    np.testing.assert_allclose(c, c_py, rtol=0, atol=1e-9)
    np.testing.assert_allclose(a, model.inverse_dynamics(z, zero, d, q=q) - c_py, rtol=0, atol=1e-9)
    np.testing.assert_allclose(b, model.inverse_dynamics(z, d, zero, q=q) - c_py, rtol=0, atol=1e-9)


# --------------------------------------------------------------------------- the bound on paper


@pytest.mark.medium
def test_bound_below_polynomial_optima(paper, bound):
    """No time-scaling of the same path is faster than the time-optimal one: the bound lies
    below the cubic and quintic optima, open loop (exact) and closed loop (bisection)."""
    for kind in ("cubic", "quintic"):
        for method in ("exact", "bisect"):
            res = optimize(paper, kind, method)
            assert res.feasible
            assert bound.duration < res.duration, (kind, method, res.duration)
    # measured 1.1638 s vs quintic 1.6210 s: the polynomial shape costs ~40 %
    assert 1.0 < bound.duration < 1.3


def test_recheck_respects_limits(paper, bound):
    """The fine re-check (20001 time samples + both sides of every segment boundary) stays
    within the torque limits to 0.1 % and within the velocity limits; the profile is
    time-optimal, so some torque is saturated (ratio >= 0.999)."""
    assert bound.max_torque_ratio <= 1.001
    assert bound.max_torque_ratio >= 0.999
    assert bound.max_velocity_ratio <= 1.0
    lim = DualArmSystem(paper)
    assert np.all(np.abs(bound.tau) <= 1.001 * lim.torque_max)
    assert np.all(np.abs(bound.qd) <= lim.velocity_max)
    assert len(bound.t) == 20001 and bound.grid_points == 1000
    assert np.all(np.isfinite(bound.tau)) and np.all(np.isfinite(bound.sd))


def test_recheck_independent_inverse_dynamics(paper, bound):
    """Re-evaluate every 10th sample of the reference with the numpy model: the same torques
    (1e-9 N m, two implementations of the same formulas), hence the same verdict."""
    ref = bound.reference()
    t = bound.t[::10]
    z, zd, zdd = ref.evaluate(t)
    np.testing.assert_allclose(z, bound.z[::10], rtol=0, atol=1e-12)
    q = ClosedLoop(paper).model.joint_angles(z)
    tau = DualArmSystem(paper).inverse_dynamics(z, zd, zdd, q=q)
    np.testing.assert_allclose(tau, bound.tau[::10], rtol=0, atol=1e-9)
    assert np.max(np.abs(tau) / DualArmSystem(paper).torque_max) <= 1.001


def test_reference_rest_to_rest(paper, bound):
    """reference() runs from task.start to task.goal, at rest at both ends (1e-9), in exactly
    the bound's duration, and reproduces the re-check samples."""
    ref = bound.reference()
    assert ref.t0 == 0.0
    assert ref.duration == pytest.approx(bound.duration, abs=1e-12)
    z, zd, _ = ref.evaluate(np.array([0.0, bound.duration]))
    np.testing.assert_allclose(z[0], as_array(paper.task.start), rtol=0, atol=1e-9)
    np.testing.assert_allclose(z[1], as_array(paper.task.goal), rtol=0, atol=1e-9)
    np.testing.assert_allclose(zd, 0.0, rtol=0, atol=1e-9)
    assert np.all(np.diff(ref.breaks) > 0)
    # continuity of z and ż across the pieces (C¹; z̈ jumps, as in any bang-bang profile)
    k = np.arange(1, len(ref.breaks) - 1)
    tk = ref.breaks[k]
    dt = tk - ref.breaks[k - 1]
    c = ref.coefs[k - 1]
    left = c[..., 0] + c[..., 1] * dt[:, None] + c[..., 2] * dt[:, None] ** 2
    np.testing.assert_allclose(left, ref.coefs[k, :, 0], rtol=0, atol=1e-12)
    left_d = c[..., 1] + 2 * c[..., 2] * dt[:, None]
    np.testing.assert_allclose(left_d, ref.coefs[k, :, 1], rtol=0, atol=1e-9)


def test_to_dict(bound):
    d = bound.to_dict()
    assert d["duration"] == bound.duration
    for key in ("max_torque_ratio", "max_velocity_ratio", "grid_points", "wall_time"):
        assert key in d
    json.dumps(d)


def test_grid_convergence(paper, bound):
    """500 vs 1000 grid points: measured 0.087 % (first-order convergence, the coarser grid is
    the more conservative). Tolerance 0.2 %: twice the measured value."""
    coarse = time_optimal_bound(paper, grid_points=500, check_points=2001)
    rel = abs(coarse.duration - bound.duration) / bound.duration
    assert rel < 2e-3
    assert coarse.duration >= bound.duration * (1 - 1e-6)
    assert coarse.max_torque_ratio <= 1.001


def test_speed(paper, bound):
    """Well under 1 s at 1000 grid points once toppra is imported and the kernels compiled
    (measured 0.05 s warm; the first call of a process adds about 0.8 s of toppra import)."""
    again = time_optimal_bound(paper, grid_points=1000)
    assert again.wall_time < 1.0
    assert again.duration == bound.duration  # deterministic


def test_shrink_when_recheck_exceeds(paper, bound, monkeypatch):
    """With a zero tolerance the re-check's 3e-7 excess triggers the documented fallback: the
    limits given to toppra shrink and the result then lies within the limits."""
    monkeypatch.setattr(bound_mod, "TORQUE_TOLERANCE", 0.0)
    b = time_optimal_bound(paper, grid_points=1000, check_points=2001)
    assert b.limit_scale < 1.0
    assert b.max_torque_ratio <= 1.0
    assert b.duration >= bound.duration


# --------------------------------------------------------------------------- closed loop


def test_closed_loop_check_runs(paper, bound):
    """The controller tracks the bang-bang reference; report its torque ratio (not asserted
    <= 1: measured 1.00007 on paper, 1.17 on realistic)."""
    res = closed_loop_check(paper, bound)
    assert np.isfinite(res["max_torque_ratio"]) and res["max_torque_ratio"] > 0
    assert res["max_excess_percent"] == pytest.approx(100 * (res["max_torque_ratio"] - 1))
    assert res["status"] == "ok"
    assert res["binding"] is not None
    assert np.isfinite(res["tracking_error_max"]) and res["tracking_error_max"] >= 0
    json.dumps(res)


# --------------------------------------------------------------------------- errors


def _weak(sc, torque):
    return sc.replace(arms=tuple(dataclasses.replace(a, torque_max=(torque,) * 3) for a in sc.arms))


def test_gravity_beyond_limits_raises(paper):
    with pytest.raises(InfeasibleError, match=r"static .*torque"):
        time_optimal_bound(_weak(paper, 5.0), grid_points=200)


def test_toppra_failure_is_infeasible_error(paper, monkeypatch):
    """Without the static pre-check toppra itself finds no parameterization: still an
    InfeasibleError with a clear message, never a raw toppra exception or NaN."""
    monkeypatch.setattr(bound_mod, "static_check", lambda *args: None)
    with pytest.raises(InfeasibleError, match="toppra"):
        time_optimal_bound(_weak(paper, 5.0), grid_points=200)


def test_not_rest_to_rest_raises(paper):
    sc = paper.replace(task=dataclasses.replace(paper.task, start_velocity=(0.1, 0.0, 0.0)))
    with pytest.raises(DualArmError, match="rest-to-rest"):
        time_optimal_bound(sc)


def test_joint_limit_on_path_raises(paper):
    """θ_11 runs from 2.34 to 1.46 rad along the path: a lower limit of 1.6 rad is crossed
    inside the path (the start stays valid)."""
    arm1 = dataclasses.replace(paper.arms[0], joint_min=(1.6, -1.5, -1.5))
    sc = paper.replace(arms=(arm1, paper.arms[1]))
    with pytest.raises(UnreachableError, match="joint limit"):
        time_optimal_bound(sc, grid_points=200)
