"""Options and results of :func:`dualarm.plan.search.ga.ga_minimize` (see the package docstring)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

__all__ = ["FloatArray", "GAOptions", "GAResult", "GenerationStats"]

FloatArray = NDArray[np.float64]

_CROSSOVERS = ("scattered", "intermediate", "arithmetic")
_MUTATIONS = ("gaussian", "adaptive")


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
        ``"max_generations"``, ``"stall_generations"`` or ``"stall"``.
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
