"""The operators of one GA generation, each a function of arrays (and the random generator).

Penalty scores, rank scaling, stochastic uniform selection, crossover, the two mutation
step-size rules, bounded Gaussian mutation and the stall test; the semantics are those of
MATLAB's ``ga`` as described in the :mod:`dualarm.plan.search.ga` docstring.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from dualarm.plan.search.ga.options import FloatArray

_SCALE = 1.0  # mutationgaussian Scale, relative to (upper - lower)
_SHRINK = 0.75  # mutationgaussian Shrink
_MIN_STEP = float(np.sqrt(np.finfo(float).eps))  # mutationadaptfeasible's smallest StepSize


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


def _stalled(best: list[float], window: int, tolerance: float) -> bool:
    """MATLAB's (R2014a+) function-tolerance test: with ``best[k]`` the best score of
    generation k (``best[0]`` the initial population) and Gen = len(best) - 1, once Gen > W
    (= ``window``), the total change of the best over the last W generations,
    |best[Gen-W+1] - best[Gen]| / (W max(1, |best[Gen]|)), is at most ``tolerance``."""
    gen = len(best) - 1
    if gen <= window:
        return False
    first, last = best[gen - window + 1], best[gen]
    if first == last:  # no change (inf to inf included)
        return True
    return bool(abs(first - last) / (window * max(1.0, abs(last))) <= tolerance)


def _stall_generations(best: list[float], window: int) -> bool:
    """MATLAB's stall-generations test: the best score has not improved (fallen below every
    earlier generation's best, generations counted from 1) for W = ``window`` generations."""
    gen = len(best) - 1
    if gen <= window:
        return False
    scores = np.asarray(best[1:], dtype=float)
    lowest = np.minimum.accumulate(scores)
    improved = np.flatnonzero(scores[1:] < lowest[:-1]) + 2  # generations that improved
    last = int(improved[-1]) if len(improved) else 1
    return gen - last >= window
