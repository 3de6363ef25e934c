"""Sweeps of every kind (issue 19, item 12): topp, spline and free are planned with their own
method on the closed loop; the plan's method and loop apply to cubic and quintic."""

from __future__ import annotations

import pytest

from dualarm.errors import ScenarioError
from dualarm.study.sweep.cases import resolve_cases, run_case
from dualarm.study.sweep.spec import parse_sweep_spec


def _spec(kinds):
    return parse_sweep_spec(
        {
            "plan": {"trajectories": kinds, "method": "exact"},
            "axes": [{"key": "object.mass", "values": [2.5]}],
        }
    )


@pytest.mark.medium
def test_a_topp_sweep_row_uses_the_kinds_own_method():
    spec = _spec(["quintic", "topp"])
    assert spec.plan.method_for("topp") == "lp" and spec.plan.loop_for("topp") == "closed"
    assert spec.plan.method_for("quintic") == "exact"
    rows = run_case(resolve_cases(spec)[0], spec.plan)
    by = {r.trajectory: r for r in rows}
    assert by["quintic"].status == by["topp"].status == "ok"
    assert (by["topp"].method, by["topp"].loop) == ("lp", "closed")
    assert by["topp"].duration < by["quintic"].duration


def test_an_unknown_kind_names_every_kind():
    with pytest.raises(ScenarioError, match="cubic, quintic, topp, spline, free"):
        _spec(["bang-bang"])
