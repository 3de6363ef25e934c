"""A seeded genetic algorithm that follows MATLAB's ``ga`` for bounded, constrained problems.

The planner in the paper this project reproduces searched over trajectory durations with
MATLAB's ``ga`` (Global Optimization Toolbox).  This module re-implements the parts of ``ga``
that such a run uses, so that results can be compared with the paper's in distribution (the
random streams, and the mutation operator, differ; see the end of this docstring).  It
depends on numpy only, and everything random is drawn from one
:func:`numpy.random.default_rng`, so the same seed gives a bit-identical result.

Semantics (MATLAB's defaults for a problem with bounds, with
``NonlinearConstraintAlgorithm='penalty'``; MATLAB's own default for nonlinear constraints is
the augmented-Lagrangian ``'auglag'``, which is not implemented):

* **Initial population** -- ``population_size`` individuals drawn uniformly in the bounds and
  evaluated as generation 0.
* **Constraint handling** -- MATLAB's ``'penalty'`` rule.  ``evaluate`` returns an objective
  ``f`` and a summed constraint violation ``v >= 0`` per individual.  A feasible individual
  (``v == 0``) scores ``f``; an infeasible one scores ``worst + v``, where ``worst`` is the
  largest ``f`` among the feasible individuals of the current population, or 0 if none is
  feasible.  Scores are recomputed for every population, since ``worst`` changes.
* **Offspring counts** -- with ``P = population_size``, ``e = elite_count`` and
  ``c = crossover_fraction``: ``n_x = round(c (P - e))`` crossover children (rounded half
  away from zero, as MATLAB's ``round``), ``n_m = P - e - n_x`` mutation children, and
  ``2 n_x + n_m`` parents.
* **Fitness scaling** -- ``fitscalingrank``: the individual of rank ``r`` (1 = lowest score;
  ties broken by position) gets an expectation proportional to ``1 / sqrt(r)``, normalised to
  sum to the number of parents.
* **Selection** -- ``selectionstochunif`` (stochastic universal sampling): one uniform start
  in ``[0, 1)`` and equally spaced pointers ``start + i`` on the cumulative expectations.  The
  parent list is then shuffled, as MATLAB's ``stepGA`` does.
* **Elitism** -- the ``e`` individuals with the lowest scores pass unchanged into the next
  generation and are *not* re-evaluated: they keep their ``f`` and ``v``.
* **Crossover** -- ``crossoverscattered`` (default): each child takes every gene from its first
  or its second parent with probability 1/2.  Children use consecutive parents
  ``(parents[0], parents[1]), (parents[2], parents[3]), ...`` from the first ``2 n_x``
  entries.  ``"intermediate"`` (``crossoverintermediate``, ratio 1: ``p1 + u (p2 - p1)`` with
  ``u`` uniform per gene) and ``"arithmetic"`` (``crossoverarithmetic``: ``a p1 + (1 - a) p2``
  with one uniform ``a`` per child) are available as extras; all three stay inside the bounds.
* **Mutation** -- for bounded problems MATLAB uses ``mutationadaptfeasible``, whose
  direction-and-step-size search is not reproduced here.  Two stand-ins, both bounded
  Gaussians.  ``mutation="gaussian"``: *a scale that shrinks with the generation*, the schedule
  of ``mutationgaussian`` with Scale 1 and Shrink 0.75, applied relative to the bounds.  When generation ``k`` is produced
  (``k = 1 .. max_generations``) each gene of a mutation parent gets a normal step of standard
  deviation ``(upper - lower) * (1 - 0.75 k / max_generations)``; a child that leaves the box is
  reflected once at the bound it crossed and finally clipped into ``[lower, upper]``.  The
  mutation parents are the last ``n_m`` entries of the parent list.
* **Adaptive mutation (the default, ``mutation="adaptive"``)** -- the same bounded Gaussian, with
  the step-size rule of ``mutationadaptfeasible`` instead of the fixed schedule: ``StepSize``
  is 1 for generations 1 and 2; before each later generation it is multiplied by 4 (at most
  1) if the best score of the last generation is lower than that of the one before, and
  divided by 4 (at least ``sqrt(eps)``) otherwise.  The standard deviation is
  ``sqrt(StepSize) (upper - lower)``, the length of a MADS poll step of mesh size
  ``StepSize``, which is what ``mutationadaptfeasible`` takes (its poll directions are not
  reproduced).  Because the step shrinks geometrically while the best stalls, this variant
  refines the optimum far more finely than the fixed schedule in the same budget.
* **Next population** -- ``[elites, crossover children, mutation children]``; the
  ``P - e`` new individuals are evaluated with **one** call of ``evaluate``.
* **Stopping** -- after generation ``max_generations`` (``stop_reason="max_generations"``), or
  when the stall test of MATLAB holds (``stop_reason="stall"``): once ``k >= S`` generations
  have been produced (``S = max_stall_generations``), stop if
  ``mean_{i=0..S-1} |best_{k-i} - best_{k-i-1}| / max(1, |best_k|) <= function_tolerance``,
  where ``best_j`` is the lowest score of generation ``j``.  The generation limit is tested
  first, as in MATLAB.
* **Evaluations** -- ``P + generations (P - e)`` in total.
* **Result** -- the feasible individual with the lowest ``f`` among all individuals ever
  evaluated (the first one found on ties); if none was ever feasible, the one with the smallest
  violation (then the lowest ``f``), with ``feasible=False``.

Differences from MATLAB that remain: the random streams differ (so runs match MATLAB in
distribution, not number for number), and the mutation operator is the stand-in above.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["GAOptions", "GAResult", "GenerationStats", "ga_minimize"]

FloatArray = NDArray[np.float64]
Evaluate = Callable[[FloatArray], tuple[ArrayLike, ArrayLike]]

_CROSSOVERS = ("scattered", "intermediate", "arithmetic")
_MUTATIONS = ("gaussian", "adaptive")
_SCALE = 1.0  # mutationgaussian Scale, relative to (upper - lower)
_SHRINK = 0.75  # mutationgaussian Shrink
_MIN_STEP = float(np.sqrt(np.finfo(float).eps))  # mutationadaptfeasible's smallest StepSize


def _is_int(value: object) -> bool:
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


@dataclass(frozen=True)
class GAOptions:
    """Options of :func:`ga_minimize`, named after MATLAB's ``optimoptions('ga', ...)``.

    Parameters
    ----------
    population_size : int
        ``PopulationSize``: individuals per generation (>= 1).
    max_generations : int
        ``MaxGenerations``: generations produced after the initial one (>= 1).
    elite_count : int
        ``EliteCount``: best individuals copied unchanged into the next generation
        (``0 <= elite_count < population_size``).
    crossover_fraction : float
        ``CrossoverFraction``: share of the non-elite children made by crossover, in [0, 1].
    function_tolerance : float
        ``FunctionTolerance`` of the stall test (>= 0).
    max_stall_generations : int
        ``MaxStallGenerations``: window of the stall test (>= 1).
    crossover : str
        ``"scattered"`` (MATLAB's default), ``"intermediate"`` or ``"arithmetic"``.
    mutation : str
        ``"adaptive"`` (default): the bounded Gaussian with the step-size rule of
        ``mutationadaptfeasible``; ``"gaussian"``: the same with the shrink schedule of
        ``mutationgaussian`` (see the module docstring).

    Raises
    ------
    ValueError
        If any option is out of range or of the wrong type.
    """

    population_size: int = 30
    max_generations: int = 20
    elite_count: int = 5
    crossover_fraction: float = 0.8
    function_tolerance: float = 1e-8
    max_stall_generations: int = 50
    crossover: str = "scattered"
    mutation: str = "adaptive"

    def __post_init__(self) -> None:
        for name in ("population_size", "max_generations", "max_stall_generations"):
            value = getattr(self, name)
            if not _is_int(value) or value < 1:
                raise ValueError(f"GAOptions.{name} must be an integer >= 1, got {value!r}")
        if not _is_int(self.elite_count) or self.elite_count < 0:
            raise ValueError(
                f"GAOptions.elite_count must be an integer >= 0, got {self.elite_count!r}"
            )
        if self.elite_count >= self.population_size:
            raise ValueError(
                f"GAOptions.elite_count ({self.elite_count}) must be smaller than "
                f"population_size ({self.population_size})"
            )
        fraction = self.crossover_fraction
        if isinstance(fraction, bool) or not isinstance(fraction, int | float | np.number):
            raise ValueError(f"GAOptions.crossover_fraction must be a number, got {fraction!r}")
        if not 0.0 <= float(fraction) <= 1.0:  # also rejects NaN
            raise ValueError(f"GAOptions.crossover_fraction must be in [0, 1], got {fraction!r}")
        tol = self.function_tolerance
        if isinstance(tol, bool) or not isinstance(tol, int | float | np.number):
            raise ValueError(f"GAOptions.function_tolerance must be a number, got {tol!r}")
        if not float(tol) >= 0.0:  # also rejects NaN
            raise ValueError(f"GAOptions.function_tolerance must be >= 0, got {tol!r}")
        if self.crossover not in _CROSSOVERS:
            raise ValueError(
                f"GAOptions.crossover must be one of {', '.join(_CROSSOVERS)}; "
                f"got {self.crossover!r}"
            )
        if self.mutation not in _MUTATIONS:
            raise ValueError(
                f"GAOptions.mutation must be one of {', '.join(_MUTATIONS)}; got {self.mutation!r}"
            )

    @property
    def n_crossover(self) -> int:
        """Crossover children per generation, ``round(c (P - e))`` (half away from zero)."""
        return int(np.floor(self.crossover_fraction * self.n_offspring + 0.5))

    @property
    def n_mutation(self) -> int:
        """Mutation children per generation, ``P - e - n_crossover``."""
        return self.n_offspring - self.n_crossover

    @property
    def n_offspring(self) -> int:
        """New (evaluated) individuals per generation, ``P - e``."""
        return self.population_size - self.elite_count

    @property
    def n_parents(self) -> int:
        """Parents selected per generation, ``2 n_crossover + n_mutation``."""
        return 2 * self.n_crossover + self.n_mutation


@dataclass(frozen=True)
class GenerationStats:
    """Summary of one generation, stored in :attr:`GAResult.history` and passed to callbacks.

    The best score never rises from one generation to the next, except at the first
    generation that contains a feasible individual (the penalty scores of infeasible
    individuals are measured against the feasible ones, see the module docstring).

    Attributes
    ----------
    generation : int
        0 for the initial population, then 1, 2, ...
    best : float
        Lowest penalty score in the population.
    mean : float
        Mean penalty score.
    feasible : int
        Number of feasible individuals (violation 0).
    evaluations : int
        Objective evaluations so far (cumulative).
    best_x : numpy.ndarray
        The individual with the lowest score, shape (n,) (read-only).
    population : numpy.ndarray
        The whole population, shape (P, n), elites first (read-only).
    scores : numpy.ndarray
        Penalty scores of ``population``, shape (P,) (read-only).
    """

    generation: int
    best: float
    mean: float
    feasible: int
    evaluations: int
    best_x: FloatArray
    population: FloatArray = field(repr=False)
    scores: FloatArray = field(repr=False)


@dataclass(frozen=True)
class GAResult:
    """Outcome of :func:`ga_minimize`.

    Attributes
    ----------
    x : numpy.ndarray
        Best feasible individual ever evaluated, shape (n,); if none was feasible, the one
        with the smallest violation.
    fun : float
        Objective value at ``x``.
    violation : float
        Summed constraint violation at ``x`` (0 when feasible).
    feasible : bool
        Whether ``x`` is feasible.
    generations : int
        Generations produced after the initial population.
    evaluations : int
        Objective evaluations in total, ``P + generations (P - e)``.
    stop_reason : str
        ``"max_generations"`` or ``"stall"``.
    history : tuple of GenerationStats
        One entry per generation, from generation 0.
    """

    x: FloatArray
    fun: float
    violation: float
    feasible: bool
    generations: int
    evaluations: int
    stop_reason: str
    history: tuple[GenerationStats, ...]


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


def _penalty_scores(f: FloatArray, violation: FloatArray) -> FloatArray:
    """Score a population with MATLAB's penalty rule.

    Parameters
    ----------
    f : numpy.ndarray
        Objective values, shape (m,).
    violation : numpy.ndarray
        Summed constraint violations (>= 0), shape (m,); 0 means feasible.

    Returns
    -------
    numpy.ndarray
        ``f`` where feasible; ``worst + violation`` elsewhere, with ``worst`` the largest
        feasible ``f`` in the population, or 0 if no individual is feasible.
    """
    f = np.asarray(f, dtype=float)
    violation = np.asarray(violation, dtype=float)
    feasible = violation <= 0.0
    worst = float(np.max(f[feasible])) if np.any(feasible) else 0.0
    return np.where(feasible, f, worst + violation)


def _rank_expectations(scores: FloatArray, n_parents: int) -> FloatArray:
    """``fitscalingrank``: expectation ~ 1/sqrt(rank), summing to ``n_parents``."""
    order = np.argsort(scores, kind="stable")
    expectation = np.empty(scores.size)
    expectation[order] = 1.0 / np.sqrt(np.arange(1, scores.size + 1))
    return expectation * (n_parents / expectation.sum())


def _select_stochastic_uniform(
    expectation: FloatArray, n_parents: int, rng: np.random.Generator
) -> NDArray[np.intp]:
    """``selectionstochunif``: one random start, ``n_parents`` equally spaced pointers."""
    wheel = np.cumsum(expectation)
    pointers = rng.random() + np.arange(n_parents)
    index = np.searchsorted(wheel, pointers, side="right")
    return np.minimum(index, expectation.size - 1)  # guards against round-off at the end


def _crossover(kind: str, p1: FloatArray, p2: FloatArray, rng: np.random.Generator) -> FloatArray:
    if kind == "scattered":
        return np.where(rng.random(p1.shape) < 0.5, p1, p2)
    if kind == "intermediate":
        return p1 + rng.random(p1.shape) * (p2 - p1)
    alpha = rng.random((p1.shape[0], 1))  # arithmetic
    return alpha * p1 + (1.0 - alpha) * p2


def _gaussian_scale(generation: int, max_generations: int) -> float:
    """``mutationgaussian``'s schedule: Scale 1 shrunk linearly by Shrink 0.75."""
    return _SCALE * (1.0 - _SHRINK * generation / max_generations)


def _adaptive_step(step: float, generation: int, best: list[float]) -> float:
    """``mutationadaptfeasible``'s StepSize rule for producing ``generation``.

    ``best`` holds the best scores of generations ``0 .. generation - 1``.
    """
    if generation <= 2:
        return 1.0
    if best[-1] < best[-2]:
        return min(1.0, 4.0 * step)
    return max(_MIN_STEP, step / 4.0)


def _mutate(
    parents: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    scale: float,
    rng: np.random.Generator,
) -> FloatArray:
    """Bounded Gaussian mutation: step ``scale (upper - lower) N(0, 1)``, reflected, clipped."""
    child = parents + (scale * (upper - lower)) * rng.standard_normal(parents.shape)
    child = np.where(child < lower, 2.0 * lower - child, child)
    child = np.where(child > upper, 2.0 * upper - child, child)
    return np.clip(child, lower, upper)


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


def _stalled(best: list[float], window: int, tolerance: float) -> bool:
    if len(best) - 1 < window:
        return False
    recent = np.asarray(best[-(window + 1) :])
    with np.errstate(invalid="ignore"):
        change = np.abs(np.diff(recent))
    change[recent[1:] == recent[:-1]] = 0.0  # inf to inf counts as no change
    return bool(np.mean(change) / max(1.0, abs(recent[-1])) <= tolerance)


def ga_minimize(
    evaluate: Evaluate,
    lower: ArrayLike,
    upper: ArrayLike,
    options: GAOptions = GAOptions(),  # frozen, hence safe as a default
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
    P, e = options.population_size, options.elite_count
    n_x, n_par = options.n_crossover, options.n_parents

    population = lo + rng.random((P, lo.size)) * (hi - lo)
    f, v = _call_evaluate(evaluate, population)
    evaluations = P

    best_f = np.inf
    best_v = np.inf
    best_x = population[0]
    found_feasible = False

    def record(X: FloatArray, fs: FloatArray, vs: FloatArray) -> None:
        nonlocal best_f, best_v, best_x, found_feasible
        feas = vs <= 0.0
        if np.any(feas):
            i = int(np.flatnonzero(feas)[np.argmin(fs[feas])])
            if not found_feasible or fs[i] < best_f:
                best_f, best_v, best_x, found_feasible = fs[i], 0.0, X[i].copy(), True
        elif not found_feasible:
            i = int(np.lexsort((fs, vs))[0])
            if (vs[i], fs[i]) < (best_v, best_f):
                best_f, best_v, best_x = fs[i], vs[i], X[i].copy()

    history: list[GenerationStats] = []
    best_scores: list[float] = []

    def summarise(
        generation: int, population: FloatArray, v: FloatArray, scores: FloatArray
    ) -> None:
        i = int(np.argmin(scores))
        stats = GenerationStats(
            generation=generation,
            best=float(scores[i]),
            mean=float(np.mean(scores)),
            feasible=int(np.count_nonzero(v <= 0.0)),
            evaluations=evaluations,
            best_x=_frozen(population[i]),
            population=_frozen(population),
            scores=_frozen(scores),
        )
        history.append(stats)
        best_scores.append(stats.best)
        if callback is not None:
            callback(stats)

    record(population, f, v)
    scores = _penalty_scores(f, v)
    summarise(0, population, v, scores)

    generation = 0
    step = 1.0
    stop_reason = "max_generations"
    while True:
        if generation >= options.max_generations:
            stop_reason = "max_generations"
            break
        if _stalled(best_scores, options.max_stall_generations, options.function_tolerance):
            stop_reason = "stall"
            break
        generation += 1

        expectation = _rank_expectations(scores, n_par)
        parents = _select_stochastic_uniform(expectation, n_par, rng)
        parents = parents[rng.permutation(n_par)]
        elites = np.argsort(scores, kind="stable")[:e]

        xover = _crossover(
            options.crossover,
            population[parents[0 : 2 * n_x : 2]],
            population[parents[1 : 2 * n_x : 2]],
            rng,
        )
        if options.mutation == "adaptive":
            step = _adaptive_step(step, generation, best_scores)
            scale = float(np.sqrt(step))
        else:
            scale = _gaussian_scale(generation, options.max_generations)
        mutants = _mutate(population[parents[2 * n_x :]], lo, hi, scale, rng)
        children = np.concatenate([xover, mutants], axis=0)
        f_new, v_new = _call_evaluate(evaluate, children)
        evaluations += children.shape[0]
        record(children, f_new, v_new)

        population = np.concatenate([population[elites], children], axis=0)
        f = np.concatenate([f[elites], f_new])
        v = np.concatenate([v[elites], v_new])
        scores = _penalty_scores(f, v)
        summarise(generation, population, v, scores)

    return GAResult(
        x=_frozen(best_x),
        fun=float(best_f),
        violation=float(best_v),
        feasible=found_feasible,
        generations=generation,
        evaluations=evaluations,
        stop_reason=stop_reason,
        history=tuple(history),
    )
