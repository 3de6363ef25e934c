"""A reference shorter than 10 simulation steps is refused, as ``--duration`` is (issue 19,
item 15)."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app

runner = CliRunner()


@pytest.mark.parametrize("end,ok", [("0.009", False), ("0.010", True)])
def test_a_reference_of_fewer_than_10_steps_is_refused(tmp_path, paper, end, ok):
    # paper: dt = 1 ms, so 10 steps are 10 ms
    f = tmp_path / "short.csv"
    f.write_text(f"t,x,y,theta\n0,0.54,1.4,0\n{end},0.54,1.4,0\n")
    if ok:
        assert dualarm.reference_trajectory(f, paper).duration == pytest.approx(0.01)
        return
    r = runner.invoke(app, ["simulate", "--reference", str(f)])
    assert r.exit_code == 2, r.output
    assert r.stderr.strip() == (
        f"dualarm: error: {f}: the reference lasts 0.009 s, shorter than 10 simulation steps "
        "of simulation.dt = 0.001 s (as a --duration must be)"
    )
    r = runner.invoke(app, ["robustness", "-s", "uncertain", "--plan", str(f)])
    assert r.exit_code == 2 and "shorter than 10 simulation steps" in r.stderr
