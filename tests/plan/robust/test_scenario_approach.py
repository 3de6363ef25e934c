"""Robust minimum time over sampled plants (docs/architecture.md, "Robust planning").

Two kinds of check. On stub plants whose feasibility is known in closed form (plant i feasible
iff T >= T_i, with optional holes) the search is checked against the exact answer max_i T_i,
the monotonicity check against planted holes, and the certificate against its definition. On
the robot (the ``uncertain`` set with N = 10 plants) the answer is checked against independent
re-simulations of every plant and against the largest of the plants' own bisections.
"""

from __future__ import annotations

import dataclasses
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.stats import binomtest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.errors import InfeasibleError
from dualarm.plan.kinds.cubic_quintic import _inner_search
from dualarm.plan.optimize import optimize
from dualarm.plan.robust.montecarlo import clopper_pearson, monte_carlo
from dualarm.plan.robust.plants import PlantMargins, PlantSet, plant_variants
from dualarm.plan.robust.robust_problem import RobustProblem
from dualarm.plan.robust.scenario_approach import certified_epsilon, robust_search
from dualarm.plan.search.duration_problem import DurationProblem
from dualarm.plan.search.duration_search import bisect
from dualarm.report.export import jsonable
from dualarm.scenario import dumps_scenario
from dualarm.sim import ClosedLoop, rollout_margins, simulate
from dualarm.uncertainty import VALIDATION

runner = CliRunner()
TOL = 1e-6


# ---- stub plants: feasibility in closed form ---------------------------------------------------
class StubPlants:
    """Plant i is feasible iff T >= thresholds[i] and T lies in none of holes[i] (intervals)."""

    def __init__(self, thresholds, holes=None):
        self.thresholds = np.asarray(thresholds, dtype=float)
        self.holes = holes or {}
        self.values = [{"threshold": float(x)} for x in self.thresholds]
        self.limits = np.ones((4, 6))
        self.rollouts = 0

    def __len__(self):
        return len(self.thresholds)

    def plant(self, i):
        return self.values[i]

    def evaluate(self, trajectories, *, plants=None, stop_on_violation=False):
        T = np.array([tr.duration for tr in trajectories])
        idx = np.arange(len(self)) if plants is None else np.asarray(plants)
        slack = T[:, None] - self.thresholds[idx][None, :]  # (C, P)
        for p, i in enumerate(idx):
            for a, b in self.holes.get(int(i), ()):
                slack[(T >= a) & (T <= b), p] = -0.01
        margin = np.ones((len(T), len(idx), 3, 6))
        margin[:, :, 2, 0] = slack
        z = np.zeros_like(margin)
        self.rollouts += margin.shape[0] * margin.shape[1]
        status = np.zeros(slack.shape, dtype=np.int64)
        return PlantMargins(idx, margin, z, z, status, self.limits, {0: ""})


def _stub_problem(thresholds, holes=None):
    paper = dualarm.load_scenario("paper")  # only its [optimizer] (the GA's settings) is used
    small_ga = dataclasses.replace(paper.optimizer, population_size=12, max_generations=8)
    base = SimpleNamespace(
        scenario=paper.replace(optimizer=small_ga),
        kind="stub",
        loop="closed",
        trajectory=lambda T: SimpleNamespace(duration=T),
    )
    return RobustProblem(base, StubPlants(thresholds, holes))


def _search(rp, nominal, bounds=(0.5, 10.0), method="bisect", seed=0):
    solve = _inner_search(method, bounds, TOL, seed, None)
    return robust_search(rp, solve, bounds, nominal=nominal, exact_minimum=method == "bisect")


def test_stub_answer_is_the_largest_plant_minimum():
    rng = np.random.default_rng(1)
    thr = rng.uniform(1.0, 3.0, 60)
    rp = _stub_problem(thr)
    res = _search(rp, nominal=1.5)  # a poor screening point: several rounds are needed
    assert thr.max() <= res.duration <= thr.max() + TOL  # feasible side of the bracket
    assert res.binding_plant == int(np.argmax(thr)) and res.monotone
    assert np.all(res.at_answer.feasible[0])  # every plant checked at the answer
    assert res.rounds >= 1 and len(res.active) < len(thr)  # fewer plants searched than held
    assert not any("not monotone" in n for n in res.notes)


