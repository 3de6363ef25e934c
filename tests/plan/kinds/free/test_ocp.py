"""Tests of the free-path minimum-time planner (CasADi + IPOPT), dualarm.plan.kinds.free.ocp.

Numbers measured on ``paper`` (2-core machine) that the tolerances below are drawn from:
straight-path bound 1.1638 s; free path 0.9932 s at N = 100 (0.853 x the bound, one back-off
of the limits by the 0.16 % overshoot between the constraint points), 0.9862 s at N = 200;
N = 40 (used here, to stay fast) gives about 1.00 s. Fine re-check after the back-off: max
|τ|/τmax = 1.0000, |q̇|/v_max = 0.56; joints >= 0.56 rad from their limits, |sin q_i2| >= 0.51.
The symbolic torque map agrees with the compiled one to ~1e-13 N m.
"""

from __future__ import annotations

import dataclasses
import json

import casadi as ca
import numpy as np
import pytest

from dualarm import DualArmError, DualArmSystem, InfeasibleError, load_scenario
from dualarm.plan.kinds.free.ocp import SLACK, FreePathInfo, free_path_trajectory
from dualarm.plan.kinds.free.ocp_model import local_functions, point_function
from dualarm.plan.kinds.free.ocp_problem import FreePathProblem
from dualarm.plan.path.toppra_bound import TORQUE_TOLERANCE, time_optimal_bound
from dualarm.scenario import as_array
from dualarm.sim import ClosedLoop

N_TEST = 40
CHECK = 20001


@pytest.fixture(scope="module")
def loop(paper) -> ClosedLoop:
    return ClosedLoop(paper)


@pytest.fixture(scope="module")
def bound(paper, loop):
    return time_optimal_bound(paper, closed_loop=loop)


@pytest.fixture(scope="module")
def problem(loop, bound) -> FreePathProblem:
    return FreePathProblem(loop, N_TEST, bound=bound)


@pytest.fixture(scope="module")
def planned(loop, problem):
    return free_path_trajectory(loop, intervals=N_TEST, problem=problem, check_points=CHECK)


def _numpy_check(sc, traj, points: int = CHECK) -> dict[str, np.ndarray]:
    """The reference resampled uniformly and evaluated with the numpy model (independent of
    the CasADi model and of the compiled kernel)."""
    model = DualArmSystem(sc)
    t = np.linspace(0.0, traj.duration, points)
    z, zd, zdd = traj.evaluate(t)
    q = model.joint_angles(z)  # unwrapped by continuity from the start configuration
    A, _ = model.velocity_maps(z, zd, q)
    qd = (A @ zd[..., None])[..., 0]
    tau = model.inverse_dynamics(z, zd, zdd, q=q)
    return {"t": t, "z": z, "q": q, "qd": qd, "tau": tau, "limits": model.limits}


def _assert_inside_limits(check: dict[str, np.ndarray], sin_margin: float, tmax=None) -> None:
    """Every limit of eq. 19 plus reach, to 1e-3 relative (the planner's re-check tolerance)."""
    lim = check["limits"]
    tmax = lim.tau_max if tmax is None else tmax
    tol = TORQUE_TOLERANCE
    assert np.max(np.abs(check["tau"]) / tmax) <= 1.0 + tol
    assert np.max(np.abs(check["qd"]) / lim.qd_max) <= 1.0 + tol
    span = lim.q_max - lim.q_min
    assert np.all(check["q"] >= lim.q_min - tol * span)
    assert np.all(check["q"] <= lim.q_max + tol * span)
    assert np.min(np.abs(np.sin(check["q"][:, [1, 4]]))) >= sin_margin * (1.0 - tol)


# --------------------------------------------------------------------------- the model


