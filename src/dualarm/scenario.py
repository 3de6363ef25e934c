"""Scenarios: the robot, object, task, controller, plant and optimizer settings of one study.

A scenario is a TOML file (every key: ``dualarm scenario show paper``) loaded into frozen
dataclasses. Built-in scenarios (``paper``, ``realistic``, ``uncertain``) ship as package data
and are addressed by name; any other argument is a path. Every mistake is a
:class:`~dualarm.errors.ScenarioError` naming the file, the key and the reason. The optional
``[uncertainty]`` section is parsed by :mod:`dualarm.uncertainty`.

The typed fields and the conversion of TOML tables into them are :mod:`dualarm.schema`'s.
Units: SI throughout (m, rad, s, kg, N, N m).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from dualarm.errors import ScenarioError
from dualarm.grasp_section import GraspParams, parse_grasp
from dualarm.schema import convert, convert_value, field_meta, plain, spec
from dualarm.uncertainty import UncertaintyParams, parse_uncertainty

BUILTIN_SCENARIOS = ("paper", "realistic", "uncertain")
LOAD_DISTRIBUTIONS = ("min_norm", "optimal")
GRASP_TOLERANCE = 0.01
"""How far a grasp point may lie off the object's boundary, as a fraction of its smaller side."""
MIN_STEPS = 20
"""Fewest simulation steps the shortest candidate duration (optimizer.duration_bounds) may span."""


@dataclass(frozen=True)
class ArmParams:
    """One planar 3R arm: geometry, inertia, grasp and the limits of Table 1."""

    base: tuple[float, ...] = spec("vec", 2)
    link_lengths: tuple[float, ...] = spec("vec", 3, check=">0")
    link_com: tuple[float, ...] = spec("vec", 3, check=">=0")
    link_masses: tuple[float, ...] = spec("vec", 3, check=">0")
    link_inertias: tuple[float, ...] = spec("vec", 3, check=">=0")
    rotor_inertias: tuple[float, ...] = spec("vec", 3, check=">=0")
    elbow: int = spec("int", check="sign")
    grasp_point: tuple[float, ...] = spec("vec", 2)
    grasp_angle: float = spec("float")
    joint_min: tuple[float, ...] = spec("vec", 3)
    joint_max: tuple[float, ...] = spec("vec", 3)
    velocity_max: tuple[float, ...] = spec("vec", 3, check=">0")
    torque_max: tuple[float, ...] = spec("vec", 3, check=">0")


@dataclass(frozen=True)
class ObjectParams:
    """The rigid carried object (eq. 3)."""

    mass: float = spec("float", check=">0")
    inertia: float = spec("float", check=">0")
    size: tuple[float, ...] = spec("vec", 2, check=">0")


@dataclass(frozen=True)
class TaskParams:
    """Start and goal object poses z = [x, y, θ] and optional boundary derivatives (eq. 15, 17)."""

    start: tuple[float, ...] = spec("vec", 3)
    goal: tuple[float, ...] = spec("vec", 3)
    start_velocity: tuple[float, ...] = spec("vec", 3, default=(0.0, 0.0, 0.0))
    goal_velocity: tuple[float, ...] = spec("vec", 3, default=(0.0, 0.0, 0.0))
    start_acceleration: tuple[float, ...] = spec("vec", 3, default=(0.0, 0.0, 0.0))
    goal_acceleration: tuple[float, ...] = spec("vec", 3, default=(0.0, 0.0, 0.0))


