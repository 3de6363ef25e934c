"""A nominal answer on a noisy plant says it holds for one noise sequence and points to --robust
(issue 19, item 7); a noise-free or open-loop answer says nothing of the kind."""

from __future__ import annotations

import dataclasses
import json

from typer.testing import CliRunner

from dualarm.cli import app
from dualarm.plan.noise_note import noise_notes
from dualarm.scenario import dumps_scenario, load_scenario

runner = CliRunner()


def test_the_note_is_for_nominal_closed_loop_answers_on_a_noisy_plant():
    realistic, paper = load_scenario("realistic"), load_scenario("paper")
    assert noise_notes(realistic, "closed", robust=False)
    assert not noise_notes(realistic, "open", robust=False)
    assert not noise_notes(realistic, "closed", robust=True)
    assert not noise_notes(paper, "closed", robust=False)


def test_optimize_on_a_noisy_plant_notes_the_one_noise_sequence(tmp_path):
    sc = load_scenario("realistic")  # a narrow bracket around its optimum: a quick bisection
    sc = sc.replace(optimizer=dataclasses.replace(sc.optimizer, duration_bounds=(1.7, 1.9)))
    toml = tmp_path / "noisy.toml"
    toml.write_text(dumps_scenario(sc))
    out = tmp_path / "r.json"
    r = runner.invoke(app, ["optimize", "-s", str(toml), "-m", "bisect", "--json", str(out)])
    assert r.exit_code == 0, r.output
    line = next(s for s in r.stdout.splitlines() if "noise" in s)
    assert line.startswith("  note: ") and "--robust" in line and "noise_seed = 0" in line
    notes = json.loads(out.read_text())["notes"]
    assert any("--robust" in n and "0.93 %" in n for n in notes)
