"""``optimize --objective time+jerk --weight w`` (plan/tradeoff/weighted.py): a feasible point
of the time-jerk front, small budgets."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from dualarm.cli import app
from dualarm.plan.tradeoff.weighted import weighted_time_jerk


@pytest.mark.medium
def test_weighted_sum_is_a_feasible_slower_smoother_point(paper):
    r = weighted_time_jerk(paper, 1e-3, budget=40, plan_budget=150)
    d = r.details
    assert r.feasible and min(r.margins.values()) >= 0.0
    assert d["t_star"] <= r.duration <= 2.0 * d["t_star"]
    assert r.measures is not None and r.measures.jerk == pytest.approx(d["jerk"])
    assert d["cost"] == pytest.approx(r.duration + 1e-3 * d["jerk"])
    assert "measures" in r.to_dict() and d["front_point"]["duration"] == r.duration


@pytest.mark.parametrize(
    "args",
    [
        ["--objective", "time+jerk"],
        ["--objective", "time+jerk", "--weight", "1e-4"],  # quintic is the default kind
        ["--objective", "speed"],
        ["--weight", "1"],
        ["-t", "spline", "--objective", "time+jerk", "--weight", "-1"],
    ],
)
def test_bad_objective_input_is_exit_2(args):
    res = CliRunner().invoke(app, ["optimize", *args])
    assert res.exit_code == 2, res.output
