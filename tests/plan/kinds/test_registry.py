"""The registry of trajectory kinds (dualarm.plan.kinds.registry) and the API around it."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dualarm
from dualarm import DualArmError
from dualarm.plan.kinds.registry import KINDS, get_kind
from dualarm.plan.optimize import reference_for
from dualarm.trajectory import task_trajectory

POLY_KEYS = {
    "scenario", "trajectory", "method", "loop", "seed", "duration", "load_distribution",
    "feasible", "coefficients", "binding", "margins", "evaluations", "wall_time", "version",
    "notes", "measures",
}  # fmt: skip
"""The optimize JSON of DESIGN §6, with ``load_distribution`` beside ``duration`` (§13) and the
closed-loop run's ``measures`` (DESIGN §14: duration, energy, losses, jerk, jerk_peak)."""


def test_the_kinds_of_the_design():
    assert tuple(KINDS) == ("cubic", "quintic", "topp", "spline", "free")
    defaults = {k: v.default_method for k, v in KINDS.items()}
    assert defaults == {
        "cubic": "ga",
        "quintic": "ga",
        "topp": "lp",
        "spline": "cmaes",
        "free": "ocp",
    }


def test_unknown_kind_and_wrong_method_name_both(paper):
    with pytest.raises(DualArmError, match="septic"):
        get_kind("septic")
    with pytest.raises(DualArmError, match="septic"):
        dualarm.optimize(paper, trajectory="septic")
    with pytest.raises(DualArmError, match=r"'exact'.*spline.*cmaes"):
        dualarm.optimize(paper, trajectory="spline", method="exact")
    with pytest.raises(DualArmError, match=r"'lp'.*quintic"):
        dualarm.optimize(paper, trajectory="quintic", method="lp")


@pytest.mark.medium
def test_polynomial_json_keys_are_unchanged(paper):
    d = dualarm.optimize(paper, trajectory="quintic", method="exact").to_dict()
    assert set(d) == POLY_KEYS and len(d["coefficients"]["x"]) == 6
    assert set(d["measures"]) == {"duration", "energy", "losses", "jerk", "jerk_peak"}
    assert d["measures"]["duration"] == pytest.approx(d["duration"])
    assert dualarm.optimize(paper, "cubic", "bisect").method == "bisect"


@pytest.mark.medium
def test_api_topp_json_and_reference_for_a_duration(paper):
    res = dualarm.optimize(paper, trajectory="topp")
    d = json.loads(json.dumps(res.to_dict()))
    assert set(d) == POLY_KEYS | {"details"} and d["coefficients"] is None
    assert d["trajectory"] == "topp" and d["method"] == "lp" and d["feasible"] is True
    assert d["details"]["sd_squared_spline"]["degree"] == 3
    assert "piecewise" in res.polynomial_text()
    # the reference for a duration: the optimised one, stretched (exactly) to it
    tr = reference_for(paper, "topp", 1.5)
    assert tr.duration == pytest.approx(1.5, rel=1e-12)
    u = np.linspace(0, 1, 51)
    np.testing.assert_allclose(tr(1.5 * u), res.reference(res.duration * u), atol=1e-12)
    q = reference_for(paper, "quintic", 2.0)
    np.testing.assert_array_equal(q.coefs, task_trajectory(paper, "quintic", 2.0).coefs)
