"""Planning to a fraction of the limits (``--torque-scale``, ``--velocity-scale``).

The semantics: a plan made with scaled limits is a plan of the scenario whose torque limits
(every joint of both arms) are ``torque`` x ``torque_max`` and whose velocity limits are
``velocity`` x ``velocity_max``; nothing else changes (the actuator of a plant with
``torque_saturation`` then clips at the scaled limit too: the plan is made for that robot).
The answer is then run once more, on the closed loop of the scenario with its full limits,
and reported against both: its margins at the scaled limits (what it was planned to) and at
the full ones (the headroom the scale left, e.g. 5 % of the torque for 0.95).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from dualarm.errors import DualArmError
from dualarm.scenario import Scenario
from dualarm.trajectory.trajectory import Trajectory


def check_scale(flag: str, value: float) -> float:
    """``value`` when it is a fraction in (0, 1]; DualArmError naming ``flag`` otherwise."""
    if not (isinstance(value, int | float) and math.isfinite(value) and 0 < value <= 1):
        raise DualArmError(f"{flag} must be a fraction in (0, 1] of the limits, got {value}")
    return float(value)


def scaled_scenario(scenario: Scenario, torque: float = 1.0, velocity: float = 1.0) -> Scenario:
    """The scenario with ``torque`` x its torque limits and ``velocity`` x its velocity
    limits (both arms), validated like a file; the scenario itself when both are 1."""
    torque = check_scale("torque scale", torque)
    velocity = check_scale("velocity scale", velocity)
    if torque == 1.0 and velocity == 1.0:
        return scenario
    arms = tuple(
        dataclasses.replace(
            a,
            torque_max=tuple(torque * t for t in a.torque_max),
            velocity_max=tuple(velocity * v for v in a.velocity_max),
        )
        for a in scenario.arms
    )
    return scenario.replace(arms=arms)


def full_limits_check(full: Scenario, reference: Trajectory) -> dict[str, Any]:
    """The reference on the closed loop of ``full`` (the scenario with its full limits): its
    margins by constraint kind, feasibility and binding constraint (the JSON's
    ``full_limits``)."""
    from dualarm.sim import simulate

    ro = simulate(full, reference)
    m = ro.margins
    return {
        "margins": m.by_kind,
        "feasible": bool(ro.feasible),
        "binding": m.binding.to_dict() if m.completed and m.binding else None,
        "binding_text": m.binding.describe() if m.completed and m.binding else ro.status,
    }


def limits_scale_dict(torque: float, velocity: float) -> dict[str, float]:
    """The JSON's ``limits_scale``: the fractions of the limits the plan was made to."""
    return {"torque": float(torque), "velocity": float(velocity)}