def test_symbolic_torque_map_matches_compiled(paper, loop):
    """The CasADi torque map (IK, A, B, H, C, G, E⁺ written symbolically) equals the compiled
    inverse dynamics of ClosedLoop at random states near the path: the same formulas in a
    different order, so only rounding differs (~1e-13 N m on torques of ~40 N m; 1e-10)."""
    rng = np.random.default_rng(0)
    n = 40
    z0, zf = as_array(paper.task.start), as_array(paper.task.goal)
    z = z0 + rng.uniform(0, 1, n)[:, None] * (zf - z0) + rng.normal(0, 0.03, (n, 3))
    zd, zdd = rng.normal(0, 1, (n, 3)), rng.normal(0, 5, (n, 3))
    point = point_function(loop.model, 0.1)
    for k in range(n):
        q, qd, tau = loop.inverse_dynamics(z[k : k + 1], zd[k : k + 1], zdd[k : k + 1])
        out = [np.asarray(v).ravel() for v in point(z[k], zd[k], zdd[k], loop.q_ref)]
        np.testing.assert_allclose(out[0], tau[0], rtol=0, atol=1e-10)
        np.testing.assert_allclose(out[1], qd[0], rtol=0, atol=1e-10)
        np.testing.assert_allclose(out[2], q[0], rtol=0, atol=1e-10)
        assert np.abs(tau).max() > 5.0  # not vacuous
    # cos q_i2 of the last state against the numpy arm model's inverse kinematics
    ee = loop.model.end_effector_poses(z[-1])
    c2 = [loop.model.arms[i].inverse_kinematics(ee[i], loop.model.elbows[i])[1] for i in range(2)]
    np.testing.assert_allclose(np.asarray(out[3]).ravel(), c2, rtol=0, atol=1e-12)


def test_hand_chained_derivatives_match_casadi(problem):
    """The per-point Jacobian and Hessian, chained by hand from the state s = (z, z'/T,
    z''/T²), equal CasADi's own differentiation in the local variables (rounding: 1e-9
    relative to the largest entry)."""
    f_row, f_jac, f_hess = local_functions(problem.closed_loop.model, 0.1, N_TEST)
    w = ca.SX.sym("w", 13)
    sg, qr, tm, lam = ca.SX.sym("s"), ca.SX.sym("q", 6), ca.SX.sym("t", 6), ca.SX.sym("l", 20)
    row = f_row(w, sg, qr, tm)
    jac_ad = ca.Function("j", [w, sg, qr, tm], [ca.jacobian(row, w)])
    hess_ad = ca.Function("h", [w, sg, qr, tm, lam], [ca.triu(ca.hessian(ca.dot(lam, row), w)[0])])
    rng = np.random.default_rng(1)
    loop = problem.closed_loop
    for sigma in (0.0, 0.5, 0.3):
        wv = np.concatenate([[1.1], problem.z0, rng.normal(0, 1, 3), rng.normal(0, 3, 6)])
        args = [wv, sigma, loop.q_ref, loop.model.limits.tau_max]
        lv = rng.normal(0, 1, 20)
        J, Ja = np.array(f_jac(*args)), np.array(jac_ad(*args))
        H, Ha = np.array(f_hess(*args, lv)), np.array(hess_ad(*args, lv))
        np.testing.assert_allclose(J, Ja, rtol=0, atol=1e-9 * np.abs(Ja).max())
        np.testing.assert_allclose(H, Ha, rtol=0, atol=1e-9 * np.abs(Ha).max())


# --------------------------------------------------------------------------- the plan on paper


@pytest.mark.medium
def test_brute_force_fine_grid(paper, planned):
    """Resampled on 20001 uniform times and evaluated with the numpy model, the answer stays
    inside every limit to 1e-3 relative (torque, velocity, joint angles, reach), and it is
    time-optimal: some torque saturates (>= 0.995)."""
    traj, info = planned
    check = _numpy_check(paper, traj)
    _assert_inside_limits(check, 0.1)
    assert np.max(np.abs(check["tau"]) / check["limits"].tau_max) >= 0.995
    # the planner's own (compiled) re-check says the same
    ratio = np.max(np.abs(check["tau"]) / check["limits"].tau_max)
    assert info.max_torque_ratio == pytest.approx(ratio, abs=1e-9)
    assert info.check_points == CHECK and info.within_limits


