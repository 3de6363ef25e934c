"""dualarm: minimum-time trajectories for a cooperating dual-arm robot, checked on the closed loop."""

from dualarm.errors import (
    DualArmError,
    InfeasibleError,
    OutputError,
    ScenarioError,
    SimulationError,
    UnreachableError,
)
from dualarm.model import DualArmSystem
from dualarm.scenario import Scenario, load_scenario

__version__ = "0.1.0"

__all__ = [
    "DualArmError",
    "DualArmSystem",
    "InfeasibleError",
    "OutputError",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "UnreachableError",
    "__version__",
    "load_scenario",
]
