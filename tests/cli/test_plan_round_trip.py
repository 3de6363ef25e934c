"""Plans feed back in (issue 19, item 3): ``optimize --export`` -> ``simulate --reference``
and ``robustness --plan`` / ``--from`` run the plan as it is, with the same verdict and margins.

MARGIN_TOL = 1e-6 (the issue's): the exported plan holds z, ż, z̈ to 12 significant digits at
every 1-ms sample, and the quintic Hermite spline through them is the planned piecewise
polynomial up to that rounding (exactly, for the quintic; within ~1e-9 m/s² where a topp piece
break falls between samples), a torque change of ~1e-9 N m, 1e-10 of the limit.
"""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from dualarm.cli import app

runner = CliRunner()
MARGIN_TOL = 1e-6


def run(*args: str):
    return runner.invoke(app, list(args))


@pytest.mark.medium
@pytest.mark.parametrize("kind,method", [("quintic", "bisect"), ("topp", "lp")])
def test_optimize_export_then_simulate_reference(tmp_path, kind, method):
    plan, res, sim = tmp_path / "plan.csv", tmp_path / "res.json", tmp_path / "sim.json"
    r = run("optimize", "-t", kind, "-m", method, "--export", str(plan), "--json", str(res))
    assert r.exit_code == 0, r.output
    r = run("simulate", "--reference", str(plan), "--json", str(sim))
    assert r.exit_code == 0, r.output
    assert r.stderr == ""  # exported at 12 digits: interpolated as it is, no note
    a, b = json.loads(res.read_text()), json.loads(sim.read_text())
    assert a["feasible"] is b["feasible"] is True
    assert abs(b["duration"] - a["duration"]) < 1e-9
    for k, v in a["margins"].items():
        assert abs(b["margins"][k] - v) < MARGIN_TOL, (k, v, b["margins"][k])
    # the rollout CSV names its joints as the plan does
    r = run("simulate", "--reference", str(plan), "--csv", str(tmp_path / "ro.csv"))
    header = (tmp_path / "ro.csv").read_text().splitlines()[0].split(",")
    assert "q_1_1" in header and "tau_2_3" in header and "q11" not in header


@pytest.mark.medium
def test_robustness_re_checks_a_plan_as_it_is(tmp_path):
    plan, res = tmp_path / "plan.csv", tmp_path / "res.json"
    r = run("optimize", "-t", "quintic", "-m", "bisect", "--export", str(plan), "--json", str(res))
    assert r.exit_code == 0, r.output
    T = json.loads(res.read_text())["duration"]
    out = {}
    for name, given in (
        ("duration", ["-T", repr(T)]),
        ("plan", ["--plan", str(plan)]),
        ("from", ["--from", str(res)]),
    ):
        f = tmp_path / f"{name}.json"
        r = run("robustness", "-s", "uncertain", "-n", "6", *given, "--json", str(f))
        assert r.exit_code in (0, 1) and r.stderr == "", r.output
        out[name] = json.loads(f.read_text())
    ref = out["duration"]
    for name in ("plan", "from"):
        assert out[name]["violations"] == ref["violations"]
        for kind, quantiles in ref["margins"].items():  # min, 0.001, ..., max of each margin
            for q, v in quantiles.items():
                assert abs(out[name]["margins"][kind][q] - v) < MARGIN_TOL, (name, kind, q)


def test_robustness_options_are_exclusive_and_json_needs_a_reference(tmp_path):
    r = run("robustness", "-s", "uncertain")
    assert r.exit_code == 2 and "give exactly one of --duration T, --plan" in r.stderr
    r = run("robustness", "-s", "uncertain", "-T", "2", "--plan", "x.csv")
    assert r.exit_code == 2 and "(got --duration and --plan)" in r.stderr
    r = run("robustness", "-s", "uncertain", "--plan", "x.csv", "-t", "topp")
    assert r.exit_code == 2 and "leave it out with --plan" in r.stderr
    res = tmp_path / "topp.json"
    res.write_text(json.dumps({"trajectory": "topp", "duration": 1.2, "coefficients": None}))
    r = run("robustness", "-s", "uncertain", "--from", str(res))
    assert r.exit_code == 2 and "a topp result carries no reference" in r.stderr
    assert "--plan FILE.csv" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    res.write_text("{")
    r = run("robustness", "-s", "uncertain", "--from", str(res))
    assert r.exit_code == 2 and "not JSON" in r.stderr


START = "0.54,1.4,0"


def test_exported_columns_are_accepted_and_others_refused(tmp_path):
    f = tmp_path / "m.csv"
    extra = "q_1_1,tau_2_3,fint_1_fx,fint_2_m"
    f.write_text(f"t,x,y,theta,{extra}\n0,{START},1,2,3,4\n1,{START},1,2,3,4\n")
    r = run("simulate", "--reference", str(f))
    assert r.exit_code == 0, r.output
    for name in ("q_3_1", "q_1_4", "tau11", "fint_1_fz", "speed"):
        f.write_text(f"t,x,y,theta,{name}\n0,{START},1\n1,{START},1\n")
        r = run("simulate", "--reference", str(f))
        assert r.exit_code == 2, (name, r.output)
        assert f"line 1: unknown column {name!r}" in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1