@dataclass(frozen=True)
class ControllerParams:
    """Gains of the hybrid position/force controller (eq. 5, 12) and its optional squeeze."""

    gamma: tuple[float, ...] = spec("vec", 3, check=">0")
    Ks: tuple[float, ...] = spec("vec", 6, check=">0")
    internal_force: tuple[float, ...] = spec("vec", 2, check=">=0", default=(0.0, 0.0))
    load_distribution: str = spec("str", choices=LOAD_DISTRIBUTIONS, default="min_norm")
    """``min_norm``: the paper's F^d = E⁺ F_z^d (eq. 8); ``optimal``: plus a planned internal
    wrench in null(E) that minimises the largest torque ratio (DESIGN §13)."""
    redistribute_feedback: bool = spec("bool", default=False)
    """With ``optimal`` and no ``[grasp]`` limits: at every control step the whole command
    (feed-forward and feedback) is redistributed by the internal wrench that minimises its
    largest torque ratio, so that the feedback also uses the spare joints (DESIGN §13)."""


@dataclass(frozen=True)
class PlantParams:
    """How the simulated robot differs from the controller's model (all default to ideal)."""

    object_mass_scale: float = spec("float", check=">0", default=1.0)
    link_mass_scale: float = spec("float", check=">0", default=1.0)
    initial_error: tuple[float, ...] = spec("vec", 3, default=(0.0, 0.0, 0.0))
    viscous_friction: tuple[float, ...] = spec("vec", 6, check=">=0", default=(0.0,) * 6)
    joint_angle_noise: float = spec("float", check=">=0", default=0.0)
    joint_velocity_noise: float = spec("float", check=">=0", default=0.0)
    noise_seed: int = spec("int", check=">=0", default=0)
    control_period: float = spec("float", check=">=0", default=0.0)
    torque_saturation: bool = spec("bool", default=False)

    @property
    def is_ideal(self) -> bool:
        """True when the plant is exactly the controller's model."""
        return self == PlantParams()

    @property
    def has_noise(self) -> bool:
        return self.joint_angle_noise > 0.0 or self.joint_velocity_noise > 0.0


@dataclass(frozen=True)
class SimulationParams:
    """Fixed-step integration settings."""

    dt: float = spec("float", check=">0", default=0.001)


@dataclass(frozen=True)
class OptimizerParams:
    """The paper's GA settings and the search interval for T_f."""

    population_size: int = spec("int", check=">0")
    max_generations: int = spec("int", check=">0")
    elite_count: int = spec("int", check=">=0")
    function_tolerance: float = spec("float", check=">=0")
    crossover: str = spec("str", choices=("scattered", "intermediate", "arithmetic"))
    duration_bounds: tuple[float, ...] = spec("vec", 2, check=">0")
    max_stall_generations: int = spec("int", check=">0", default=50)
    crossover_fraction: float = spec("float", check=">=0", default=0.8)


@dataclass(frozen=True)
class Scenario:
    """A complete study: two arms, the object, the task and every setting."""

    name: str
    gravity: float
    arms: tuple[ArmParams, ArmParams]
    object: ObjectParams
    task: TaskParams
    controller: ControllerParams
    plant: PlantParams
    simulation: SimulationParams
    optimizer: OptimizerParams
    uncertainty: UncertaintyParams | None = None
    grasp: GraspParams | None = None
    source: str = field(default="", compare=False)

    def replace(self, **sections: Any) -> Scenario:
        """A copy with whole sections or top-level values replaced, validated like a file."""
        new = dataclasses.replace(self, **sections)
        try:
            data = new.to_dict()
        except TypeError as exc:
            raise ScenarioError(self.source, "", f"invalid replacement: {exc}") from None
        return parse_scenario(data, self.source)

    def with_plant(self, plant: PlantParams) -> Scenario:
        """``replace(plant=plant)``, re-validating only [plant] and the checks that read it."""
        table = plain(dataclasses.asdict(plant))
        sc = dataclasses.replace(self, plant=convert(PlantParams, table, self.source, "plant"))
        _check_cross(sc, self.source)
        return sc

    def to_dict(self) -> dict[str, Any]:
        """The scenario as plain TOML-like data (every key of the schema)."""
        d = dataclasses.asdict(self)
        d.pop("source")
        d["arms"] = [dict(a) for a in d["arms"]]
        d.pop("uncertainty")  # its TOML form, not the dataclass's (or nothing)
        if self.uncertainty is not None:
            d["uncertainty"] = self.uncertainty.to_dict()
        d.pop("grasp")
        if self.grasp is not None:
            d["grasp"] = self.grasp.to_dict()
        return plain(d)


