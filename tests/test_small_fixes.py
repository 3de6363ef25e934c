"""The smaller promises: the paper's T_f only beside the paper's robot, figure files named after
scenario and kind, one run per output directory, limit messages with enough digits, the
bound's closed-loop check in words, plurals, directories named as such, and MATLAB's stall
rules in the GA."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.cli.bound_cmd import closed_loop_text
from dualarm.errors import OutputError, distinct
from dualarm.plan.search.ga.operators import _stall_generations, _stalled
from dualarm.report.outdir import LOCK, MANIFEST, claim_output_dir
from dualarm.study import PAPER_TF, paper_duration

runner = CliRunner()


def test_the_papers_tf_only_beside_the_papers_robot(paper):
    assert paper_duration(paper, "cubic") == PAPER_TF["cubic"]
    # realistic is the paper's robot, task and controller on a plant that differs
    assert paper_duration(dualarm.load_scenario("realistic"), "quintic") == PAPER_TF["quintic"]
    other = paper.replace(name="heavy", object=dataclasses.replace(paper.object, mass=5.0))
    assert paper_duration(other, "quintic") is None
    renamed = paper.replace(name="copy")  # a copy of the paper's robot under another name
    assert paper_duration(renamed, "quintic") == PAPER_TF["quintic"]


@pytest.mark.medium
def test_plots_carry_scenario_kind_and_method(tmp_path):
    r = runner.invoke(app, ["optimize", "-t", "cubic", "-m", "exact", "--plots", str(tmp_path)])
    assert r.exit_code == 0, r.output
    names = sorted(p.name for p in tmp_path.iterdir())
    figures = [n for n in names if n.endswith(".png")]
    assert figures and all(n.startswith("paper_cubic_exact_") for n in figures), names
    # besides the figures: the page of the run (DESIGN §15), the same names for every run
    assert set(names) - set(figures) == {"summary.json", "index.html", "plotly.min.js"}
    assert "1 evaluation," in r.stdout  # before: "1 evaluations"


def test_a_foreign_directory_is_refused(tmp_path):
    (tmp_path / "thesis.tex").write_text("mine")
    with (
        pytest.raises(OutputError, match="not empty and holds no dualarm study"),
        claim_output_dir(tmp_path),
    ):
        pass
    r = runner.invoke(app, ["reproduce", "-s", "paper", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "holds no dualarm study" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["thesis.tex"]  # untouched


def test_a_second_run_at_once_is_refused(tmp_path):
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        (tmp_path / LOCK).write_text(str(sleeper.pid))  # a live run holds the directory
        busy = f"another dualarm run \\(process {sleeper.pid}\\)"
        with pytest.raises(OutputError, match=busy), claim_output_dir(tmp_path):
            pass
    finally:
        sleeper.kill()
        sleeper.wait()
    # its process is gone: the stale lock is taken over, and removed when the run ends
    with claim_output_dir(tmp_path) as out:
        assert (out.path / LOCK).read_text() == str(os.getpid())
    assert not (tmp_path / LOCK).exists()


def test_a_rerun_replaces_its_own_files(tmp_path):
    with claim_output_dir(tmp_path) as out:
        for name in ("summary.json", "a_joint_angles.png", "b_joint_angles.png"):
            (tmp_path / name).write_text("{}")
        out.finish([tmp_path / n for n in ("summary.json", "a_joint_angles.png")], {"run": 1})
        (tmp_path / "b_joint_angles.png").unlink()
        (tmp_path / "b_joint_angles.png").write_text("x")
    # the second run writes other figures: the first run's leftovers go, foreign ones stay
    with claim_output_dir(tmp_path) as out:
        (tmp_path / "c_joint_angles.png").write_text("{}")
        out.finish([tmp_path / "summary.json", tmp_path / "c_joint_angles.png"], {"run": 2})
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted([MANIFEST, "b_joint_angles.png", "c_joint_angles.png", "summary.json"])
    assert json.loads((tmp_path / MANIFEST).read_text())["run"] == 2


def test_a_study_written_before_manifests_is_ours(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps({"version": "0.1.0", "cases": []}))
    with claim_output_dir(tmp_path):
        pass


def test_limit_messages_print_enough_digits(paper):
    # before: "θ = 1.455 rad outside [-2.5, 1.455]"
    assert distinct(1.45532, -2.5, 1.455) == ["1.4553", "-2.5", "1.455"]
    assert distinct(2.0, 2.0, 3.0) == ["2", "2", "3"]  # equal numbers need no more digits
    z = np.asarray(paper.task.goal)
    q = dualarm.DualArmSystem(paper).joint_angles(z)
    limit = np.floor(q[5] * 1000) / 1000  # θ_23 at the goal is above it by less than 1e-3
    assert f"{q[5]:.4g}" == f"{limit:.4g}"  # 4 digits, as before, cannot tell them apart
    sc = paper.replace(
        arms=(paper.arms[0], dataclasses.replace(paper.arms[1], joint_max=(3.0, 6.0, limit)))
    )
    with pytest.raises(dualarm.UnreachableError) as info:
        dualarm.DualArmSystem(sc).check_joint_limits(z, q)
    text = str(info.value)
    v = text.split("θ_23 = ")[1].split(" rad")[0]
    assert float(v) > limit and v != f"{limit:g}" and f"{limit:g}]" in text, text


def test_bound_closed_loop_check_in_words():
    # before: "(-100.00 % over the limit)" and "(-0.00 % over the limit)"
    over = {"max_torque_ratio": 1.0099, "status": "ok"}
    assert closed_loop_text(over) == "max |τ|/τmax = 1.0099 (0.99 % over the limit)"
    under = {"max_torque_ratio": 0.95, "status": "ok"}
    assert "within the limit, 5.00 % to spare" in closed_loop_text(under)
    stopped = {"max_torque_ratio": float("nan"), "status": "diverged"}
    assert closed_loop_text(stopped) == "the run stopped: diverged"


def test_a_directory_as_scenario_says_so(tmp_path):
    r = runner.invoke(app, ["scenario", "check", str(tmp_path)])
    assert r.exit_code == 2 and "is a directory, not a scenario file" in r.stderr
    with pytest.raises(dualarm.ScenarioError, match="is a directory"):
        dualarm.load_scenario(tmp_path)


def test_ga_total_change_test_as_matlab():
    W = 3
    best = [10.0, 9.0, 8.0, 7.0]  # generation 3 = W: not tested yet
    assert not _stalled(best, W, 1.0)
    best.append(6.999)  # generation 4 = W + 1: |best_2 - best_4| / (3 max(1, 6.999))
    change = abs(8.0 - 6.999) / (3 * 6.999)
    assert _stalled(best, W, change) and not _stalled(best, W, 0.99 * change)
    assert _stalled([np.inf] * 5, W, 0.0)  # inf to inf is no change


def test_ga_stall_generations_rule():
    W = 3
    # generation 1 is the last improvement: by generation 4 (= 1 + W) the best stalled
    assert _stall_generations([10.0, 9.0, 9.5, 9.7, 9.9], W)
    assert not _stall_generations([10.0, 9.0, 9.5, 9.7], W)  # generation 3 = W: too early
    assert not _stall_generations([10.0, 9.0, 9.5, 8.0, 9.9], W)  # improved at generation 3
    assert _stall_generations([10.0, 9.0, 9.5, 8.0, 9.9, 9.9, 9.9], W)  # 3 + W
