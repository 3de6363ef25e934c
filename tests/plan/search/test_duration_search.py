"""Bisection, exact optimum and GA on the real problem (closed and open loop)."""

import dataclasses

import numpy as np
import pytest

import dualarm
from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan import DurationProblem, bisect, exact, optimize, rollout_margins
from dualarm.sim.simulate import simulate


@pytest.fixture(scope="module")
def paper():
    return dualarm.load_scenario("paper")


@pytest.fixture(scope="module")
def exact_optima(paper):
    return {k: optimize(paper, k, "exact") for k in ("cubic", "quintic")}


@pytest.fixture(scope="module")
def closed_bisect(paper):
    return {k: optimize(paper, k, "bisect") for k in ("cubic", "quintic")}


@pytest.mark.parametrize("kind", ["cubic", "quintic"])
def test_open_loop_bisection_equals_exact(paper, exact_optima, kind):
    # Both evaluate the same closed-form open loop; bisection stops within 1e-6 s.
    res = optimize(paper, kind, "bisect", "open")
    assert res.duration == pytest.approx(exact_optima[kind].duration, abs=1e-6)


@pytest.mark.parametrize("kind", ["cubic", "quintic"])
def test_closed_loop_ideal_bisection_equals_exact(exact_optima, closed_bisect, kind):
    # Ideal plant, zero initial error: the controller's torque is the inverse dynamics, so the
    # closed-loop optimum equals the open-loop one, up to the sampling of the torque at dt = 1 ms
    # (the quintic's binding point is inside the motion) and the bisection tolerance: 1e-5 s.
    assert closed_bisect[kind].duration == pytest.approx(exact_optima[kind].duration, abs=1e-5)


@pytest.mark.parametrize("kind", ["cubic", "quintic"])
def test_optimum_is_tight(paper, closed_bisect, kind):
    res = closed_bisect[kind]
    assert res.feasible and res.binding.kind == "torque"
    ok = rollout_margins(simulate(paper, res.reference))
    assert ok.feasible
    faster = DurationProblem(paper, kind).trajectory(0.999 * res.duration)
    assert not rollout_margins(simulate(paper, faster)).feasible


def test_exact_binding_point(exact_optima):
    # The cubic's acceleration jumps at t = 0, so it binds there; the quintic binds inside.
    assert exact_optima["cubic"].binding.time == pytest.approx(0.0, abs=1e-12)
    assert 0.05 < exact_optima["quintic"].binding.time < 0.5 * exact_optima["quintic"].duration
    assert abs(exact_optima["quintic"].binding.value) == pytest.approx(30.0, rel=1e-9)


@pytest.mark.medium
def test_exact_is_exact_on_a_fine_grid(paper, exact_optima):
    # Re-check on 200001 points with the numpy model: within the limit to 1e-9 N m at T*,
    # violated at T* (1 - 1e-6).
    s = dualarm.DualArmSystem(paper)
    for kind, res in exact_optima.items():
        for T, inside in ((res.duration, True), (res.duration * (1 - 1e-6), False)):
            tr = DurationProblem(paper, kind).trajectory(T)
            t = np.linspace(0, T, 200001)
            tau = s.inverse_dynamics(*tr.evaluate(t))
            peak = np.abs(tau).max()
            assert (peak <= 30 + 1e-9) == inside, (kind, T, peak)


@pytest.mark.medium
@pytest.mark.parametrize("kind", ["cubic", "quintic"])
def test_ga_close_to_bisection(paper, closed_bisect, kind):
    # The paper's GA (30 x 20) with adaptive feasible mutation: within 1 % of the optimum.
    res = optimize(paper, kind, "ga", seed=0)
    assert res.feasible
    assert res.evaluations == 30 + 20 * 25
    assert closed_bisect[kind].duration <= res.duration <= 1.01 * closed_bisect[kind].duration
    assert len(res.history) == 21


def test_ga_same_seed_same_result(paper):
    small = paper.replace(
        optimizer=dataclasses.replace(
            paper.optimizer, population_size=8, max_generations=3, elite_count=2
        )
    )
    a = optimize(small, "quintic", "ga", seed=3)
    b = optimize(small, "quintic", "ga", seed=3)
    c = optimize(small, "quintic", "ga", seed=4)
    assert a.duration == b.duration and a.to_dict()["history"] == b.to_dict()["history"]
    assert c.to_dict()["history"] != a.to_dict()["history"]