_SECTIONS = {
    "object": ObjectParams,
    "task": TaskParams,
    "controller": ControllerParams,
    "plant": PlantParams,
    "simulation": SimulationParams,
    "optimizer": OptimizerParams,
}


def _check_cross(sc: Scenario, src: str) -> None:
    """Checks that involve several keys."""
    for i, arm in enumerate(sc.arms):
        for j, (lo, hi) in enumerate(zip(arm.joint_min, arm.joint_max, strict=True)):
            if not lo < hi:
                why = f"joint {j + 1}: min {lo} must be below max {hi} (arms[{i}].joint_max)"
                raise ScenarioError(src, f"arms[{i}].joint_min", why)
        for j, (c, ln) in enumerate(zip(arm.link_com, arm.link_lengths, strict=True)):
            if c > ln:
                why = f"link {j + 1}: {c} lies beyond the link length {ln}"
                raise ScenarioError(src, f"arms[{i}].link_com", why)
    opt = sc.optimizer
    lo, hi = opt.duration_bounds
    if not lo < hi:
        raise ScenarioError(
            src, "optimizer.duration_bounds", f"lower bound {lo} must be below upper bound {hi}"
        )
    if opt.elite_count >= opt.population_size:
        why = f"must be below population_size ({opt.population_size}), got {opt.elite_count}"
        raise ScenarioError(src, "optimizer.elite_count", why)
    if opt.crossover_fraction > 1:
        raise ScenarioError(
            src, "optimizer.crossover_fraction", f"must be <= 1, got {opt.crossover_fraction}"
        )
    if sc.gravity < 0 or not math.isfinite(sc.gravity):
        raise ScenarioError(src, "gravity", f"must be a finite number >= 0, got {sc.gravity}")
    period, dt = sc.plant.control_period, sc.simulation.dt
    if period > 0:
        ratio = period / dt
        if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6 * ratio:
            why = f"must be a whole multiple of simulation.dt ({dt}), got {period}"
            raise ScenarioError(src, "plant.control_period", why)


def _check_grasp(sc: Scenario, src: str) -> None:
    """Each grasp point lies on the boundary of the object's box (``object.size``, centred)."""
    half = np.asarray(sc.object.size) / 2.0
    tol = GRASP_TOLERANCE * 2.0 * float(half.min())
    for i, arm in enumerate(sc.arms):
        p = np.abs(np.asarray(arm.grasp_point))
        if not (np.all(p <= half + tol) and np.any(np.abs(p - half) <= tol)):
            raise ScenarioError(
                src,
                f"arms[{i}].grasp_point",
                f"{list(arm.grasp_point)} is not on the boundary of the {sc.object.size[0]:g} x "
                f"{sc.object.size[1]:g} m object (object.size; faces at x = ±{half[0]:g}, "
                f"y = ±{half[1]:g} m, tolerance {tol:.3g} m)",
            )


def _check_steps(sc: Scenario, src: str) -> None:
    """The step dt is small against the shortest duration the optimizer may try."""
    dt, lo = sc.simulation.dt, sc.optimizer.duration_bounds[0]
    if dt > lo / MIN_STEPS:
        why = (
            f"{dt:g} s is too long for the shortest candidate duration {lo:g} s "
            f"(optimizer.duration_bounds): at most {lo / MIN_STEPS:.3g} s ({MIN_STEPS} steps)"
        )
        raise ScenarioError(src, "simulation.dt", why)


