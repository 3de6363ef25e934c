"""Minimum-time planning with the controller in the loop (eq. 18-19), for every trajectory kind
of the registry :mod:`dualarm.plan.kinds`."""

from dualarm.plan.constraints import CONSTRAINTS, Binding, Margins, rollout_margins
from dualarm.plan.kinds import KINDS, Kind, get_kind
from dualarm.plan.optimize import METHODS, optimize, reference_for
from dualarm.plan.problem import DurationProblem, Evaluation
from dualarm.plan.result import PlanResult
from dualarm.plan.search import bisect, exact

__all__ = [
    "CONSTRAINTS",
    "KINDS",
    "METHODS",
    "Binding",
    "DurationProblem",
    "Evaluation",
    "Kind",
    "Margins",
    "PlanResult",
    "bisect",
    "exact",
    "get_kind",
    "optimize",
    "reference_for",
    "rollout_margins",
]
