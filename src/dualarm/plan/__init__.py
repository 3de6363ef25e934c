"""Minimum-time planning with the controller in the loop (eq. 18-19), for every trajectory kind
of the registry :mod:`dualarm.plan.kinds.registry`."""

from dualarm.plan.kinds.registry import KINDS, Kind, get_kind
from dualarm.plan.optimize import METHODS, optimize, reference_for
from dualarm.plan.result import PlanResult, RobustSummary
from dualarm.plan.robust.montecarlo import MonteCarloResult, clopper_pearson, monte_carlo
from dualarm.plan.robust.plants import PlantMargins, PlantSet, plant_variants
from dualarm.plan.robust.scenario_approach import (
    RobustProblem,
    certified_epsilon,
    robust_plan,
    robust_search,
)
from dualarm.plan.search.duration_problem import DurationProblem, Evaluation
from dualarm.plan.search.duration_search import bisect, exact
from dualarm.sim import CONSTRAINTS, Binding, Margins, rollout_margins

__all__ = [
    "CONSTRAINTS",
    "KINDS",
    "METHODS",
    "Binding",
    "DurationProblem",
    "Evaluation",
    "Kind",
    "Margins",
    "MonteCarloResult",
    "PlanResult",
    "PlantMargins",
    "PlantSet",
    "RobustProblem",
    "RobustSummary",
    "bisect",
    "certified_epsilon",
    "clopper_pearson",
    "exact",
    "get_kind",
    "monte_carlo",
    "optimize",
    "plant_variants",
    "reference_for",
    "robust_plan",
    "robust_search",
    "rollout_margins",
]
