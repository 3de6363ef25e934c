"""A sweep's --out belongs to one spec (issue 19, item 11): the same spec resumes there,
another spec's sweep or a foreign directory is refused with one line (exit 2), before any
cluster starts."""

from __future__ import annotations

from typer.testing import CliRunner

from dualarm.cli import app
from dualarm.study.sweep.spec import load_sweep_spec
from dualarm.study.sweep.sweep_dir import MARKER, claim_sweep_dir

runner = CliRunner()

SPEC = """scenario = "paper"
[plan]
trajectories = ["quintic"]
method = "exact"
[[axes]]
key = "object.mass"
values = {values}
"""


def _spec(tmp_path, name, values):
    path = tmp_path / name
    path.write_text(SPEC.format(values=values))
    return path


def test_the_same_spec_resumes_and_another_is_refused(tmp_path):
    a, b = _spec(tmp_path, "a.toml", "[1.0, 2.0]"), _spec(tmp_path, "b.toml", "[1.0, 3.0]")
    out = tmp_path / "out"
    claim_sweep_dir(out, load_sweep_spec(a))
    assert (out / MARKER).is_file()
    claim_sweep_dir(out, load_sweep_spec(_spec(tmp_path, "a2.toml", "[1.0, 2.0]")))  # same
    r = runner.invoke(app, ["sweep", str(b), "--out", str(out)])
    assert r.exit_code == 2, r.output
    assert r.stderr.count("\n") == 1 and "holds the sweep of another spec" in r.stderr
    assert str(a) in r.stderr


def test_a_foreign_directory_is_refused(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("%")
    r = runner.invoke(app, ["sweep", str(_spec(tmp_path, "a.toml", "[1.0]")), "--out", str(out)])
    assert r.exit_code == 2 and "holds no sweep" in r.stderr and r.stderr.count("\n") == 1
