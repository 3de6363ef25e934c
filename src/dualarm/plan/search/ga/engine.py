"""The generation loop of :func:`ga_minimize` (semantics in the :mod:`dualarm.plan.search.ga`
docstring)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from dualarm.plan.search.ga.operators import (
    _adaptive_step,
    _crossover,
    _gaussian_scale,
    _mutate,
    _penalty_scores,
    _rank_expectations,
    _select_stochastic_uniform,
    _stall_generations,
    _stalled,
)
from dualarm.plan.search.ga.options import FloatArray, GAOptions, GAResult, GenerationStats

__all__ = ["Evaluate", "ga_minimize"]

Evaluate = Callable[[FloatArray], tuple[ArrayLike, ArrayLike]]

_DEFAULT_OPTIONS = GAOptions()  # frozen, hence safe as a shared default


def _frozen(array: ArrayLike) -> FloatArray:
    out = np.array(array, dtype=float)
    out.setflags(write=False)
    return out


def _bounds(lower: ArrayLike, upper: ArrayLike) -> tuple[FloatArray, FloatArray]:
    lo = np.atleast_1d(np.asarray(lower, dtype=float))
    hi = np.atleast_1d(np.asarray(upper, dtype=float))
    if lo.ndim != 1 or hi.ndim != 1:
        raise ValueError(
            f"lower and upper must be scalars or 1-D arrays, got shapes {lo.shape} and {hi.shape}"
        )
    if lo.size == 0 or hi.size == 0:
        raise ValueError("lower and upper must not be empty")
    if lo.shape != hi.shape:
        if lo.size == 1:
            lo = np.full(hi.shape, lo[0])
        elif hi.size == 1:
            hi = np.full(lo.shape, hi[0])
        else:
            raise ValueError(
                f"lower and upper must have the same shape, got {lo.shape} and {hi.shape}"
            )
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError("lower and upper must be finite")
    if not np.all(lo < hi):
        bad = np.flatnonzero(~(lo < hi))
        raise ValueError(f"lower must be smaller than upper in every component; fails at {bad}")
    return lo, hi


def _call_evaluate(evaluate: Evaluate, X: FloatArray) -> tuple[FloatArray, FloatArray]:
    m = X.shape[0]
    out = evaluate(X.copy())
    try:
        f_raw, v_raw = out
    except (TypeError, ValueError):
        raise ValueError("evaluate must return a pair (f, violation)") from None
    f = np.asarray(f_raw, dtype=float).reshape(-1)
    v = np.asarray(v_raw, dtype=float).reshape(-1)
    if f.size != m or v.size != m:
        raise ValueError(
            f"evaluate got {m} individuals but returned {f.size} objective values and "
            f"{v.size} violations"
        )
    if np.any(np.isnan(f)):
        raise ValueError("evaluate returned NaN objective values")
    if np.any(np.isnan(v)) or np.any(v < 0.0):
        raise ValueError("evaluate returned violations that are negative or NaN")
    return f, v


class _Run:
    """What one run accumulates: evaluations, the best individual, the history.

    The best individual follows the result's rule: the feasible one with the lowest ``f``
    (the first one found on ties); while none was feasible, the one with the smallest
    violation, then the lowest ``f``.
    """

    def __init__(
        self, evaluate: Evaluate, callback: Callable[[GenerationStats], Any] | None
    ) -> None:
        self._evaluate = evaluate
        self._callback = callback
        self.evaluations = 0
        self.best_f: Any = np.inf
        self.best_v: Any = np.inf
        self.best_x: FloatArray | None = None
        self.found_feasible = False
        self.history: list[GenerationStats] = []
        self.best_scores: list[float] = []

    def evaluate(self, X: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Evaluate the batch ``X`` once, count it and keep its best individual."""
        f, v = _call_evaluate(self._evaluate, X)
        self.evaluations += X.shape[0]
        if self.best_x is None:
            self.best_x = X[0]
        self._record(X, f, v)
        return f, v

    def _record(self, X: FloatArray, fs: FloatArray, vs: FloatArray) -> None:
        feas = vs <= 0.0
        if np.any(feas):
            i = int(np.flatnonzero(feas)[np.argmin(fs[feas])])
            if not self.found_feasible or fs[i] < self.best_f:
                self.best_f, self.best_v, self.best_x = fs[i], 0.0, X[i].copy()
                self.found_feasible = True
        elif not self.found_feasible:
            i = int(np.lexsort((fs, vs))[0])
            if (vs[i], fs[i]) < (self.best_v, self.best_f):
                self.best_f, self.best_v, self.best_x = fs[i], vs[i], X[i].copy()

    def summarise(
        self, generation: int, population: FloatArray, f: FloatArray, v: FloatArray
    ) -> FloatArray:
        """Score a population, store its :class:`GenerationStats`, call the callback.

        Returns the penalty scores of ``population``.
        """
        scores = _penalty_scores(f, v)
        i = int(np.argmin(scores))
        stats = GenerationStats(
            generation=generation,
            best=float(scores[i]),
            mean=float(np.mean(scores)),
            feasible=int(np.count_nonzero(v <= 0.0)),
            evaluations=self.evaluations,
            best_x=_frozen(population[i]),
            population=_frozen(population),
            scores=_frozen(scores),
        )
        self.history.append(stats)
        self.best_scores.append(stats.best)
        if self._callback is not None:
            self._callback(stats)
        return scores

    def result(self, generations: int, stop_reason: str) -> GAResult:
        """The run's outcome after ``generations`` generations."""
        assert self.best_x is not None  # set by the first evaluate
        return GAResult(
            x=_frozen(self.best_x),
            fun=float(self.best_f),
            violation=float(self.best_v),
            feasible=self.found_feasible,
            generations=generations,
            evaluations=self.evaluations,
            stop_reason=stop_reason,
            history=tuple(self.history),
        )


