"""Sweep axes over the [uncertainty] section: ``uncertainty.<setting>`` takes numbers,
``uncertainty.<plant key>`` whole distributions; each case's robust plan uses its own set; a
bad key is bad input (exit 2, one line) and a bad distribution an invalid case."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from dualarm.cli import app
from dualarm.errors import ScenarioError
from dualarm.study.sweep.cases import resolve_cases, run_case
from dualarm.study.sweep.spec import parse_sweep_spec

runner = CliRunner()
BOX = [[-0.004, -0.004, -0.008], [0.004, 0.004, 0.008]]


def make(axes, **plan):
    return parse_sweep_spec(
        {"scenario": "uncertain", "plan": {"method": "bisect", **plan}, "axes": axes}
    )


def test_uncertainty_axes_write_the_section():
    s = make(
        [
            {"key": "uncertainty.samples", "values": [4, 6]},
            {"key": "uncertainty.initial_error", "values": [{"uniform": BOX}]},
            {"key": "uncertainty.confidence", "linspace": [0.9, 0.99, 2]},
        ]
    )
    cases = resolve_cases(s)
    assert len(cases) == 4 and all(c.valid for c in cases)
    u = cases[-1].scenario.uncertainty
    assert u.samples == 6 and u.confidence == pytest.approx(0.99)
    (err,) = [d for d in u.distributions if d.key == "initial_error"]
    assert err.to_dict() == {"uniform": BOX}
    assert dict(cases[0].params)["uncertainty.initial_error"] == {"uniform": BOX}


@pytest.mark.parametrize(
    "axis, needle",
    [
        ({"key": "uncertainty.bogus", "values": [1]}, "known keys of uncertainty: samples"),
        ({"key": "uncertainty.samples", "values": [1.5]}, "expected an integer"),
        ({"key": "uncertainty.initial_error", "values": [0.1]}, "expected a distribution table"),
        ({"key": "uncertainty.initial_error", "linspace": [0, 1, 2]}, "use values"),
    ],
)
def test_bad_uncertainty_axes_are_bad_specs(axis, needle):
    with pytest.raises(ScenarioError, match=needle):
        make([axis])


def test_cli_bad_uncertainty_axis_exits_2(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(
        'scenario = "uncertain"\n[plan]\nmethod = "bisect"\n'
        '[[axes]]\nkey = "uncertainty.bogus"\nvalues = [1]\n'
    )
    r = runner.invoke(app, ["sweep", str(path), "--out", str(tmp_path / "out")])
    err = r.stderr.strip()
    assert r.exit_code == 2 and len(err.splitlines()) == 1, r.output
    assert "uncertainty.bogus" in err and "Traceback" not in r.output


def test_a_bad_distribution_is_an_invalid_case():
    s = make([{"key": "uncertainty.object_mass_scale", "values": [{"uniform": [1.2, 0.8]}]}])
    (case,) = resolve_cases(s)
    assert not case.valid and "uncertainty.object_mass_scale" in case.reason


@pytest.mark.medium
def test_a_robust_sweep_plans_each_case_on_its_own_set():
    s = make(
        [
            {"key": "uncertainty.validation", "values": [0]},
            {"key": "uncertainty.samples", "values": [3]},
            {
                "key": "uncertainty.initial_error",
                "values": [{"uniform": [[-0.001] * 3, [0.001] * 3]}, {"uniform": BOX}],
            },
        ],
        trajectories=["quintic"],
        robust=True,
    )
    small, kick = (run_case(c, s.plan)[0] for c in resolve_cases(s))
    assert small.status == "ok" and small.feasible, small.reason
    assert kick.status == "infeasible" and "no duration helps" in kick.reason, kick.reason