def test_stub_ga_answer_is_feasible_on_every_plant():
    thr = np.random.default_rng(2).uniform(1.0, 3.0, 40)
    rp = _stub_problem(thr)
    res = _search(rp, nominal=2.0, method="ga", seed=0)
    assert res.duration >= thr.max() and np.all(res.at_answer.feasible[0])
    assert res.history  # the GA's generations


def test_non_monotone_feasibility_is_reported_not_hidden():
    thr = np.array([1.0, 1.5, 2.0, 1.2])
    # plant 0: infeasible again just above the answer, at T*(1 + 1e-3) (the fine ladder, on
    # every plant); plant 2 (binding): again at T* + 0.3 (10 - T*) = 4.4 s (the coarse scan).
    # The holes are narrow and away from the bisection's points: a bisection cannot find a
    # minimum past a wide hole, which is why monotonicity must be checked.
    holes = {0: [(2.0019, 2.0021)], 2: [(4.3, 4.5)]}
    res = _search(_stub_problem(thr, holes), nominal=1.9)
    assert res.duration == pytest.approx(2.0, abs=TOL) and not res.monotone
    text = " | ".join(res.notes)
    assert "not monotone" in text and "plant(s) 0" in text, text
    assert "coarse scan" in text and "plant(s) 2" in text, text


def test_a_plant_infeasible_at_the_upper_bound_is_named():
    thr = np.array([1.0, 12.0, 1.5])  # plant 1 needs more than the bounds allow
    with pytest.raises(InfeasibleError, match=r"robust \(3 plants\).*1 of 3 plants") as e:
        _search(_stub_problem(thr), nominal=1.2)
    assert "(plant 1)" in str(e.value) and "at the longest duration, 10 s" in str(e.value)
    fails = e.value.details["robust_failure"]
    assert fails["plants_failing"] == 1 and fails["causes"][0]["plants"] == [1]


def test_epsilon_formula():
    # (1 - eps)^N = 1 - confidence; NOTES: eps = 1 % at 99.9 % confidence needs N = 688
    for n, c in [(1, 0.9), (300, 0.999), (688, 0.999), (10_000, 0.5)]:
        eps = certified_epsilon(n, c)
        assert (1 - eps) ** n == pytest.approx(1 - c, rel=1e-9)
    assert certified_epsilon(688, 0.999) == pytest.approx(0.01, abs=2e-5)
    with pytest.raises(dualarm.DualArmError):
        certified_epsilon(0, 0.9)


@pytest.mark.medium
def test_certificate_holds_for_the_search_answer():
    # Plant thresholds iid U(1, 2): a fresh plant violates at T with probability 2 - T, so the
    # violation probability of the answer is V = 2 - T*. The certificate says
    # P(V > eps) <= 1 - confidence; for a continuous distribution it is exactly that.
    n, conf, reps = 10, 0.8, 300
    eps = certified_epsilon(n, conf)
    rng = np.random.default_rng(5)
    exceed = 0
    for _ in range(reps):
        res = _search(_stub_problem(rng.uniform(1.0, 2.0, n)), nominal=1.5, bounds=(0.5, 3.0))
        exceed += (2.0 - res.duration) > eps
    # binomial(300, 0.2): mean 60, sd 6.9; 4 sd either side
    assert abs(exceed - reps * (1 - conf)) < 4 * math.sqrt(reps * conf * (1 - conf))


def test_clopper_pearson_matches_scipy_exact_interval():
    for k, n, c in [(0, 1000, 0.999), (3, 1000, 0.999), (10, 50, 0.95), (50, 50, 0.9)]:
        ref = binomtest(k, n).proportion_ci(confidence_level=c, method="exact")
        lo, hi = clopper_pearson(k, n, c)
        assert lo == pytest.approx(ref.low, abs=1e-12) and hi == pytest.approx(ref.high, abs=1e-12)


# ---- the robot ---------------------------------------------------------------------------------
def _small(n=10, validation=20, seed=0):
    sc = dualarm.load_scenario("uncertain")
    u = dataclasses.replace(sc.uncertainty, samples=n, validation=validation, seed=seed)
    return sc.replace(uncertainty=u)