def parse_scenario(data: dict[str, Any], source: str = "") -> Scenario:
    """Validate TOML data (already parsed) and build a :class:`Scenario`."""
    top = {"name", "gravity", "arms", *list(_SECTIONS), "uncertainty", "grasp"}
    for key in data:
        if key not in top:
            raise ScenarioError(source, key, f"unknown key (known keys: {', '.join(sorted(top))})")
    for key in ("name", "gravity", "arms", *list(_SECTIONS)):
        if key not in data:
            raise ScenarioError(source, key, "missing key")
    name = data["name"]
    if not isinstance(name, str) or not name:
        raise ScenarioError(source, "name", f"expected a non-empty string, got {name!r}")
    gravity = convert_value(data["gravity"], field_meta("float", check=">=0"), source, "gravity")
    arms_raw = data["arms"]
    if not isinstance(arms_raw, list) or len(arms_raw) != 2:
        got = len(arms_raw) if isinstance(arms_raw, list) else type(arms_raw).__name__
        raise ScenarioError(source, "arms", f"expected exactly 2 [[arms]] tables, got {got}")
    arms = tuple(convert(ArmParams, a, source, f"arms[{i}]") for i, a in enumerate(arms_raw))
    sections = {k: convert(cls, data[k], source, k) for k, cls in _SECTIONS.items()}
    sc = Scenario(name=name, gravity=gravity, arms=arms, source=source, **sections)
    _check_cross(sc, source)
    _check_grasp(sc, source)
    _check_steps(sc, source)
    if "uncertainty" in data:  # optional (absent: None, old files stay valid)
        keys = {f.name: f.metadata for f in dataclasses.fields(PlantParams)}
        u = parse_uncertainty(data["uncertainty"], keys, source)
        sc = dataclasses.replace(sc, uncertainty=u)
    if "grasp" in data:  # optional (absent: the rigid grasp, no limits)
        sc = dataclasses.replace(sc, grasp=parse_grasp(data["grasp"], source))
    _check_redistribution(sc, source)
    return sc


def _check_redistribution(sc: Scenario, src: str) -> None:
    """``redistribute_feedback`` needs the optimal distribution and no grasp limits (the
    online minimax carries no grasp rows)."""
    c = sc.controller
    if not c.redistribute_feedback:
        return
    if c.load_distribution != "optimal":
        raise ScenarioError(
            src, "controller.redistribute_feedback", 'needs load_distribution = "optimal"'
        )
    if sc.grasp is not None:
        raise ScenarioError(
            src,
            "controller.redistribute_feedback",
            "is not available with [grasp] limits (the online redistribution has no grasp rows)",
        )


def load_scenario(name_or_path: str | Path = "paper") -> Scenario:
    """Load a built-in scenario by name (``paper``, ``realistic``, ``uncertain``) or a TOML file
    by path."""
    if isinstance(name_or_path, str) and name_or_path in BUILTIN_SCENARIOS:
        text = resources.files("dualarm").joinpath(f"scenarios/{name_or_path}.toml").read_text()
        source = name_or_path
    else:
        path = Path(name_or_path)
        source = str(path)
        if path.is_dir():
            raise ScenarioError(source, "", "is a directory, not a scenario file")
        if not path.is_file():
            known = ", ".join(BUILTIN_SCENARIOS)
            raise ScenarioError(source, "", f"no such file (built-in scenarios: {known})")
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError(source, "", f"cannot read file: {exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(source, "", f"invalid TOML: {exc}") from None
    return parse_scenario(data, source)


def as_scenario(scenario: Scenario | str | Path) -> Scenario:
    """``scenario`` itself, or the built-in scenario it names, or the TOML file at that path:
    what every public function that takes a scenario accepts (as the command line does)."""
    if isinstance(scenario, str | Path):
        return load_scenario(scenario)
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a Scenario, a name or a path, not {type(scenario)}")
    return scenario


def dumps_scenario(sc: Scenario) -> str:
    """The scenario as TOML text (written by tomli-w) that :func:`load_scenario` reads back to an
    equal scenario."""
    return tomli_w.dumps(sc.to_dict())


def as_array(values: tuple[float, ...]) -> np.ndarray:
    """A scenario vector as a float array."""
    return np.asarray(values, dtype=float)
