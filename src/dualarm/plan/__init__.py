"""Minimum-time planning with the controller in the loop (eq. 18-19)."""

from dualarm.plan.constraints import CONSTRAINTS, Binding, Margins, rollout_margins
from dualarm.plan.optimize import METHODS, optimize
from dualarm.plan.problem import DurationProblem, Evaluation
from dualarm.plan.result import PlanResult
from dualarm.plan.search import bisect, exact

__all__ = [
    "CONSTRAINTS",
    "METHODS",
    "Binding",
    "DurationProblem",
    "Evaluation",
    "Margins",
    "PlanResult",
    "bisect",
    "exact",
    "optimize",
    "rollout_margins",
]
