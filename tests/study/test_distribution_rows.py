"""The load-distribution rows of ``reproduce`` (DESIGN §13): both distributions planned and
verified side by side, the figures drawn from them.

References: the min_norm answers of ``optimize`` itself (the rows must reuse or reproduce
them exactly), the rigid-chain fact that the internal wrench moves nothing (the two runs of
one reference have the same object motion), and the closed loop's verdicts.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from matplotlib.image import imread

import dualarm
from dualarm.scenario import GraspParams, load_scenario
from dualarm.study import run_distribution_case, write_study
from dualarm.study.distribution_rows import distribution_rows, with_distribution


@pytest.fixture(scope="module")
def other_robot(long_arms):
    """Longer, lighter arms with their own torque limits and goal (not the defaults)."""
    return long_arms


@pytest.fixture(scope="module")
def case(other_robot):
    return run_distribution_case(other_robot, ("quintic",))


@pytest.mark.medium
def test_both_distributions_are_planned_and_verified(case, other_robot):
    mn, op = case.results["min_norm"]["quintic"], case.results["optimal"]["quintic"]
    assert mn.load_distribution == "min_norm" and op.load_distribution == "optimal"
    assert mn.feasible and op.feasible
    # the min_norm answer is optimize's own (same closed loop, same bisection)
    ref = dualarm.optimize(with_distribution(other_robot, "min_norm"), "quintic", "bisect")
    assert mn.duration == ref.duration
    # a free internal wrench can only help (min_norm is λ = 0, a candidate of the optimum)
    assert op.duration <= mn.duration + 1e-6
    assert case.bounds["optimal"] <= case.bounds["min_norm"] + 1e-6
    row = distribution_rows([case])[0]
    change = float(row["change"].rstrip(" %"))
    assert change == pytest.approx(100 * (op.duration / mn.duration - 1), abs=0.06)


@pytest.mark.medium
def test_one_reference_two_distributions_same_motion(case):
    # the figure's two runs execute the optimal plan's reference: the ideal plant moves the
    # object identically (to rounding), only the torques differ, and only min_norm breaks them
    a, b = case.rollouts["min_norm"], case.rollouts["optimal"]
    np.testing.assert_allclose(a.z, b.z, atol=1e-9)  # 1e-9 m: rounding of the two τ paths
    assert not np.allclose(a.tau, b.tau)
    peak = {d: float(np.max(np.abs(r.tau) / r.limits["torque_max"])) for d, r in
            case.rollouts.items()}  # fmt: skip
    assert peak["optimal"] <= 1.0 + 1e-9 < peak["min_norm"]


@pytest.mark.medium
def test_written_tables_json_and_figures(case, tmp_path):
    files = write_study([], tmp_path, {"seed": 0}, distribution=[case])
    names = {p.name for p in files}
    assert {"long-arms_distribution_torques.png", "long-arms_optimal_contact_forces.png"} <= names
    for n in ("long-arms_distribution_torques.png", "long-arms_optimal_contact_forces.png"):
        img = imread(tmp_path / n)
        assert img.shape[0] > 400 and img[..., :3].std() > 0.05  # drawn, not blank
    doc = json.loads((tmp_path / "summary.json").read_text())
    d = doc["load_distribution"][0]["distributions"]
    assert (
        d["optimal"]["kinds"]["quintic"]["duration"] == case.results["optimal"]["quintic"].duration
    )
    assert d["min_norm"]["straight_path_bound"] == case.bounds["min_norm"]
    assert "Load distribution" in (tmp_path / "summary.md").read_text()


@pytest.mark.medium
def test_contact_figure_draws_the_grasp_limits(tmp_path):
    from dualarm.report.figures import _FIGURES, _limits, rollout_figures
    from dualarm.trajectory import task_trajectory

    grasp = GraspParams(normal_force=(0.0, 60.0), friction=0.8, moment_max=5.0)
    sc = with_distribution(load_scenario("paper"), "optimal").replace(grasp=grasp)
    r = dualarm.simulate(sc, task_trajectory(sc, "quintic", 2.5))
    assert r.grasp is not None
    fig = _FIGURES["contact_forces"](r, _limits(r, None), None, "t")
    labels = [ln.get_label() for ax in fig.axes for ln in ax.get_lines()]
    assert any("f_{max}" in s for s in labels) and any("μ" in s for s in labels)
    assert any("m_{max}" in s for s in labels)
    paths = rollout_figures(r, tmp_path, names=["contact_forces"])
    assert [p.rsplit("/", 1)[-1] for p in paths] == ["contact_forces.png"]
    with pytest.raises(ValueError, match="unknown figure"):
        rollout_figures(r, tmp_path, names=["no_such"])