@pytest.mark.medium
def test_never_slower_than_straight_bound(planned, bound):
    """The straight path with toppra's time law is one candidate of the free-path problem, so
    the free path is never slower (tolerance 1 %: the piecewise-cubic discretisation at
    N = 40 costs about 0.7 % against N = 200). Measured: ~0.86 x; the path sags."""
    traj, info = planned
    assert info.bound_duration == pytest.approx(bound.duration)
    assert traj.duration <= 1.01 * bound.duration
    assert info.ratio_to_bound < 0.9
    mid = traj(np.array([0.5 * traj.duration]))[0]
    z0, zf = as_array(bound.z0), as_array(bound.z0 + bound.delta)
    straight_y = z0[1] + (mid[0] - z0[0]) / (zf[0] - z0[0]) * (zf[1] - z0[1])
    assert mid[1] < straight_y  # below the straight line, as in the scoping notes


def test_rest_to_rest_and_continuity(paper, planned):
    """z runs from start to goal at rest (1e-9); z, ż and z̈ are continuous at every break
    (piecewise cubic with a constant jerk per interval: 1e-9)."""
    traj, info = planned
    z, zd, _ = traj.evaluate(np.array([0.0, traj.duration]))
    np.testing.assert_allclose(
        z, [as_array(paper.task.start), as_array(paper.task.goal)], rtol=0, atol=1e-9
    )
    np.testing.assert_allclose(zd, 0.0, atol=1e-9)
    np.testing.assert_allclose(traj.coefs[0, :, 2], 0.0, atol=1e-9)  # z̈(0) = 0
    assert traj.coefs.shape == (N_TEST, 3, 4) and traj.breaks[0] == 0.0
    dt = np.diff(traj.breaks)[:-1, None]
    c = traj.coefs[:-1]
    val = c[..., 0] + c[..., 1] * dt + c[..., 2] * dt**2 + c[..., 3] * dt**3
    d1 = c[..., 1] + 2 * c[..., 2] * dt + 3 * c[..., 3] * dt**2
    d2 = 2 * c[..., 2] + 6 * c[..., 3] * dt
    np.testing.assert_allclose(val, traj.coefs[1:, :, 0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(d1, traj.coefs[1:, :, 1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(d2, 2 * traj.coefs[1:, :, 2], rtol=0, atol=1e-8)
    assert traj.duration == pytest.approx(info.duration)


def test_smoothing_removes_chattering(planned):
    """The second solve keeps the duration ((1 + SLACK) T*) and lowers the jerk energy
    Σ |z''_{k+1} - z''_k|² below the time-optimal answer's (measured 0.67 x at N = 40,
    0.49 x at N = 100; the jerk peaks of the saturation switches are the part removed)."""
    _, info = planned
    first, second = info.time_solution, info.solution
    assert info.smoothed
    assert second.duration == pytest.approx((1 + SLACK) * first.duration, rel=1e-12)

    def energy(s):
        return float(np.sum(np.diff(s.z2, axis=0) ** 2))

    assert energy(second) < 0.8 * energy(first)


def test_closed_loop_runs_the_reference(loop, planned):
    """The compiled closed loop accepts the piecewise cubic (one piece per interval) and
    tracks it to the end (the margins are the other planner layer's business)."""
    traj, _ = planned
    bm, _ = loop.run([traj], record=False)
    assert int(bm.status[0]) == 0


@pytest.mark.medium
def test_reduced_limits_warm_start(paper, loop, problem, planned):
    """A re-solve with 5 % smaller torque limits (no rebuild, warm-started from the previous
    answer; the sizes taken from the problem) is slower, respects the reduced limits on the
    numpy re-check, and needs fewer IPOPT iterations than the cold solve."""
    _, info = planned
    tmax = 0.95 * loop.model.limits.tau_max
    traj2, info2 = free_path_trajectory(loop, tmax, problem=problem, warm_start=info)
    assert traj2.duration > info.duration
    np.testing.assert_array_equal(info2.torque_max, tmax)
    _assert_inside_limits(_numpy_check(paper, traj2), 0.1, tmax=tmax)
    assert info2.build_time == 0.0
    assert info2.total_iterations < info.total_iterations


def test_info_to_dict_is_json(planned):
    _, info = planned
    d = info.to_dict()
    text = json.dumps(d, allow_nan=False)
    assert "solution" not in d and "time_solution" not in d
    for key in (
        "duration",
        "intervals",
        "status",
        "iterations",
        "solve_wall_time",
        "max_torque_ratio",
        "max_velocity_ratio",
        "bound_duration",
        "ratio_to_bound",
    ):
        assert key in d, key
    assert isinstance(info, FreePathInfo) and d["status"] == "Solve_Succeeded"
    assert d["intervals"] == N_TEST and json.loads(text)["duration"] == info.duration


def test_figure_written(tmp_path, loop, bound, planned):
    """The x-y figure of the free path against the straight one is written whole (PNG
    signature, no temporary file left); fewer than two poses is refused."""
    from dualarm.report.free_path_figure import free_path_figure

    traj, _ = planned
    out = free_path_figure(loop.model, traj, bound.reference(), tmp_path / "free.png", poses=3)
    assert (tmp_path / "free.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out == str(tmp_path / "free.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["free.png"]
    with pytest.raises(ValueError, match="poses"):
        free_path_figure(loop.model, traj, bound.reference(), tmp_path / "x.png", poses=1)


# --------------------------------------------------------------------------- another robot


@pytest.mark.medium
def test_second_robot_long_forearm():
    """On examples/long_forearm.toml (longer forearms, lighter links, 25 N m motors): inside
    every limit on the numpy fine re-check and faster than its own straight-path bound."""
    sc = load_scenario("examples/long_forearm.toml")
    lp = ClosedLoop(sc)
    traj, info = free_path_trajectory(lp, intervals=N_TEST)
    _assert_inside_limits(_numpy_check(sc, traj), 0.1)
    assert traj.duration <= 1.01 * info.bound_duration
    assert info.ratio_to_bound < 0.97  # measured ~0.90 at N = 100


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "tmax",
    [
        np.ones(5),
        np.ones((2, 3)),
        [30.0] * 5 + [0.0],
        [30.0] * 5 + [-1.0],
        [30.0] * 5 + [np.nan],
        "thirty",
    ],
)
def test_bad_torque_max(loop, problem, tmax):
    with pytest.raises(DualArmError, match="torque_max"):
        free_path_trajectory(loop, tmax, intervals=N_TEST, problem=problem)


def test_problem_mismatch(paper, loop, problem):
    with pytest.raises(DualArmError, match="another ClosedLoop"):
        free_path_trajectory(ClosedLoop(paper), intervals=N_TEST, problem=problem)
    with pytest.raises(DualArmError, match="intervals"):
        free_path_trajectory(loop, intervals=N_TEST + 1, problem=problem)


def test_bad_problem_arguments(paper, loop, bound):
    with pytest.raises(DualArmError):
        FreePathProblem(loop, 2, bound=bound)
    with pytest.raises(DualArmError):
        FreePathProblem(loop, N_TEST, sin_margin=1.5, bound=bound)
    moving = paper.replace(task=dataclasses.replace(paper.task, start_velocity=(0.1, 0.0, 0.0)))
    with pytest.raises(DualArmError, match="rest-to-rest"):
        FreePathProblem(ClosedLoop(moving), N_TEST, bound=bound)


def test_gravity_alone_infeasible(loop, problem):
    """Limits below the static torque at the start: InfeasibleError before any solve."""
    with pytest.raises(InfeasibleError, match="holding the object"):
        free_path_trajectory(loop, np.full(6, 5.0), intervals=N_TEST, problem=problem)