@pytest.fixture(scope="module")
def robust10():
    sc = _small()
    return sc, optimize(sc, "quintic", "bisect", robust=True)


def test_variants_keep_the_nominal_controller():
    sc = _small(4)
    values, variants = plant_variants(sc)
    assert plant_variants(_small(4, seed=5))[0] == plant_variants(sc, seed=5)[0] != values
    nominal = ClosedLoop(sc)
    for v, s in zip(values, variants, strict=True):
        loop = ClosedLoop(s)
        np.testing.assert_array_equal(loop.dyn_c, nominal.dyn_c)  # the controller's model
        assert s.plant.object_mass_scale == v["object_mass_scale"]
        assert not np.array_equal(loop.dyn_p, nominal.dyn_p)  # the plant differs


def test_plant_set_evaluate_equals_one_simulation_per_plant():
    sc = _small(3)
    ps = PlantSet(sc)
    trajs = [dualarm.task_trajectory(sc, "quintic", T) for T in (1.6, 2.2)]
    pm = ps.evaluate(trajs)
    for p, variant in enumerate(ps.scenarios):
        for c, tr in enumerate(trajs):
            m = rollout_margins(simulate(variant, tr))
            # the batch kernel and a single recorded rollout are the same arithmetic
            np.testing.assert_allclose(pm.margin[c, p], m.margin, rtol=0, atol=1e-12)
            assert pm.feasible[c, p] == m.feasible


@pytest.mark.medium
def test_robust_answer_holds_on_every_training_plant(robust10):
    sc, res = robust10
    r = res.robust
    assert res.feasible and r.samples == 10
    _, variants = plant_variants(sc)
    for variant in variants:  # independent re-simulation of each training plant
        assert rollout_margins(simulate(variant, res.reference)).feasible
    # and the binding plant is infeasible just below (the bracket is tight: tol 1e-6 s)
    below = dualarm.task_trajectory(sc, "quintic", res.duration - 1e-5)
    assert not rollout_margins(simulate(variants[r.binding_index], below)).feasible
    assert r.monotone and r.binding_sample["object_mass_scale"] > 1.0


@pytest.mark.medium
def test_robust_is_no_faster_than_nominal_and_equals_the_largest_plant_minimum(robust10):
    sc, res = robust10
    nominal = optimize(sc, "quintic", "bisect")
    assert res.robust.nominal_duration == nominal.duration
    # not a theorem (the nominal plant is not one of the samples), but any set that samples
    # heavier objects than the model's, as this one does, needs more time
    assert res.duration >= nominal.duration
    _, variants = plant_variants(sc)
    own = [bisect(DurationProblem(v, "quintic"), (0.5, 10.0), 1e-5).duration for v in variants]
    # each own minimum is within 1e-5 s of its plant's boundary, the robust one within 1e-6 s
    assert res.duration == pytest.approx(max(own), abs=2e-5)
    assert res.robust.binding_index == int(np.argmax(own))


@pytest.mark.medium
def test_robust_json_has_the_design_keys(robust10):
    sc, res = robust10
    d = json.loads(json.dumps(jsonable(res.to_dict())))
    r = d["robust"]
    for key in ("samples", "confidence", "epsilon", "binding_sample", "validation"):
        assert key in r
    assert r["epsilon"] == pytest.approx(1 - (1 - 0.999) ** (1 / 10), rel=1e-12)
    assert "1 - (1 - confidence)^(1/N)" in r["epsilon_formula"]
    v = r["validation"]
    assert set(v) >= {"samples", "violations", "rate", "interval"}
    assert v["samples"] == 20 and v["rate"] == v["violations"] / 20
    assert v["interval"] == list(clopper_pearson(v["violations"], 20, 0.999))
    # the validation is a Monte Carlo of the answer on the validation stream
    mc = monte_carlo(sc, res.reference, 20, stream=VALIDATION)
    assert mc.violations == v["violations"]
    assert set(r["binding_sample"]) == set(dataclasses.asdict(sc.plant))


@pytest.mark.medium
def test_same_seed_same_answer_other_seed_other_plants():
    a = optimize(_small(3, 0), "quintic", "bisect", robust=True, tol=1e-4)
    b = optimize(_small(3, 0), "quintic", "bisect", robust=True, tol=1e-4)
    c = optimize(_small(3, 0, seed=7), "quintic", "bisect", robust=True, tol=1e-4)
    assert a.duration == b.duration and a.robust.binding_sample == b.robust.binding_sample
    assert a.robust.validation is None  # validation = 0: not validated
    assert c.robust.binding_sample != a.robust.binding_sample


