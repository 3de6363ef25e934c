"""Size guards before any work, exit 2 with an estimate (issue 19, item 8)."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.cli.sweep_cmd import available_cores
from dualarm.uncertainty import MAX_SAMPLES

runner = CliRunner()


def one_line_error(r, *needles):
    assert r.exit_code == 2, r.output
    err = r.stderr.strip()
    assert len(err.splitlines()) == 1 and err.startswith("dualarm: error: "), err
    for n in needles:
        assert n in err, err


@pytest.mark.parametrize("key", ["samples", "validation"])
def test_uncertainty_samples_are_capped(tmp_path, key):
    text = runner.invoke(app, ["scenario", "show", "uncertain"]).stdout
    assert f"\n{key} = " in text
    lines = [f"{key} = 1000000000" if ln.startswith(f"{key} = ") else ln for ln in text.split("\n")]
    f = tmp_path / "big.toml"
    f.write_text("\n".join(lines))
    with pytest.raises(dualarm.DualArmError, match=f"uncertainty.{key}: must be at most 100,000"):
        dualarm.load_scenario(f)
    r = runner.invoke(app, ["scenario", "check", str(f)])
    one_line_error(r, "(the cap)", "1,000,000,000 plants: about 57.9 days of simulation")


def test_robustness_samples_are_capped():
    r = runner.invoke(app, ["robustness", "-s", "uncertain", "-T", "2", "-n", "1000000000"])
    one_line_error(r, f"--samples must be at most {MAX_SAMPLES:,}", "57.9 days")
    r = runner.invoke(app, ["robustness", "-s", "uncertain", "-T", "2", "-n", "1e9"])
    one_line_error(r, "--samples", "valid integer")  # not an integer: a usage error


def test_bound_grid_is_capped():
    r = runner.invoke(app, ["bound", "--grid", "10000000"])
    one_line_error(r, "--grid must be at most 100,000", "23 GB")


def test_sweep_workers_are_capped_at_the_cores(tmp_path):
    n = available_cores() + 48
    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "paper"\n[[axes]]\nkey = "object.mass"\nvalues = [1.0]\n')
    r = runner.invoke(app, ["sweep", str(spec), "--out", str(tmp_path / "o"), "--workers", str(n)])
    one_line_error(r, f"--workers must be at most {available_cores()}, the CPU cores")
    assert not (tmp_path / "o").exists()  # refused before any work
