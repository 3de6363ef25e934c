"""Checked before any work (issue 19, items 4 and 5): a robot too weak to hold its load is
named by `scenario check` and every planner the same way (exit 1); output paths that cannot be
written are refused before the plan (exit 2)."""

from __future__ import annotations

import re
import tomllib

import pytest
import tomli_w
from typer.testing import CliRunner

from dualarm.cli import app

runner = CliRunner()


@pytest.fixture(scope="module")
def weak(tmp_path_factory):
    """paper with joint 1's torque limit at 12 N m: it needs 20.31 N m to hold at the goal."""
    r = runner.invoke(app, ["scenario", "show", "paper"])
    data = tomllib.loads(r.stdout)
    for arm in data["arms"]:
        assert arm["torque_max"] == [30.0, 30.0, 30.0]
        arm["torque_max"][0] = 12.0
    f = tmp_path_factory.mktemp("weak") / "weak.toml"
    f.write_text(tomli_w.dumps(data))
    return f


@pytest.mark.parametrize(
    "args",
    [
        ["scenario", "check"],
        ["optimize", "-m", "bisect"],
        ["optimize", "-m", "exact", "--loop", "open"],
        ["optimize", "-t", "topp"],
        ["bound"],
    ],
)
@pytest.mark.medium
def test_a_weak_robot_is_named_the_same_way_everywhere(weak, args):
    cmd = [*args, str(weak)] if args[0] == "scenario" else [*args, "-s", str(weak)]
    r = runner.invoke(app, cmd)
    assert r.exit_code == 1, r.output
    err = r.stderr.strip()
    assert len(err.splitlines()) == 1
    assert err == (
        "dualarm: error: the robot cannot hold the object still at task.goal: arm 1 joint 1 "
        "needs 20.31 N m there (gravity and the object's weight shared by E⁺, at rest), beyond "
        "its limit 12 N m, so no duration is feasible: raise its torque_max or lighten the load"
    )


def test_the_built_in_robots_pass():
    for name in ("paper", "realistic", "uncertain", "examples/long_forearm.toml"):
        r = runner.invoke(app, ["scenario", "check", name])
        assert r.exit_code == 0 and "ok" in r.stdout, (name, r.output)


@pytest.mark.parametrize(
    "args,needle",
    [
        (["optimize", "--export", "/proc/x.csv"], "cannot write /proc/x.csv"),
        (["optimize", "--json", "/proc/x.json"], "cannot write /proc/x.json"),
        (["optimize", "--plots", "/proc/figs"], "cannot use output directory /proc/figs"),
        (["simulate", "-T", "2", "--export", "/proc/x.csv"], "cannot write /proc/x.csv"),
        (["simulate", "-T", "2", "--csv", "/proc/x.csv"], "cannot write /proc/x.csv"),
        (["simulate", "-T", "2", "--plots", "/dev/null/figs"], "/dev/null/figs"),
    ],
)
def test_output_paths_are_checked_before_the_plan(args, needle):
    r = runner.invoke(app, args)
    assert r.exit_code == 2, r.output
    assert r.stdout == ""  # nothing planned, nothing printed
    err = r.stderr.strip()
    assert len(err.splitlines()) == 1 and needle in err, err


@pytest.mark.slow
def test_a_plots_directory_is_created_and_no_probe_is_left(tmp_path):
    out = tmp_path / "figs"
    r = runner.invoke(app, ["optimize", "-m", "exact", "--loop", "open", "--plots", str(out)])
    assert r.exit_code == 0, r.output
    assert not [p for p in out.iterdir() if re.match(r"\.dualarm-probe", p.name)]
