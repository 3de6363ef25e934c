"""The ``free`` kind's adapter (dualarm.plan.kinds.free.free_kind) with a stand-in OCP module.

The free-path optimal control lives in its own module, ``dualarm.plan.kinds.free.ocp`` (tested in
test_free_path.py). Here a stand-in with the same interface (``FreePathProblem(closed_loop,
**shape)`` built once, ``free_path_trajectory(closed_loop, torque_max, problem=,
warm_start=, **options) -> (Trajectory, info)``: an open-loop time-optimal reference under the
given limits) is put in ``sys.modules`` for the duration of a test, to check the wiring without
IPOPT: the registry finds it, the problem is built once, each re-plan is warm-started from the
last, the margins are learned per joint, the answer is verified on the closed loop, the details
carry the OCP's optimum and the OCP's info.
"""

from __future__ import annotations

import importlib.machinery
import types

import pytest

from dualarm.plan import optimize
from dualarm.plan.kinds.topp.phase_lp import PathLP
from dualarm.scenario import as_array, load_scenario
from dualarm.sim import ClosedLoop, rollout_margins, simulate
from dualarm.trajectory.timelaw import time_scaled


@pytest.fixture
def stand_in(monkeypatch):
    calls = []
    problems = []

    class FreePathProblem:
        def __init__(self, closed_loop, **shape):
            self.closed_loop = closed_loop
            problems.append(shape)

    def free_path_trajectory(closed_loop, torque_max, *, problem, warm_start=None, **options):
        assert problem.closed_loop is closed_loop and len(problems) == 1
        assert (warm_start is None) == (not calls)  # every re-plan starts from the last one
        sc = closed_loop.scenario
        prof = PathLP(closed_loop).solve(torque_max, -torque_max)
        calls.append((torque_max.copy(), options))
        ref = prof.reference(as_array(sc.task.start), as_array(sc.task.goal), kind="free")
        return ref, {"duration": ref.duration, "nodes": 7}

    mod = types.ModuleType("dualarm.plan.kinds.free.ocp")
    mod.__spec__ = importlib.machinery.ModuleSpec("dualarm.plan.kinds.free.ocp", None)
    mod.FreePathProblem = FreePathProblem
    mod.free_path_trajectory = free_path_trajectory
    monkeypatch.setitem(__import__("sys").modules, "dualarm.plan.kinds.free.ocp", mod)
    return calls


def test_free_plugs_into_the_closed_loop_machinery(stand_in):
    sc = load_scenario("realistic")
    loop = ClosedLoop(sc)
    res = optimize(sc, "free", closed_loop=loop, options={"check_points": 7})
    assert res.method == "ocp" and res.feasible and res.to_dict()["coefficients"] is None
    d = res.details
    # the OCP's own optimum: its plan at the nominal limits (not a bound: the OCP is
    # discretised); free_path_bound is the old name of the same number, kept for compatibility
    assert d["free_path_ocp_optimum"] == d["open_duration"] == d["plans"][0]["duration"]
    assert d["free_path_bound"] == d["free_path_ocp_optimum"]
    assert list(stand_in[0][0]) == [30.0] * 6
    assert d["ocp"] == {"duration": d["plans"][-1]["duration"], "nodes": 7}
    assert len(stand_in) == len(d["plans"]) >= 2 and stand_in[0][1] == {"check_points": 7}
    assert (stand_in[1][0] < stand_in[0][0]).any()  # the limits were shrunk by the feedback
    assert rollout_margins(simulate(sc, res.reference, closed_loop=loop)).feasible
    faster = time_scaled(res.reference, 0.99 * res.duration)
    assert not rollout_margins(simulate(sc, faster, closed_loop=loop)).feasible


def test_optimize_free_calls_it_the_ocp_optimum_not_a_bound(stand_in, tmp_path):
    import json

    from typer.testing import CliRunner

    from dualarm.cli import app

    out = tmp_path / "free.json"
    r = CliRunner().invoke(app, ["optimize", "-t", "free", "--json", str(out)])
    assert r.exit_code == 0, r.output
    assert "free-path OCP optimum:" in r.stdout and "about 1 % above" in r.stdout, r.stdout
    assert "not a lower bound" in r.stdout and "free-path bound" not in r.stdout
    d = json.loads(out.read_text())["details"]
    assert d["free_path_ocp_optimum"] == d["free_path_bound"]  # the old key kept beside it
