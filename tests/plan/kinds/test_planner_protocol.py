"""Every planner has the one signature of dualarm.plan.kinds.planner.Planner (a misspelt keyword
is a TypeError), its options are a frozen dataclass built by kind_options (an unknown name or a
wrong type is one line of bad input), and the names of kinds, methods and loops are string
enums whose text is what the package writes."""

from __future__ import annotations

import dataclasses
import inspect
import json

import pytest

from dualarm.errors import DualArmError
from dualarm.names import KindName, Loop, Method
from dualarm.plan import optimize
from dualarm.plan.kinds.free.free_kind import FreeOptions
from dualarm.plan.kinds.kind_options import NoOptions, kind_options, option_names
from dualarm.plan.kinds.planner import Planner
from dualarm.plan.kinds.registry import KINDS, get_kind
from dualarm.plan.kinds.robust_kinds import RobustOptions
from dualarm.plan.kinds.spline import SplineOptions
from dualarm.plan.kinds.topp.topp_kind import ToppOptions, plan_topp

PROTOCOL = inspect.signature(Planner.__call__)
NAMES = [p for p in PROTOCOL.parameters if p != "self"]
BOUND = {"planner", "robust_options"}  # what the registry binds into the robust verified planner


def _planners():
    for k in KINDS.values():
        yield f"{k.name}", k.planner
        if k.robust is not None:
            yield f"{k.name}-robust", k.robust


@pytest.mark.parametrize("label,planner", list(_planners()))
def test_every_planner_takes_exactly_the_protocol_arguments(label, planner):
    params = inspect.signature(planner).parameters
    assert all(
        p.kind is not p.VAR_KEYWORD and p.kind is not p.VAR_POSITIONAL for p in params.values()
    )
    names = [n for n in params if n not in BOUND]
    assert len(names) == len(NAMES) and names[5:] == NAMES[5:], label
    assert all(params[n].kind is params[n].POSITIONAL_OR_KEYWORD for n in names[:5]), label
    assert all(params[n].kind is params[n].KEYWORD_ONLY for n in names[5:]), label


def test_a_misspelt_keyword_is_a_type_error(paper):
    with pytest.raises(TypeError, match="bound"):
        plan_topp(paper, "topp", "lp", "closed", 0, bound=(0.1, 5.0))  # type: ignore[call-arg]
    with pytest.raises(TypeError, match="option"):
        KINDS["quintic"].planner(paper, "quintic", "exact", "open", 0, bounds=(0.1, 5.0), option={})


def test_unknown_options_keep_the_one_line_message(paper):
    with pytest.raises(DualArmError) as e:
        optimize(paper, "topp", options={"budget": 3, "Grid": 5})
    assert str(e.value) == (
        "unknown option(s) Grid, budget for the topp kind "
        "(it takes: grid, intervals, iterations, safety, window)"
    )
    with pytest.raises(DualArmError, match=r"for the quintic kind \(it takes: none\)$"):
        optimize(paper, "quintic", "exact", options={"budget": 3})


@pytest.mark.parametrize(
    "cls,options,message",
    [
        (ToppOptions, {"grid": 1001.0}, "the topp option grid must be an integer, got 1001.0"),
        (ToppOptions, {"safety": "0.1"}, "the topp option safety must be a number, got '0.1'"),
        (ToppOptions, {"window": True}, "the topp option window must be an integer, got True"),
        (
            SplineOptions,
            {"popsize": 2.5},
            "the spline option popsize must be an integer or none, got 2.5",
        ),
        (FreeOptions, {"smooth": 1}, "the free option smooth must be true or false or none, got 1"),
    ],
)
def test_a_wrong_type_is_one_line_of_bad_input(cls, options, message):
    kind = message.split()[1]
    with pytest.raises(DualArmError) as e:
        kind_options(cls, options, kind)
    assert str(e.value) == message and "\n" not in message


def test_options_are_frozen_dataclasses_with_the_defaults():
    o = kind_options(ToppOptions, {"grid": 2001, "safety": 0}, "topp")
    assert (o.grid, o.safety, o.intervals) == (2001, 0, ToppOptions().intervals)
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.grid = 3  # type: ignore[misc]
    assert kind_options(SplineOptions, None, "spline") == SplineOptions()
    assert kind_options(NoOptions, {}, "cubic") == NoOptions()
    assert option_names(SplineOptions) == ("control_points", "budget", "popsize")
    assert FreeOptions(check_points=7).given() == {"check_points": 7}


def test_names_are_string_enums_written_as_plain_text():
    assert "topp" == KindName.TOPP and str(Method.CMAES) == "cmaes" and Loop.OPEN == "open"
    assert json.dumps([KindName.FREE, Method.GA]) == '["free", "ga"]'
    assert [type(k) for k in KINDS] == [str] * len(KINDS)
    assert tuple(KINDS) == tuple(KindName)
    assert get_kind(KindName.SPLINE) is KINDS["spline"]
    assert {m for k in KINDS.values() for m in k.methods} == set(Method)
    assert type(get_kind("topp").default_method) is str


def test_the_result_carries_plain_text(paper):
    res = optimize(paper, KindName.QUINTIC, Method.EXACT, Loop.OPEN)
    assert (res.trajectory, res.method, res.loop) == ("quintic", "exact", "open")
    assert all(type(v) is str for v in (res.trajectory, res.method, res.loop))


def test_the_robust_options_are_a_dataclass_too():
    with pytest.raises(DualArmError) as e:
        kind_options(RobustOptions, {"shaping": 1.5}, "robust topp")
    assert str(e.value) == "the robust topp option shaping must be an integer, got 1.5"
    assert RobustOptions().checked("topp", 300) == (RobustOptions.shaping, 300)
    assert RobustOptions(shaping=0, pool=5).checked("topp", 300) == (0, 5)
    with pytest.raises(DualArmError, match="the robust spline option pool must be an integer >= 1"):
        RobustOptions(pool=0).checked("spline", 300)
