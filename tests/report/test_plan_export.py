"""Exported plans (``--export FILE.csv [--rate HZ]``, ``PlanResult.plan(rate)``): the columns of
the contract, from t = 0 to T_f, and rows that agree with independent references (the numpy
model's inverse dynamics and kinematics, finite differences)."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.report.plan_export import plan_columns
from dualarm.sim import ClosedLoop, robot_plan
from dualarm.trajectory import from_samples, task_trajectory

runner = CliRunner()

DESIGN_COLUMNS = (
    "t,x,y,theta,dx,dy,dtheta,ddx,ddy,ddtheta,"
    "q_1_1,q_1_2,q_1_3,q_2_1,q_2_2,q_2_3,dq_1_1,dq_1_2,dq_1_3,dq_2_1,dq_2_2,dq_2_3,"
    "ddq_1_1,ddq_1_2,ddq_1_3,ddq_2_1,ddq_2_2,ddq_2_3,tau_1_1,tau_1_2,tau_1_3,tau_2_1,tau_2_2,"
    "tau_2_3"
)


def read(path):
    lines = path.read_text().splitlines()
    return lines[0], np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def test_optimize_export_is_the_contract(tmp_path, paper, paper_system):
    f = tmp_path / "plan.csv"
    r = runner.invoke(app, ["optimize", "-m", "exact", "--export", str(f), "--rate", "250"])
    assert r.exit_code == 0, r.output
    header, rows = read(f)
    assert header == DESIGN_COLUMNS == ",".join(plan_columns())
    res = dualarm.optimize(paper, "quintic", "exact")
    T = res.duration
    assert rows[0, 0] == 0.0 and rows[-1, 0] == pytest.approx(T, abs=1e-11)
    assert len(rows) == int(np.floor(T * 250)) + 2  # every 4 ms, and T_f itself last
    np.testing.assert_allclose(np.diff(rows[:-1, 0]), 1 / 250, atol=1e-11)
    # the same rows as the API
    plan = res.plan(250.0)
    np.testing.assert_allclose(
        rows,
        np.column_stack([plan.t, plan.z, plan.zd, plan.zdd, plan.q, plan.qd, plan.qdd, plan.tau]),
        rtol=1e-11,
        atol=1e-11,
    )  # 12 significant digits in the file
    # independent reference: the numpy model (not the compiled kernel), 1e-9 N m, 1e-12 rad
    k = np.arange(0, len(rows), 37)
    z, zd, zdd = rows[k, 1:4], rows[k, 4:7], rows[k, 7:10]
    np.testing.assert_allclose(paper_system.inverse_dynamics(z, zd, zdd), rows[k, 28:34], atol=1e-9)
    q = paper_system.joint_angles(z)
    np.testing.assert_allclose(np.cos(q), np.cos(rows[k, 10:16]), atol=1e-10)
    A, _ = paper_system.velocity_maps(z, zd)
    np.testing.assert_allclose((A @ zd[:, :, None])[:, :, 0], rows[k, 16:22], atol=1e-10)
    # the binding torque of the optimum is on the plan (sampled every 4 ms near its peak,
    # where it is quadratic in t: measured 2.1e-4 N m below the limit)
    assert np.abs(rows[:, 28:34]).max() == pytest.approx(30.0, abs=1e-3)


def test_joint_accelerations_are_the_derivative_of_the_velocities(paper):
    # central differences of q̇ on a 10 kHz plan against q̈ = A z̈ + B ż: O(h²) ~ 1e-6 rad/s²
    loop = ClosedLoop(paper)
    plan = robot_plan(loop, task_trajectory(paper, "quintic", 1.8), rate=10000.0)
    h = 1e-4
    fd = (plan.qd[2:] - plan.qd[:-2]) / (2 * h)
    np.testing.assert_allclose(fd, plan.qdd[1:-1], atol=1e-5)
    # and q̇ the derivative of q (unwrapped: no 2π jumps)
    np.testing.assert_allclose((plan.q[2:] - plan.q[:-2]) / (2 * h), plan.qd[1:-1], atol=1e-6)


def test_simulate_export_at_the_default_rate(tmp_path):
    f = tmp_path / "sim_plan.csv"
    r = runner.invoke(app, ["simulate", "-t", "cubic", "-T", "2.5", "--export", str(f)])
    assert r.exit_code == 0, r.output
    _, rows = read(f)
    assert len(rows) == 2501 and rows[-1, 0] == 2.5  # 1/dt = 1 kHz
    # the cubic's acceleration jumps at both ends; the velocities start and end at rest
    np.testing.assert_allclose(rows[[0, -1], 4:7], 0.0, atol=1e-12)  # rounding of the cubic at T
    np.testing.assert_allclose(rows[[0, -1], 16:22], 0.0, atol=1e-12)


def test_export_works_from_any_trajectory(paper):
    # a piecewise (spline) reference, not polynomial coefficients
    t = np.linspace(0.0, 2.0, 9)
    s = (3 * (t / 2) ** 2 - 2 * (t / 2) ** 3)[:, None]
    z = np.asarray(paper.task.start) + s * (np.asarray(paper.task.goal) - paper.task.start)
    tr = from_samples(t, z)
    plan = robot_plan(ClosedLoop(paper), tr, rate=100.0)
    assert len(plan) == 201 and plan.t[-1] == 2.0
    np.testing.assert_allclose(plan.z[::25], z, atol=1e-12)


@pytest.mark.parametrize("rate", ["0", "-5", "nan"])
def test_bad_rate(tmp_path, rate):
    r = runner.invoke(
        app, ["optimize", "-m", "exact", "--export", str(tmp_path / "p.csv"), "--rate", rate]
    )
    assert r.exit_code == 2 and "--rate" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "p.csv").exists()


def test_a_plan_too_large_is_refused(paper):
    with pytest.raises(dualarm.SimulationError, match="lower the rate"):
        robot_plan(ClosedLoop(paper), task_trajectory(paper, "quintic", 2.0), rate=1e9)
