"""Units of the scenario keys a sweep's axes name, for axis labels (``object.mass [kg]``).

A column is a dotted key as :mod:`dualarm.study.sweep.axes` spells it (``arms[0].torque_max``,
``task.goal[1]``, ``uncertainty.samples``); its unit is the field's, by the field's name, with
the components of a mixed vector (``task.goal``: x, y in m, θ in rad) told apart by index.
Keys without a unit (scale factors, counts, switches) and unknown keys get no bracket.
"""

from __future__ import annotations

import re

UNITS: dict[str, str] = {
    "gravity": "m/s²",
    "base": "m",
    "link_lengths": "m",
    "link_com": "m",
    "link_masses": "kg",
    "link_inertias": "kg m²",
    "rotor_inertias": "kg m²",
    "grasp_point": "m",
    "grasp_angle": "rad",
    "joint_min": "rad",
    "joint_max": "rad",
    "velocity_max": "rad/s",
    "torque_max": "N m",
    "mass": "kg",
    "inertia": "kg m²",
    "size": "m",
    "gamma": "1/s",
    "Ks": "N m s/rad",
    "viscous_friction": "N m s/rad",
    "joint_angle_noise": "rad",
    "joint_velocity_noise": "rad/s",
    "control_period": "s",
    "dt": "s",
    "duration_bounds": "s",
    "normal_force": "N",
    "moment_max": "N m",
}
"""The unit of each scenario field with one (``dualarm scenario show`` comments)."""
POSE_UNITS = ("m", "m", "rad")
"""Object poses [x, y, θ]: ``task.start``, ``task.goal``, ``plant.initial_error``."""
POSE_FIELDS = ("start", "goal", "initial_error")
_COLUMN = re.compile(r"^(?:(?P<table>[a-z_]+)(?:\[\d\])?\.)?(?P<field>\w+)(?:\[(?P<index>\d+)\])?$")


def unit_of(column: str) -> str:
    """The unit of a sweep column ("" when it has none or is unknown)."""
    m = _COLUMN.match(column)
    if m is None or m["table"] == "uncertainty":
        return ""
    field, index = m["field"], m["index"]
    if field in POSE_FIELDS:
        if index is None:
            return "m, m, rad"
        return POSE_UNITS[int(index)] if int(index) < len(POSE_UNITS) else ""
    return UNITS.get(field, "")


def axis_label(column: str) -> str:
    """``column [unit]`` where the unit is known, else the column itself."""
    unit = unit_of(column)
    return f"{column} [{unit}]" if unit else column