def _stop_reason(generation: int, best_scores: list[float], options: GAOptions) -> str | None:
    """Why the run stops now, else None, tested in MATLAB's order: ``"max_generations"``, then
    ``"stall_generations"`` (no improvement in MaxStallGenerations), then ``"stall"`` (the
    average relative change is within FunctionTolerance)."""
    if generation >= options.max_generations:
        return "max_generations"
    if _stall_generations(best_scores, options.max_stall_generations):
        return "stall_generations"
    if _stalled(best_scores, options.max_stall_generations, options.function_tolerance):
        return "stall"
    return None


def _mutation_scale(
    options: GAOptions, generation: int, step: float, best_scores: list[float]
) -> tuple[float, float]:
    """``(step, scale)`` for producing ``generation``: the adaptive StepSize (carried from
    one generation to the next) and the mutation's standard deviation relative to the bounds."""
    if options.mutation == "adaptive":
        step = _adaptive_step(step, generation, best_scores)
        return step, float(np.sqrt(step))
    return step, _gaussian_scale(generation, options.max_generations)


def _offspring(
    population: FloatArray,
    scores: FloatArray,
    options: GAOptions,
    bounds: tuple[FloatArray, FloatArray],
    scale: float,
    rng: np.random.Generator,
) -> FloatArray:
    """The ``P - e`` children of one generation: crossover children, then mutation children.

    Rank scaling, stochastic uniform selection and a shuffle of the parent list; the first
    ``2 n_x`` parents pair up for crossover, the last ``n_m`` are mutated.
    """
    n_x, n_par = options.n_crossover, options.n_parents
    expectation = _rank_expectations(scores, n_par)
    parents = _select_stochastic_uniform(expectation, n_par, rng)
    parents = parents[rng.permutation(n_par)]
    xover = _crossover(
        options.crossover,
        population[parents[0 : 2 * n_x : 2]],
        population[parents[1 : 2 * n_x : 2]],
        rng,
    )
    mutants = _mutate(population[parents[2 * n_x :]], *bounds, scale, rng)
    return np.concatenate([xover, mutants], axis=0)


def ga_minimize(
    evaluate: Evaluate,
    lower: ArrayLike,
    upper: ArrayLike,
    options: GAOptions = _DEFAULT_OPTIONS,
    seed: int | np.random.Generator = 0,
    callback: Callable[[GenerationStats], Any] | None = None,
) -> GAResult:
    """Minimise a constrained function inside bounds with MATLAB ``ga`` semantics.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(X) -> (f, violation)``.  ``X`` has shape (m, n) and holds every new
        individual of one generation (a copy: it may be modified); ``f`` and ``violation``
        have shape (m,), with ``violation >= 0`` the summed constraint violation (0 =
        feasible).  Called once per generation: with ``population_size`` rows for
        generation 0, then with ``population_size - elite_count`` rows.  ``f`` may be
        ``inf`` but not NaN.
    lower, upper : array_like
        Bounds, shape (n,), finite, ``lower < upper``; scalars are accepted (n = 1, or
        broadcast against the other bound).
    options : GAOptions
        Algorithm options (defaults: 30 individuals, 20 generations, 5 elites).
    seed : int or numpy.random.Generator
        Seed of the single random generator used for everything random, or the generator
        itself (it is then advanced).  The same integer seed gives a bit-identical result.
    callback : callable, optional
        ``callback(stats)`` after every generation, generation 0 included (so it is called
        ``generations + 1`` times).

    Returns
    -------
    GAResult
        The best individual found, its objective and violation, and the history.

    Raises
    ------
    ValueError
        If the bounds are invalid, or ``evaluate`` returns arrays of the wrong size, NaN
        objectives or negative / NaN violations.

    Examples
    --------
    >>> res = ga_minimize(lambda X: (X[:, 0], np.maximum(0.0, 2.5 - X[:, 0])), 0.5, 10.0)
    >>> res.feasible, res.evaluations
    (True, 530)
    """
    if not isinstance(options, GAOptions):
        raise ValueError(f"options must be a GAOptions, got {type(options).__name__}")
    lo, hi = _bounds(lower, upper)
    rng = np.random.default_rng(seed)
    run = _Run(evaluate, callback)

    population = lo + rng.random((options.population_size, lo.size)) * (hi - lo)
    f, v = run.evaluate(population)
    scores = run.summarise(0, population, f, v)

    generation, step = 0, 1.0
    while (stop_reason := _stop_reason(generation, run.best_scores, options)) is None:
        generation += 1
        step, scale = _mutation_scale(options, generation, step, run.best_scores)
        children = _offspring(population, scores, options, (lo, hi), scale, rng)
        f_new, v_new = run.evaluate(children)
        elites = np.argsort(scores, kind="stable")[: options.elite_count]
        population = np.concatenate([population[elites], children], axis=0)
        f = np.concatenate([f[elites], f_new])
        v = np.concatenate([v[elites], v_new])
        scores = run.summarise(generation, population, f, v)
    return run.result(generation, stop_reason)
