"""dualarm: minimum-time trajectories for a cooperating dual-arm robot, checked on the closed
loop of its own controller.

The curated public API (docs/architecture.md, "Public API"). The simulator and the planner load on first use, so
that ``import dualarm`` stays light.
"""

from typing import Any

from dualarm.errors import (
    DualArmError,
    InfeasibleError,
    OutputError,
    ScenarioError,
    SimulationError,
    UnreachableError,
)
from dualarm.model import DualArmSystem
from dualarm.scenario import Scenario, as_scenario, load_scenario
from dualarm.trajectory import (
    Trajectory,
    polynomial_trajectory,
    reference_trajectory,
    task_trajectory,
)
from dualarm.version import __version__

_LAZY = {
    "simulate": "dualarm.sim.simulate",
    "simulate_batch": "dualarm.sim.simulate",
    "Rollout": "dualarm.sim.simulate",
    "RobotPlan": "dualarm.sim.robot_plan",
    "robot_plan": "dualarm.sim.robot_plan",
    "optimize": "dualarm.plan.optimize",
    "PlanResult": "dualarm.plan.result",
    "time_optimal_bound": "dualarm.plan.path.toppra_bound",
    "PlantSet": "dualarm.plan.robust.plants",
    "plant_variants": "dualarm.plan.robust.plants",
    "monte_carlo": "dualarm.plan.robust.montecarlo",
    "sweep": "dualarm.study.sweep.run",
    "SweepResult": "dualarm.study.sweep.run",
}

__all__ = [
    "DualArmError",
    "DualArmSystem",
    "InfeasibleError",
    "OutputError",
    "PlanResult",
    "PlantSet",
    "RobotPlan",
    "Rollout",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "SweepResult",
    "Trajectory",
    "UnreachableError",
    "__version__",
    "as_scenario",
    "load_scenario",
    "monte_carlo",
    "optimize",
    "plant_variants",
    "polynomial_trajectory",
    "reference_trajectory",
    "robot_plan",
    "simulate",
    "simulate_batch",
    "sweep",
    "task_trajectory",
    "time_optimal_bound",
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'dualarm' has no attribute {name!r}")