@pytest.mark.medium
def test_noise_common_random_numbers():
    # With sensor noise every candidate sees the same seeded noise: the same duration gives
    # bit-identical margins, and the whole bisection is reproducible.
    sc = dualarm.load_scenario("realistic")
    assert sc.plant.has_noise
    p = DurationProblem(sc, "quintic")
    a, b = p.evaluate([1.9, 1.9])
    np.testing.assert_array_equal(a.margins.margin, b.margins.margin)
    r1 = optimize(sc, "quintic", "bisect")
    r2 = optimize(sc, "quintic", "bisect")
    assert r1.duration == r2.duration


def test_realistic_needs_more_time_than_ideal(closed_bisect):
    # A 20 % heavier object and friction cost time: the closed loop must slow down.
    sc = dualarm.load_scenario("realistic")
    res = optimize(sc, "quintic", "bisect")
    assert res.duration > 1.05 * closed_bisect["quintic"].duration


def test_infeasible_bounds_say_which_constraint(paper):
    with pytest.raises(InfeasibleError, match=r"upper bound 0\.6 s.*torque"):
        optimize(paper, "quintic", "bisect", bounds=(0.5, 0.6))
    with pytest.raises(InfeasibleError):
        optimize(paper, "quintic", "ga", bounds=(0.5, 0.6))
    with pytest.raises(InfeasibleError, match="outside the bounds"):
        optimize(paper, "quintic", "exact", bounds=(0.5, 0.6))


def test_bad_arguments(paper):
    with pytest.raises(DualArmError, match="method"):
        optimize(paper, "quintic", "simplex")
    with pytest.raises(DualArmError, match="open-loop"):
        optimize(paper, "quintic", "exact", "closed")
    with pytest.raises(DualArmError, match="trajectory"):
        optimize(paper, "septic", "bisect")
    with pytest.raises(DualArmError, match="bounds"):
        optimize(paper, "quintic", "bisect", bounds=(2.0, 1.0))
    with pytest.raises(DualArmError, match="durations"):
        DurationProblem(paper, "quintic").evaluate([-1.0])


def test_lower_bound_feasible_is_reported(paper):
    res = bisect(DurationProblem(paper, "quintic", "open"), (5.0, 6.0))
    assert res.duration == 5.0 and "lower bound" in res.notes[0]


def test_exact_needs_rest_to_rest(paper):
    moving = paper.replace(task=dataclasses.replace(paper.task, goal_velocity=(0.1, 0.0, 0.0)))
    with pytest.raises(DualArmError, match="rest-to-rest"):
        exact(DurationProblem(moving, "quintic", "open"))
    # the open loop then samples the reference on the simulation grid
    ev = DurationProblem(moving, "quintic", "open").evaluate([3.0])[0]
    assert ev.feasible


def test_json_document_has_the_contract_keys(closed_bisect):
    d = closed_bisect["quintic"].to_dict()
    for key in (
        "scenario",
        "trajectory",
        "method",
        "loop",
        "seed",
        "duration",
        "feasible",
        "coefficients",
        "binding",
        "margins",
        "evaluations",
        "wall_time",
        "version",
    ):
        assert key in d
    assert set(d["coefficients"]) == {"x", "y", "theta"} and len(d["coefficients"]["x"]) == 6
    assert set(d["binding"]) == {"kind", "arm", "joint", "time", "value", "limit"}
    assert set(d["margins"]) == {"joint_angle", "joint_velocity", "torque"}
    assert 0 <= d["margins"]["torque"] < 1e-5


def test_gravity_beyond_the_torque_limit_is_infeasible(paper):
    # holding the object still already needs ~20 N m at joint 1: with 5 N m motors no duration
    # is feasible, an answer (exit 1), not bad input
    weak = paper.replace(
        arms=tuple(dataclasses.replace(a, torque_max=(5.0,) * 3) for a in paper.arms)
    )
    with pytest.raises(InfeasibleError, match="static torque"):
        optimize(weak, "quintic", "exact")
    with pytest.raises(InfeasibleError, match="upper bound"):
        optimize(weak, "quintic", "bisect")
