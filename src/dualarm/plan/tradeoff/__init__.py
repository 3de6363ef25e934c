"""Trade-offs of time against energy, losses or jerk (DESIGN §14): the ε-constraint front
(:mod:`.front`, one fixed-duration search per point, :mod:`.fixed_duration`), Pareto dominance
and hypervolume (:mod:`.pareto`)."""

from dualarm.plan.tradeoff.front import Front, FrontPoint, tradeoff_front

__all__ = ["Front", "FrontPoint", "tradeoff_front"]
