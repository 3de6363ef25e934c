"""Tests of the MATLAB-style genetic algorithm in :mod:`dualarm.plan.search.ga`.

The optimisation runs are deterministic (one seeded generator), so every assertion on them is
exact for the seeds used; the tolerances below are chosen from the spread measured over many
more seeds (quoted in the comments), so that they say something about the algorithm rather
than about one lucky seed.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dualarm.plan.search.ga import (
    GAOptions,
    GAResult,
    GenerationStats,
    _penalty_scores,
    _rank_expectations,
    _select_stochastic_uniform,
    ga_minimize,
)

# --------------------------------------------------------------------------- test problems


def duration_problem(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Minimise x subject to x >= 2.5: optimum x* = 2.5, like a shortest feasible duration."""
    x = X[:, 0]
    return x.copy(), np.maximum(0.0, 2.5 - x)


def disc_problem(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Minimise (x-1)^2 + (y-2)^2 subject to x + y <= 2.

    The unconstrained minimum (1, 2) violates the constraint, so the optimum is its projection
    onto x + y = 2: (0.5, 1.5), with f* = 0.5.  Every feasible point has f >= 0.5.
    """
    x, y = X[:, 0], X[:, 1]
    return (x - 1.0) ** 2 + (y - 2.0) ** 2, np.maximum(0.0, x + y - 2.0)


class Recorder:
    """Wraps an evaluate callable and keeps every batch it was given."""

    def __init__(self, fn):
        self.fn = fn
        self.batches: list[np.ndarray] = []
        self.results: list[tuple[np.ndarray, np.ndarray]] = []

    def __call__(self, X):
        self.batches.append(np.array(X, copy=True))
        f, v = self.fn(X)
        self.results.append((np.asarray(f, float), np.asarray(v, float)))
        return f, v


def assert_same_result(a: GAResult, b: GAResult) -> None:
    assert np.array_equal(a.x, b.x)
    assert (a.fun, a.violation, a.feasible) == (b.fun, b.violation, b.feasible)
    assert (a.generations, a.evaluations, a.stop_reason) == (
        b.generations,
        b.evaluations,
        b.stop_reason,
    )
    assert len(a.history) == len(b.history)
    for sa, sb in zip(a.history, b.history, strict=True):
        assert (sa.generation, sa.best, sa.mean, sa.feasible, sa.evaluations) == (
            sb.generation,
            sb.best,
            sb.mean,
            sb.feasible,
            sb.evaluations,
        )
        assert np.array_equal(sa.population, sb.population)
        assert np.array_equal(sa.scores, sb.scores)


# --------------------------------------------------------------------------- reproducibility


def test_same_seed_is_bit_identical():
    opts = GAOptions(population_size=20, max_generations=10)
    a = ga_minimize(disc_problem, [-5, -5], [5, 5], opts, seed=123)
    b = ga_minimize(disc_problem, [-5, -5], [5, 5], opts, seed=123)
    # Exact equality: the same seed must replay the same random stream bit for bit.
    assert_same_result(a, b)


def test_generator_seed_equals_int_seed():
    a = ga_minimize(duration_problem, 0.5, 10.0, seed=7)
    b = ga_minimize(duration_problem, 0.5, 10.0, seed=np.random.default_rng(7))
    # Exact: default_rng(7) passed in is the same stream as seed=7.
    assert_same_result(a, b)


def test_different_seed_gives_different_history():
    a = ga_minimize(duration_problem, 0.5, 10.0, seed=1)
    b = ga_minimize(duration_problem, 0.5, 10.0, seed=2)
    assert not np.array_equal(a.history[0].population, b.history[0].population)
    assert [s.mean for s in a.history] != [s.mean for s in b.history]


# --------------------------------------------------------------------------- optimum found


def test_duration_problem_adaptive_mutation_within_one_percent():
    # Paper settings (30 x 20, 5 elites) with the adaptive-step mutation, the closer stand-in
    # for MATLAB's mutationadaptfeasible.  Over seeds 0..199, 199 runs end within 1% of
    # x* = 2.5 (median 0.05%, worst 1.04%); seeds 0..19 are all within 0.9%.
    for seed in range(20):
        res = ga_minimize(duration_problem, 0.5, 10.0, GAOptions(mutation="adaptive"), seed=seed)
        assert res.feasible and res.violation == 0.0
        # Feasible means x >= 2.5 exactly; 1% of the optimum is the required accuracy.
        assert 2.5 <= res.x[0] <= 2.5 * 1.01, seed
        assert res.fun == res.x[0]


def test_duration_problem_gaussian_mutation_close_to_optimum():
    # Fixed-schedule Gaussian mutation, paper settings.  Scattered crossover cannot
    # create new values in 1-D, so only the 5 mutants per generation refine x, with a step of
    # 25-100% of the range: over seeds 0..199 the median error is 1.7%, 35% of the runs are
    # within 1%, the worst is 18%.  For seeds 0..19 the worst is 6.4%.  The bounds below
    # (median <= 3%, every run <= 10%) leave margin above those figures.
    errors = []
    for seed in range(20):
        res = ga_minimize(duration_problem, 0.5, 10.0, GAOptions(mutation="gaussian"), seed=seed)
        assert res.feasible
        assert res.x[0] >= 2.5  # exact: feasibility means x >= 2.5
        errors.append((res.x[0] - 2.5) / 2.5)
    assert np.median(errors) <= 0.03
    assert max(errors) <= 0.10


def test_disc_problem_adaptive_mutation():
    # 50 x 50 with the adaptive mutation: over seeds 0..99 the excess f - f* has median 0.002
    # and worst 0.049 (seeds 0..9: worst 0.024), so 0.05 is a bound every measured run meets.
    opts = GAOptions(population_size=50, max_generations=50, mutation="adaptive")
    for seed in range(10):
        res = ga_minimize(disc_problem, [-5.0, -5.0], [5.0, 5.0], opts, seed=seed)
        assert res.feasible
        # f >= 0.5 on the feasible set (up to round-off of a few ulp), and near it.
        assert 0.5 - 1e-12 <= res.fun <= 0.5 + 0.05, seed
        assert res.x[0] + res.x[1] <= 2.0


def test_disc_problem_gaussian_mutation():
    # 50 x 50 with the fixed-schedule Gaussian mutation: the diagonal constraint does not suit scattered
    # crossover, so the result is coarse: over seeds 0..99 the excess f - f* has median 0.12,
    # 90th percentile 0.32, worst 0.96.  Asserted: every run feasible, excess < 1.0, median
    # excess < 0.3 (compare f = 34 at the box corner and ~10 for a random point).
    opts = GAOptions(population_size=50, max_generations=50, mutation="gaussian")
    excess = []
    for seed in range(10):
        res = ga_minimize(disc_problem, [-5.0, -5.0], [5.0, 5.0], opts, seed=seed)
        assert res.feasible
        assert res.fun >= 0.5 - 1e-12  # round-off only: no feasible point beats f* = 0.5
        excess.append(res.fun - 0.5)
    assert max(excess) < 1.0
    assert np.median(excess) < 0.3


def test_result_is_best_feasible_ever_evaluated():
    rec = Recorder(disc_problem)
    res = ga_minimize(rec, [-5, -5], [5, 5], GAOptions(population_size=20, max_generations=15))
    X = np.concatenate(rec.batches)
    f = np.concatenate([r[0] for r in rec.results])
    v = np.concatenate([r[1] for r in rec.results])
    i = np.flatnonzero(v == 0.0)[np.argmin(f[v == 0.0])]
    # Exact: the result is one of the evaluated rows, unchanged.
    assert res.fun == f[i]
    assert np.array_equal(res.x, X[i])
    assert res.violation == 0.0 and res.feasible


def test_never_feasible_returns_least_violation():
    def impossible(X):
        return X[:, 0], 1.0 + X[:, 0] ** 2  # never satisfiable; violation smallest at x = 0

    rec = Recorder(impossible)
    res = ga_minimize(rec, -1.0, 1.0, GAOptions(population_size=10, max_generations=5))
    v = np.concatenate([r[1] for r in rec.results])
    assert not res.feasible
    assert res.violation == v.min()  # exact: taken from an evaluated row
    assert res.violation == 1.0 + res.x[0] ** 2  # exact: same expression, same row


# --------------------------------------------------------------------------- elitism


@pytest.mark.parametrize("mutation", ["gaussian", "adaptive"])
def test_best_score_never_rises_and_best_survives(mutation):
    for seed in range(5):
        for problem, lo, hi in [
            (duration_problem, 0.5, 10.0),
            (disc_problem, [-5.0, -5.0], [5.0, 5.0]),
        ]:
            res = ga_minimize(problem, lo, hi, GAOptions(mutation=mutation), seed=seed)
            hist = res.history
            assert [s.generation for s in hist] == list(range(res.generations + 1))
            for prev, cur in itertools.pairwise(hist):
                assert prev.feasible > 0  # these problems have feasible points from gen 0
                # Exact: the elite keeps its f, and its score is f while it is feasible.
                assert cur.best <= prev.best
                # The best individual of generation k is carried into generation k + 1.
                assert any(np.array_equal(row, prev.best_x) for row in cur.population)
                assert np.array_equal(cur.population[0], prev.best_x)


def test_elites_are_the_best_scores_of_previous_generation():
    opts = GAOptions(population_size=12, max_generations=6, elite_count=4)
    res = ga_minimize(disc_problem, [-5, -5], [5, 5], opts, seed=3)
    for prev, cur in itertools.pairwise(res.history):
        order = np.argsort(prev.scores, kind="stable")[:4]
        # Exact: elites are copied, not re-evaluated or perturbed.
        assert np.array_equal(cur.population[:4], prev.population[order])


# --------------------------------------------------------------------------- evaluation recipe


def test_evaluation_count_and_batches_follow_recipe():
    rec = Recorder(duration_problem)
    seen: list[GenerationStats] = []
    res = ga_minimize(rec, 0.5, 10.0, GAOptions(), seed=0, callback=seen.append)
    assert res.stop_reason == "max_generations"
    assert res.generations == 20
    assert res.evaluations == 30 + 20 * 25 == 530
    assert [b.shape for b in rec.batches] == [(30, 1)] + [(25, 1)] * 20
    assert len(rec.batches) == 1 + res.generations
    assert [s.evaluations for s in res.history] == [30 + k * 25 for k in range(21)]
    assert tuple(seen) == res.history  # callback after every generation, gen 0 included


def test_one_batch_per_generation_when_stopped_by_stall():
    rec = Recorder(lambda X: (np.ones(len(X)), np.zeros(len(X))))
    opts = GAOptions(population_size=8, elite_count=2, max_generations=100, max_stall_generations=4)
    res = ga_minimize(rec, [0, 0, 0], [1, 1, 1], opts)
    assert len(rec.batches) == 1 + res.generations
    assert res.evaluations == 8 + res.generations * 6 == sum(len(b) for b in rec.batches)


def test_offspring_counts():
    opts = GAOptions()
    assert (opts.n_offspring, opts.n_crossover, opts.n_mutation, opts.n_parents) == (
        25,
        20,
        5,
        45,
    )
    # MATLAB's round is half away from zero: 0.5 * 5 = 2.5 -> 3 crossover children.
    half = GAOptions(population_size=7, elite_count=2, crossover_fraction=0.5)
    assert (half.n_crossover, half.n_mutation) == (3, 2)
    assert GAOptions(crossover_fraction=0.0).n_crossover == 0
    assert GAOptions(crossover_fraction=1.0).n_mutation == 0


@pytest.mark.parametrize("fraction", [0.0, 1.0])
def test_extreme_crossover_fractions_run(fraction):
    rec = Recorder(disc_problem)
    opts = GAOptions(population_size=10, max_generations=4, crossover_fraction=fraction)
    res = ga_minimize(rec, [-5, -5], [5, 5], opts)
    assert [len(b) for b in rec.batches] == [10, 5, 5, 5, 5]
    assert res.feasible


# --------------------------------------------------------------------------- stopping


def test_stall_stops_at_expected_generation():
    # Constant f: the best score never changes, so the stall tests pass as soon as they may,
    # i.e. from generation W + 1 = 6 (MATLAB tests them once Gen > MaxStallGenerations); the
    # stall-generations rule (no improvement in W generations) is tested first.
    rec = Recorder(lambda X: (np.full(len(X), 3.0), np.zeros(len(X))))
    opts = GAOptions(max_generations=1000, max_stall_generations=5, function_tolerance=0.0)
    res = ga_minimize(rec, 0.0, 1.0, opts)
    assert res.stop_reason == "stall_generations"
    assert res.generations == 6
    assert len(res.history) == 7
    assert res.evaluations == 30 + 6 * 25
    assert len(rec.batches) == 7


def test_generation_limit_has_priority_over_stall():
    constant = lambda X: (np.zeros(len(X)), np.zeros(len(X)))  # noqa: E731
    res = ga_minimize(constant, 0.0, 1.0, GAOptions(max_generations=5, max_stall_generations=5))
    assert (res.stop_reason, res.generations) == ("max_generations", 5)
    res = ga_minimize(constant, 0.0, 1.0, GAOptions(max_generations=3, max_stall_generations=5))
    assert (res.stop_reason, res.generations) == ("max_generations", 3)


def test_stall_relative_change_formula():
    # Best drops by 1e-3 per generation from 10, so it improves every generation (the
    # stall-generations rule never fires). MATLAB's total change over the window of the last
    # W = 3 generations: |best_{k-2} - best_k| / (W max(1, |best_k|)) = 2e-3 / (3 * ~10),
    # about 6.7e-5: above a tolerance of 1e-5, below one of 1e-3, first tested at k = W + 1.
    state = {"k": 0}

    def drifting(X):
        state["k"] += 1
        return np.full(len(X), 10.0 - 1e-3 * state["k"]), np.zeros(len(X))

    def run(tol):
        state["k"] = 0
        opts = GAOptions(
            population_size=4,
            elite_count=0,
            max_generations=30,
            max_stall_generations=3,
            function_tolerance=tol,
        )
        return ga_minimize(drifting, 0.0, 1.0, opts)

    assert run(1e-5).stop_reason == "max_generations"
    tight = run(1e-3)
    assert (tight.stop_reason, tight.generations) == ("stall", 4)


# --------------------------------------------------------------------------- penalty rule


def test_penalty_feasible_scores_f():
    f = np.array([1.0, -2.0, 5.0])
    assert np.array_equal(_penalty_scores(f, np.zeros(3)), f)  # exact: scores are f


def test_penalty_infeasible_scores_worst_feasible_plus_violation():
    f = np.array([1.0, 5.0, 3.0, 100.0])
    v = np.array([0.0, 0.0, 0.5, 2.0])
    # Worst feasible f is 5; infeasible f (3, 100) is ignored.  Exact arithmetic on these.
    assert np.array_equal(_penalty_scores(f, v), [1.0, 5.0, 5.5, 7.0])
    # A negative worst feasible f is used as is (not clamped to 0).
    assert np.array_equal(
        _penalty_scores(np.array([-3.0, -1.0, 9.0]), [0, 0, 0.25]), [-3, -1, -0.75]
    )


def test_penalty_none_feasible_scores_violation():
    f = np.array([-7.0, 4.0])
    v = np.array([0.5, 2.0])
    assert np.array_equal(_penalty_scores(f, v), v)  # exact: 0 + violation


# --------------------------------------------------------------------------- scaling, selection


def test_rank_expectations():
    scores = np.array([3.0, 1.0, 2.0, 10.0])
    exp = _rank_expectations(scores, 45)
    raw = 1.0 / np.sqrt([3.0, 1.0, 2.0, 4.0])  # ranks of the scores above
    # Round-off only: one normalisation of four numbers.
    np.testing.assert_allclose(exp, 45 * raw / raw.sum(), rtol=1e-14)
    np.testing.assert_allclose(exp.sum(), 45.0, rtol=1e-14)


@settings(max_examples=60, deadline=None)
@given(
    scores=st.lists(st.floats(-1e6, 1e6), min_size=1, max_size=40),
    n_parents=st.integers(1, 80),
    seed=st.integers(0, 2**32 - 1),
)
def test_stochastic_uniform_selection_is_within_one_of_expectation(scores, n_parents, seed):
    exp = _rank_expectations(np.array(scores), n_parents)
    chosen = _select_stochastic_uniform(exp, n_parents, np.random.default_rng(seed))
    assert chosen.shape == (n_parents,)
    counts = np.bincount(chosen, minlength=len(scores))
    # SUS gives each individual floor or ceil of its expectation; 1e-9 absorbs the round-off
    # of the cumulative sum.
    assert np.all(counts >= np.floor(exp - 1e-9))
    assert np.all(counts <= np.ceil(exp + 1e-9))


# --------------------------------------------------------------------------- bounds


@pytest.mark.parametrize("crossover", ["scattered", "intermediate", "arithmetic"])
@pytest.mark.parametrize("mutation", ["gaussian", "adaptive"])
def test_no_individual_leaves_the_bounds(crossover, mutation):
    lo = np.array([0.0, -1.0, 5.0])
    hi = np.array([1.0, 1.0, 5.001])  # one very narrow component forces reflection/clipping

    def at_corner(X):  # optimum in a corner, so mutants keep hitting the bounds
        return X @ np.array([1.0, -1.0, 1.0]), np.zeros(len(X))

    rec = Recorder(at_corner)
    opts = GAOptions(max_generations=15, crossover=crossover, mutation=mutation)
    res = ga_minimize(rec, lo, hi, opts, seed=11)
    X = np.concatenate(rec.batches)
    assert X.shape == (30 + 15 * 25, 3)
    assert np.all(lo <= X) and np.all(hi >= X)  # exact: clipping guarantees the box
    assert np.all(res.x >= lo) and np.all(res.x <= hi)


def test_scalar_bounds_and_broadcast():
    rec = Recorder(lambda X: (X.sum(axis=1), np.zeros(len(X))))
    ga_minimize(rec, 0.0, [1.0, 2.0], GAOptions(population_size=6, max_generations=2))
    assert rec.batches[0].shape == (6, 2)
    X = np.concatenate(rec.batches)
    assert np.all(X >= 0.0) and np.all(X <= [1.0, 2.0])


# --------------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    "kwargs",
    [
        {"population_size": 0},
        {"population_size": 30.0},
        {"population_size": True},
        {"max_generations": 0},
        {"max_stall_generations": 0},
        {"elite_count": -1},
        {"elite_count": 30},
        {"population_size": 5, "elite_count": 5},
        {"crossover_fraction": -0.1},
        {"crossover_fraction": 1.5},
        {"crossover_fraction": float("nan")},
        {"crossover_fraction": "0.8"},
        {"function_tolerance": -1e-9},
        {"function_tolerance": float("nan")},
        {"crossover": "two-point"},
        {"mutation": "uniform"},
    ],
)
def test_bad_options_raise(kwargs):
    with pytest.raises(ValueError, match="GAOptions"):
        GAOptions(**kwargs)


def test_options_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        GAOptions().population_size = 3  # type: ignore[misc]


@pytest.mark.parametrize(
    ("lower", "upper"),
    [
        (1.0, 1.0),
        (2.0, 1.0),
        ([0.0, 1.0], [1.0, 0.5]),
        ([0.0, 0.0], [1.0, 1.0, 1.0]),
        (np.nan, 1.0),
        (0.0, np.inf),
        ([[0.0]], [[1.0]]),
        ([], []),
    ],
)
def test_bad_bounds_raise(lower, upper):
    with pytest.raises(ValueError):
        ga_minimize(duration_problem, lower, upper)


@pytest.mark.parametrize(
    "bad",
    [
        lambda X: (X[:-1, 0], np.zeros(len(X) - 1)),
        lambda X: (X[:, 0], -np.ones(len(X))),
        lambda X: (np.full(len(X), np.nan), np.zeros(len(X))),
        lambda X: X[:, 0],
    ],
)
def test_bad_evaluate_output_raises(bad):
    with pytest.raises(ValueError):
        ga_minimize(bad, 0.0, 1.0)


def test_result_arrays_are_read_only():
    res = ga_minimize(duration_problem, 0.5, 10.0, GAOptions(max_generations=2))
    for array in (res.x, res.history[0].best_x, res.history[0].population):
        assert not array.flags.writeable
