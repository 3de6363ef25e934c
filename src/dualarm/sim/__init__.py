"""The closed loop (eq. 5-12 driving the plant): the public names the planner, the study and
users rely on. Everything else in ``dualarm.sim`` (the compiled kernels, their packed layout) is
internal to this layer (docs/architecture.md)."""

from dualarm.sim.constraints import (
    CONSTRAINTS,
    FAILURE_PENALTY,
    Binding,
    Margins,
    margins_of,
)
from dualarm.sim.kernels import DIVERGED, OK, SINGULAR, STATUS_TEXT, VIOLATION, WORKSPACE
from dualarm.sim.measures import OBJECTIVES, Measures, measures_from_arrays
from dualarm.sim.plant_batch import PlantBatch
from dualarm.sim.robot_plan import RobotPlan, plan_times, robot_plan
from dualarm.sim.rollout_data import BatchMargins, Rollout, rollout_margins, rollout_measures
from dualarm.sim.simulate import (
    ClosedLoop,
    shared_loop,
    simulate,
    simulate_batch,
)
from dualarm.sim.warm_up import warm_up

__all__ = [
    "CONSTRAINTS",
    "DIVERGED",
    "FAILURE_PENALTY",
    "OBJECTIVES",
    "OK",
    "SINGULAR",
    "STATUS_TEXT",
    "VIOLATION",
    "WORKSPACE",
    "BatchMargins",
    "Binding",
    "ClosedLoop",
    "Margins",
    "Measures",
    "PlantBatch",
    "RobotPlan",
    "Rollout",
    "margins_of",
    "measures_from_arrays",
    "plan_times",
    "robot_plan",
    "rollout_margins",
    "rollout_measures",
    "shared_loop",
    "simulate",
    "simulate_batch",
    "warm_up",
]
