"""Progress of the long steps (issue 19, item 9): the library tells its steps through
:mod:`dualarm.progress` (no terminal I/O), the command line draws them on a terminal's stderr
only."""

from __future__ import annotations

import io
import time

from rich.console import Console
from typer.testing import CliRunner

from dualarm.cli import app
from dualarm.cli.progress_display import work_progress
from dualarm.plan.robust.montecarlo import monte_carlo
from dualarm.progress import Step, listening, reporting, tell
from dualarm.scenario import load_scenario
from dualarm.trajectory.polynomial import task_trajectory

runner = CliRunner()


def test_tell_reaches_the_listener_of_the_block_only():
    steps: list[Step] = []
    tell("nobody listens", 1, 2)
    with reporting(steps.append):
        assert listening()
        tell("a step", 1, 3)
        with reporting(None):
            tell("muted", 1)
        tell("a step", 2, 3)
    assert not listening()
    assert steps == [Step("a step", 1, 3), Step("a step", 2, 3)]


def test_a_monte_carlo_tells_each_plant():
    sc = load_scenario("uncertain")
    steps: list[Step] = []
    with reporting(steps.append):
        monte_carlo(sc, task_trajectory(sc, "quintic", 3.0), 3, label="plants")
    assert steps == [Step("plants", k, 3) for k in (1, 2, 3)]


def test_the_display_draws_the_steps_with_the_time_left():
    buf = io.StringIO()
    console = Console(file=buf, force_terminal=True, width=100)
    with work_progress(console) as display:
        assert display is not None
        for k in range(1, 6):
            tell("validation on fresh plants", k, 10)
            time.sleep(0.02)
        display.progress.refresh()
        tell("validation on fresh plants", 1, 10)  # a count that starts over
        tell("robust search round", 2)
        display.progress.refresh()
    text = buf.getvalue()
    assert "validation on fresh plants" in text and "5/10" in text and "left" in text
    assert "robust search round" in text


def test_no_progress_when_stderr_is_not_a_terminal():
    with work_progress() as display:  # pytest's stderr is not a terminal
        assert display is None and not listening()
    r = runner.invoke(app, ["robustness", "-s", "uncertain", "--duration", "3", "--samples", "4"])
    assert r.exit_code == 0, r.output
    assert "left" not in r.stderr and "\x1b[" not in r.output + r.stderr
