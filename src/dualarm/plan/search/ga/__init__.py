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
* **Stopping** -- MATLAB's rules (R2014a and later, ``StallTest = 'totalChange'``), tested
  after each generation in this order, with ``best_j`` the lowest score of generation ``j``
  (``best_0`` the initial population), ``k`` the generations produced and
  ``W = max_stall_generations``: the generation limit ``k >= max_generations``
  (``stop_reason="max_generations"``); from ``k = W + 1`` on, the stall-generations rule: the
  best has not improved (fallen below every earlier generation's best, counted from
  generation 1) for ``W`` generations (``"stall_generations"``, MATLAB's exit flag 3); and the
  function tolerance: over the window of the last ``W`` generations,
  ``|best_{k-W+1} - best_k| / (W max(1, |best_k|)) <= function_tolerance`` (``"stall"``,
  exit flag 1).  With the paper's settings (20 generations, ``W = 50``) neither stall rule
  can fire: every run has 20 generations.
* **Evaluations** -- ``P + generations (P - e)`` in total.
* **Result** -- the feasible individual with the lowest ``f`` among all individuals ever
  evaluated (the first one found on ties); if none was ever feasible, the one with the smallest
  violation (then the lowest ``f``), with ``feasible=False``.

Differences from MATLAB that remain: the random streams differ (so runs match MATLAB in
distribution, not number for number), and the mutation operator is the stand-in above.

Layout: :mod:`~dualarm.plan.search.ga.options` (:class:`GAOptions`, :class:`GenerationStats`,
:class:`GAResult`), :mod:`~dualarm.plan.search.ga.operators` (the operators of one generation) and
:mod:`~dualarm.plan.search.ga.engine` (:func:`ga_minimize`, the generation loop).
"""

# The operators below are internal; they stay importable from here for the tests.
from dualarm.plan.search.ga.engine import ga_minimize
from dualarm.plan.search.ga.operators import (
    _penalty_scores as _penalty_scores,
)
from dualarm.plan.search.ga.operators import (
    _rank_expectations as _rank_expectations,
)
from dualarm.plan.search.ga.operators import (
    _select_stochastic_uniform as _select_stochastic_uniform,
)
from dualarm.plan.search.ga.options import GAOptions, GAResult, GenerationStats

__all__ = ["GAOptions", "GAResult", "GenerationStats", "ga_minimize"]