def test_monte_carlo_matches_per_plant_simulation():
    sc = _small(5)
    tr = dualarm.task_trajectory(sc, "quintic", 1.75)
    mc = monte_carlo(sc, tr, 6, envelope=True)
    _, variants = plant_variants(sc, 6, stream=VALIDATION)
    ref = [rollout_margins(simulate(v, tr)).feasible for v in variants]
    assert list(mc.feasible) == ref and mc.violations == ref.count(False)
    env = mc.envelope
    assert env["tau_lo"].shape == env["tau_hi"].shape == (len(env["t"]), 6)
    assert np.all(env["tau_lo"] <= env["tau_hi"])
    worst = mc.worst_samples(2)
    assert worst[0]["margin"] == mc.worst.min() and "object_mass_scale" in worst[0]["plant"]


# ---- the command line --------------------------------------------------------------------------
def _one_line_error(r, code, *needles):
    assert r.exit_code == code, r.output
    err = r.stderr.strip()
    assert len(err.splitlines()) == 1 and err.startswith("dualarm: error:"), err
    for n in needles:
        assert n in err, err


def test_cli_refuses_what_cannot_be_robust(tmp_path):
    _one_line_error(runner.invoke(app, ["optimize", "-m", "bisect", "--robust"]), 2, "uncertainty")
    _one_line_error(
        runner.invoke(app, ["optimize", "-s", "uncertain", "-m", "exact", "--robust"]), 2, "exact"
    )
    _one_line_error(
        runner.invoke(app, ["optimize", "-s", "uncertain", "--loop", "open", "--robust"]), 2, "open"
    )
    _one_line_error(runner.invoke(app, ["robustness", "-T", "2"]), 2, "paper", "uncertainty")
    _one_line_error(
        runner.invoke(app, ["robustness", "-s", "uncertain", "-T", "2", "-n", "0"]), 2, "--samples"
    )


@pytest.mark.medium
def test_cli_robust_optimize_and_robustness(tmp_path):
    path = tmp_path / "u.toml"
    path.write_text(dumps_scenario(_small(3, 8)))
    out = tmp_path / "o.json"
    r = runner.invoke(
        app, ["optimize", "-s", str(path), "-m", "bisect", "--robust", "--json", str(out)]
    )
    assert r.exit_code == 0, r.output
    assert "certified epsilon" in r.stdout and "validation on 8 fresh plants" in r.stdout
    d = json.loads(out.read_text())
    assert d["robust"]["samples"] == 3 and d["robust"]["validation"]["samples"] == 8
    mc_json = tmp_path / "mc.json"
    T = d["duration"]
    r = runner.invoke(
        app, ["robustness", "-s", str(path), "-T", str(T), "-n", "8", "--json", str(mc_json)]
    )
    m = json.loads(mc_json.read_text())
    assert m["violations"] == d["robust"]["validation"]["violations"]  # the same fresh plants
    assert r.exit_code == (1 if m["violations"] else 0), r.output
    assert set(m["margins"]) == {"joint_angle", "joint_velocity", "torque"}
    assert len(m["worst_samples"]) == 5 and "worst samples" in r.stdout


@pytest.mark.medium
def test_reproduce_rows_and_figures_of_a_robust_case(robust10, tmp_path):
    from dualarm.study import RobustCase, robust_figures, robust_rows

    sc, res = robust10
    (row,) = robust_rows([RobustCase(sc, "quintic", res)])
    assert row["N"] == "10" and row["robust T_f [s]"] == f"{res.duration:.5f}"
    assert row["validation k / M"] == f"{res.robust.validation['violations']} / 20"
    files = robust_figures(sc, res, tmp_path, "u_")
    assert [p.rsplit("/", 1)[-1] for p in files] == [
        "u_robust_torque_envelope.png",
        "u_robust_margin_histograms.png",
    ]
    assert all((tmp_path / p.rsplit("/", 1)[-1]).stat().st_size > 10_000 for p in files)
