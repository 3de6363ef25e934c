"""A scenario's closed loop packed for the compiled kernels: the controller's and the plant's
model, their packed arrays (:mod:`~dualarm.sim.kernels.layout`), the run settings (sample period,
controller steps, start state) and the RK4 sub-steps from the loop's stiffness.

:class:`~dualarm.sim.simulate.ClosedLoop` is a PackedLoop that runs; the modules that help it
(the open loop, plant batches, recorded results) read a PackedLoop, so they need not know the
runner. Units: m, rad, s, kg, N, N m.
"""

from __future__ import annotations

import numpy as np

from dualarm.model.arm import SINGULAR_TOL
from dualarm.model.system import DualArmSystem
from dualarm.scenario import PlantParams, Scenario, as_array
from dualarm.sim.kernels.layout import pack_dynamics, pack_gains, pack_geometry
from dualarm.sim.kernels.stiffness import integration_substeps
from dualarm.sim.preflight import check_plant_start


def control_steps(plant: PlantParams, dt: float) -> int:
    """Integration steps per controller sample (0 = continuous control)."""
    if plant.control_period <= 0:
        return 0
    return max(1, round(plant.control_period / dt))


def friction(plant: PlantParams) -> np.ndarray:
    """(6,) viscous joint friction coefficients [N m s/rad]."""
    return as_array(plant.viscous_friction)


class PackedLoop:
    """The closed loop of ``scenario`` as the kernels read it; ``substeps`` overrides the RK4
    sub-steps per sample that its fastest mode gives (tests)."""

    def __init__(self, scenario: Scenario, *, substeps: int | None = None) -> None:
        self.scenario = scenario
        self.model = DualArmSystem(scenario)
        self.plant_model = DualArmSystem.plant(scenario)
        self.geo = pack_geometry(self.model)
        self.dyn_c = pack_dynamics(self.model)
        self.dyn_p = pack_dynamics(self.plant_model)
        p = scenario.plant
        self.fric = friction(p)
        c = scenario.controller
        self.gains = pack_gains(as_array(c.gamma), as_array(c.Ks), as_array(c.internal_force))
        self.distribution = c.load_distribution
        self.redistribute = bool(c.redistribute_feedback)
        self.grasp = scenario.grasp
        weight = scenario.object.mass * scenario.gravity
        self.grasp_options = (
            None if scenario.grasp is None else (*scenario.grasp.bounds(), max(weight, 1.0))
        )
        m = self.model
        self.lim = m.limits.packed()  # the kernels read the packed (4, 6) array
        self.dt = scenario.simulation.dt
        self.every = control_steps(p, self.dt)
        self.q_ref = m.start_configuration
        self.z_start = as_array(scenario.task.start) + as_array(p.initial_error)
        self.zd_start = as_array(scenario.task.start_velocity)
        check_plant_start(scenario, self.plant_model, self.z_start)
        # RK4 steps per sample period: from the closed loop's fastest mode along the path
        # (sim/kernels/stiffness.py); ``substeps`` overrides the choice (tests)
        args = (self.geo, self.dyn_c, self.dyn_p, self.fric, self.gains, SINGULAR_TOL)
        self.fastest_mode, auto = integration_substeps(
            args, scenario.task.start, scenario.task.goal, self.dt, self.every == 0, scenario.name
        )
        self.substeps = auto if substeps is None else int(substeps)
