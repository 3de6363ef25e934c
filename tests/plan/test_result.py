"""PlanResult is plain data: it carries the scenario its answer was planned with (no live
closed loop), rebuilds the loop through the scenario-keyed cache for :meth:`PlanResult.plan`,
and serialises whole with :func:`dualarm.report.export.jsonable`."""

from __future__ import annotations

import dataclasses
import json
import pickle

import numpy as np
import pytest

import dualarm
from dualarm.report.export import jsonable
from dualarm.sim import ClosedLoop, robot_plan


def test_result_is_plain_data_and_plans_as_its_loop(paper):
    res = dualarm.optimize(paper, "quintic", "exact")
    names = {f.name for f in dataclasses.fields(res)}
    assert "closed_loop" not in names
    assert res.loop_scenario == paper
    for v in vars(res).values():
        assert not isinstance(v, ClosedLoop)
    # the plan from the cached loop is the plan of a loop built afresh, to the bit
    ours, fresh = res.plan(250.0), robot_plan(ClosedLoop(paper), res.reference, 250.0)
    for name in ("t", "z", "zd", "zdd", "q", "qd", "qdd", "tau"):
        assert np.array_equal(getattr(ours, name), getattr(fresh, name)), name
    # a copy made of its data plans the same
    copy = pickle.loads(pickle.dumps(res))
    assert np.array_equal(copy.plan(250.0).tau, ours.tau)


def test_result_serialises_whole(paper):
    res = dualarm.optimize(paper, "quintic", "exact")
    text = json.dumps(jsonable(res), allow_nan=False)
    back = json.loads(text)
    assert back["duration"] == res.duration
    assert back["loop_scenario"]["name"] == paper.name
    assert set(res.to_dict()) <= set(back) | {"coefficients"}
    # to_dict stays the JSON of ``optimize --json``
    assert json.loads(json.dumps(res.to_dict()))["coefficients"] == res.coefficients


def test_result_without_a_scenario_says_so(paper):
    res = dataclasses.replace(dualarm.optimize(paper, "quintic", "exact"), loop_scenario=None)
    with pytest.raises(dualarm.DualArmError, match="carries no model"):
        res.plan()
