"""Planning with the load distribution free (DESIGN §13), end to end through ``optimize``, the
bound and the CLI: the answers are verified on the closed loop like every other answer.

References: the independent TOPP-RA with the internal wrench as LP variables (0.7157 s on
``paper``, docs in NOTES), the bisection on the closed loop against the exact open-loop
optimum (the ideal plant: they must agree), and the min_norm answers, which must not change.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.plan.path.path_rows import GraspLimits
from dualarm.plan.path.toppra_bound import time_optimal_bound
from dualarm.scenario import GraspParams, dumps_scenario, load_scenario
from dualarm.trajectory.timelaw import time_scaled

GRASP = GraspParams(normal_force=(0.0, 60.0), friction=0.8, moment_max=5.0)
GRASP_LIMITS = GraspLimits((0.0, 60.0), 0.8, 5.0)


def _optimal(sc, grasp=None):
    c = dataclasses.replace(sc.controller, load_distribution="optimal")
    return sc.replace(controller=c, grasp=grasp)


@pytest.fixture(scope="module")
def paper_optimal():
    return _optimal(load_scenario("paper"))


@pytest.fixture(scope="module")
def bound(paper_optimal):
    return time_optimal_bound(paper_optimal)


@pytest.mark.medium
def test_bound_with_the_distribution_free(bound):
    # 0.5 %: the goal against the independent 0.7157 s (400-point TOPP-RA, HiGHS); ours
    # is re-checked on 20001 samples and shrunk where collocation overshoots between points
    assert bound.duration == pytest.approx(0.7157, rel=5e-3)
    assert bound.max_torque_ratio <= 1.0 + 1e-3
    assert bound.to_dict()["load_distribution"] == "optimal"


@pytest.mark.slow
def test_exact_and_bisect_agree_on_the_ideal_plant(paper_optimal):
    ex = dualarm.optimize(paper_optimal, "quintic", "exact")
    bi = dualarm.optimize(paper_optimal, "quintic", "bisect")
    assert ex.load_distribution == bi.load_distribution == "optimal"
    assert ex.to_dict()["load_distribution"] == "optimal"
    # the ideal plant: the controller's torque is the inverse dynamics, so closed = open; the
    # exact optimum is the per-point LP optimum, the bisection stops at 1e-6 s
    assert bi.duration == pytest.approx(ex.duration, abs=2e-6)
    mn = dualarm.optimize("paper", "quintic", "exact")
    assert mn.load_distribution == "min_norm"
    assert ex.duration < 0.65 * mn.duration  # 1.0076 s against 1.6210 s


@pytest.mark.medium
def test_topp_with_the_distribution_free_is_verified(paper_optimal, bound):
    res = dualarm.optimize(paper_optimal, "topp")
    assert res.feasible and res.load_distribution == "optimal"
    assert res.duration <= 1.02 * bound.duration  # the goal (measured 1.016)
    # verified: feasible on the closed loop, a 1 % faster stretch of it is not
    loop = dualarm.sim.ClosedLoop(paper_optimal)
    fast = time_scaled(res.reference, 0.99 * res.duration)
    assert dualarm.simulate(paper_optimal, res.reference, closed_loop=loop).feasible
    assert not dualarm.simulate(paper_optimal, fast, closed_loop=loop).feasible


def test_min_norm_cannot_hold_the_object_and_says_so(tmp_path):
    sc = load_scenario("paper").replace(grasp=GRASP)
    f = tmp_path / "grasp.toml"
    f.write_text(dumps_scenario(sc))
    out = CliRunner().invoke(app, ["bound", "-s", str(f)])
    assert out.exit_code == 1
    assert "grasp friction of arm" in out.output and "minimum-norm" in out.output
    out = CliRunner().invoke(app, ["simulate", "-s", str(f), "-t", "quintic", "-T", "3"])
    assert out.exit_code == 1 and "grasp tangential force of arm 2" in out.output


@pytest.mark.medium
def test_cli_optimize_json_names_the_distribution(tmp_path):
    sc = _optimal(load_scenario("paper"))
    f = tmp_path / "opt.toml"
    f.write_text(dumps_scenario(sc))
    j = tmp_path / "r.json"
    e = tmp_path / "plan.csv"
    out = CliRunner().invoke(
        app,
        ["optimize", "-s", str(f), "-t", "quintic", "-m", "exact", "--json", str(j),
         "--export", str(e)],
    )  # fmt: skip
    assert out.exit_code == 0, out.output
    d = json.loads(j.read_text())
    assert d["load_distribution"] == "optimal" and 1.0 < d["duration"] < 1.02
    header = e.read_text().splitlines()[0].split(",")
    assert header[-6:] == [f"fint_{a}_{c}" for a in (1, 2) for c in ("fx", "fy", "m")]
    rows = np.loadtxt(e, delimiter=",", skiprows=1)
    tau = rows[:, header.index("tau_1_1") : header.index("tau_1_1") + 6]
    assert np.abs(tau).max() <= 30.0 + 1e-6  # the distributed feed-forward is inside the limit


def test_phase_lp_keeps_the_grasp_rows_at_every_grid_point():
    # the smooth profile with λ holds every contact inside the grasp limits less the
    # controller's back-off, at every one of its 201 grid points: the contact wrench is
    # rebuilt independently from the path samples (F = F_a s̈ + F_b ṡ² + F_c + K λ)
    from dualarm.control.distribution import GRASP_BACKOFF
    from dualarm.plan.kinds.topp.phase_lp import PathLP
    from dualarm.plan.path.path_samples import sample_path

    sc = _optimal(load_scenario("paper"), GRASP)
    loop = dualarm.sim.ClosedLoop(sc)
    lp = PathLP(loop, grid=201, intervals=20, distribution="optimal", grasp=GRASP_LIMITS)
    tmax = loop.model.limits.tau_max
    prof = lp.solve(tmax, -tmax)
    p = sample_path(loop.model, prof.s)
    w = (
        p.contact_a * prof.sdd[:, None, None]
        + p.contact_b * (prof.sd**2)[:, None, None]
        + p.contact_c
        + (p.contact_lam @ prof.internal[:, None, :, None])[..., 0]
    )
    d = GRASP_BACKOFF * loop.model.body.mass * loop.model.body.gravity
    f, t, m = w[..., 0], w[..., 1], w[..., 2]
    tol = 1e-6  # HiGHS's feasibility tolerance on rows of order 10 N
    assert np.all(f >= d - tol) and np.all(f <= 60.0 - d + tol)
    assert np.all(np.abs(t) <= 0.8 * f - d + tol)
    assert np.all(np.abs(m) <= 5.0 * (1 - GRASP_BACKOFF) + tol)
    # the grasp rows cost time: the same LP without them is faster
    free = PathLP(loop, grid=201, intervals=20, distribution="optimal").solve(tmax, -tmax)
    assert free.duration < prof.duration


@pytest.mark.slow
def test_topp_with_grasp_limits_lands_near_the_grasp_bound():
    # measured 1.2882 s against the grasp bound 1.2504 s (1.030x; 1.18x without the grasp
    # rows in the phase LP); verified on the closed loop, the grasp rows' margins included
    sc = _optimal(load_scenario("paper"), GRASP)
    res = dualarm.optimize(sc, "topp")
    assert res.feasible and res.margins["grasp"] >= 0
    assert res.details["ratio_to_bound"] <= 1.05
