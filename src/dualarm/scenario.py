"""Scenarios: the robot, object, task, controller, plant and optimizer settings of one study.

A scenario is a TOML file (every key: ``dualarm scenario show paper``) loaded into frozen
dataclasses. Built-in scenarios (``paper``, ``realistic``, ``uncertain``) ship as package data
and are addressed by name; any other argument is a path. Every mistake is a
:class:`~dualarm.errors.ScenarioError` naming the file, the key and the reason. The optional
``[uncertainty]`` section is parsed by :mod:`dualarm.uncertainty`.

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

from dualarm.errors import ScenarioError
from dualarm.uncertainty import UncertaintyParams, parse_uncertainty

BUILTIN_SCENARIOS = ("paper", "realistic", "uncertain")


def _spec(
    kind: str, n: int = 0, *, check: str = "", default: Any = dataclasses.MISSING, choices=()
):
    """Field metadata: kind in {float, int, str, bool, vec}; check in {'', '>0', '>=0', 'sign'}."""
    meta = {"kind": kind, "n": n, "check": check, "choices": tuple(choices)}
    if default is dataclasses.MISSING:
        return field(metadata=meta)
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class ArmParams:
    """One planar 3R arm: geometry, inertia, grasp and the limits of Table 1."""

    base: tuple[float, ...] = _spec("vec", 2)
    link_lengths: tuple[float, ...] = _spec("vec", 3, check=">0")
    link_com: tuple[float, ...] = _spec("vec", 3, check=">=0")
    link_masses: tuple[float, ...] = _spec("vec", 3, check=">0")
    link_inertias: tuple[float, ...] = _spec("vec", 3, check=">=0")
    rotor_inertias: tuple[float, ...] = _spec("vec", 3, check=">=0")
    elbow: int = _spec("int", check="sign")
    grasp_point: tuple[float, ...] = _spec("vec", 2)
    grasp_angle: float = _spec("float")
    joint_min: tuple[float, ...] = _spec("vec", 3)
    joint_max: tuple[float, ...] = _spec("vec", 3)
    velocity_max: tuple[float, ...] = _spec("vec", 3, check=">0")
    torque_max: tuple[float, ...] = _spec("vec", 3, check=">0")


@dataclass(frozen=True)
class ObjectParams:
    """The rigid carried object (eq. 3)."""

    mass: float = _spec("float", check=">0")
    inertia: float = _spec("float", check=">0")
    size: tuple[float, ...] = _spec("vec", 2, check=">0")


@dataclass(frozen=True)
class TaskParams:
    """Start and goal object poses z = [x, y, θ] and optional boundary derivatives (eq. 15, 17)."""

    start: tuple[float, ...] = _spec("vec", 3)
    goal: tuple[float, ...] = _spec("vec", 3)
    start_velocity: tuple[float, ...] = _spec("vec", 3, default=(0.0, 0.0, 0.0))
    goal_velocity: tuple[float, ...] = _spec("vec", 3, default=(0.0, 0.0, 0.0))
    start_acceleration: tuple[float, ...] = _spec("vec", 3, default=(0.0, 0.0, 0.0))
    goal_acceleration: tuple[float, ...] = _spec("vec", 3, default=(0.0, 0.0, 0.0))


@dataclass(frozen=True)
class ControllerParams:
    """Gains of the hybrid position/force controller (eq. 5, 12) and its optional squeeze."""

    gamma: tuple[float, ...] = _spec("vec", 3, check=">0")
    Ks: tuple[float, ...] = _spec("vec", 6, check=">0")
    internal_force: tuple[float, ...] = _spec("vec", 2, check=">=0", default=(0.0, 0.0))


@dataclass(frozen=True)
class PlantParams:
    """How the simulated robot differs from the controller's model (all default to ideal)."""

    object_mass_scale: float = _spec("float", check=">0", default=1.0)
    link_mass_scale: float = _spec("float", check=">0", default=1.0)
    initial_error: tuple[float, ...] = _spec("vec", 3, default=(0.0, 0.0, 0.0))
    viscous_friction: tuple[float, ...] = _spec("vec", 6, check=">=0", default=(0.0,) * 6)
    joint_angle_noise: float = _spec("float", check=">=0", default=0.0)
    joint_velocity_noise: float = _spec("float", check=">=0", default=0.0)
    noise_seed: int = _spec("int", check=">=0", default=0)
    control_period: float = _spec("float", check=">=0", default=0.0)
    torque_saturation: bool = _spec("bool", default=False)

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

    dt: float = _spec("float", check=">0", default=0.001)


@dataclass(frozen=True)
class OptimizerParams:
    """The paper's GA settings and the search interval for T_f."""

    population_size: int = _spec("int", check=">0")
    max_generations: int = _spec("int", check=">0")
    elite_count: int = _spec("int", check=">=0")
    function_tolerance: float = _spec("float", check=">=0")
    crossover: str = _spec("str", choices=("scattered", "intermediate", "arithmetic"))
    duration_bounds: tuple[float, ...] = _spec("vec", 2, check=">0")
    max_stall_generations: int = _spec("int", check=">0", default=50)
    crossover_fraction: float = _spec("float", check=">=0", default=0.8)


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
    source: str = field(default="", compare=False)

    def replace(self, **sections: Any) -> Scenario:
        """A copy with whole sections or top-level values replaced, validated like a file."""
        new = dataclasses.replace(self, **sections)
        try:
            data = new.to_dict()
        except TypeError as exc:
            raise ScenarioError(self.source, "", f"invalid replacement: {exc}") from None
        return parse_scenario(data, self.source)

    def to_dict(self) -> dict[str, Any]:
        """The scenario as plain TOML-like data (every key of the schema)."""
        d = dataclasses.asdict(self)
        d.pop("source")
        d["arms"] = [dict(a) for a in d["arms"]]
        d.pop("uncertainty")  # its TOML form, not the dataclass's (or nothing)
        if self.uncertainty is not None:
            d["uncertainty"] = self.uncertainty.to_dict()
        return _plain(d)


_SECTIONS = {
    "object": ObjectParams,
    "task": TaskParams,
    "controller": ControllerParams,
    "plant": PlantParams,
    "simulation": SimulationParams,
    "optimizer": OptimizerParams,
}


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _convert(cls: type, table: Any, src: str, prefix: str) -> Any:
    """Build dataclass ``cls`` from a TOML table, checking keys, types, lengths and ranges."""
    if not isinstance(table, dict):
        raise ScenarioError(src, prefix, f"must be a table, got {type(table).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key in table:
        if key not in fields:
            raise ScenarioError(
                src, f"{prefix}.{key}", f"unknown key (known keys: {', '.join(fields)})"
            )
    values: dict[str, Any] = {}
    for name, f in fields.items():
        key = f"{prefix}.{name}"
        if name not in table:
            if f.default is dataclasses.MISSING:
                raise ScenarioError(src, key, "missing key")
            values[name] = f.default
            continue
        values[name] = _convert_value(table[name], f.metadata, src, key)
    return cls(**values)


def _convert_value(v: Any, meta: Any, src: str, key: str) -> Any:
    kind, n, check = meta["kind"], meta["n"], meta["check"]
    if kind == "float":
        if not _is_number(v):
            raise ScenarioError(src, key, f"expected a number, got {v!r}")
        out: Any = float(v)
        items = [out]
    elif kind == "int":
        if not isinstance(v, int) or isinstance(v, bool):
            raise ScenarioError(src, key, f"expected an integer, got {v!r}")
        out = int(v)
        items = [out]
    elif kind == "bool":
        if not isinstance(v, bool):
            raise ScenarioError(src, key, f"expected true or false, got {v!r}")
        return v
    elif kind == "str":
        if not isinstance(v, str):
            raise ScenarioError(src, key, f"expected a string, got {v!r}")
        if meta["choices"] and v not in meta["choices"]:
            raise ScenarioError(src, key, f"must be one of {', '.join(meta['choices'])}, got {v!r}")
        return v
    else:  # vec
        if not isinstance(v, list) or not all(_is_number(x) for x in v):
            raise ScenarioError(src, key, f"expected a list of {n} numbers, got {v!r}")
        if len(v) != n:
            raise ScenarioError(src, key, f"expected {n} values, got {len(v)}")
        out = tuple(float(x) for x in v)
        items = list(out)
    for x in items:
        if not math.isfinite(x):
            raise ScenarioError(src, key, f"must be finite, got {x!r}")
        if check == ">0" and not x > 0:
            raise ScenarioError(src, key, f"must be > 0, got {x!r}")
        if check == ">=0" and not x >= 0:
            raise ScenarioError(src, key, f"must be >= 0, got {x!r}")
        if check == "sign" and x not in (-1, 1):
            raise ScenarioError(src, key, f"must be -1 or +1, got {x!r}")
    return out


def _check_cross(sc: Scenario, src: str) -> None:
    """Checks that involve several keys."""
    for i, arm in enumerate(sc.arms):
        for j, (lo, hi) in enumerate(zip(arm.joint_min, arm.joint_max, strict=True)):
            if not lo < hi:
                raise ScenarioError(
                    src,
                    f"arms[{i}].joint_min",
                    f"joint {j + 1}: min {lo} must be below max {hi} (arms[{i}].joint_max)",
                )
        for j, (c, ln) in enumerate(zip(arm.link_com, arm.link_lengths, strict=True)):
            if c > ln:
                raise ScenarioError(
                    src,
                    f"arms[{i}].link_com",
                    f"link {j + 1}: {c} lies beyond the link length {ln}",
                )
    opt = sc.optimizer
    lo, hi = opt.duration_bounds
    if not lo < hi:
        raise ScenarioError(
            src, "optimizer.duration_bounds", f"lower bound {lo} must be below upper bound {hi}"
        )
    if opt.elite_count >= opt.population_size:
        raise ScenarioError(
            src,
            "optimizer.elite_count",
            f"must be below population_size ({opt.population_size}), got {opt.elite_count}",
        )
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
            raise ScenarioError(
                src,
                "plant.control_period",
                f"must be a whole multiple of simulation.dt ({dt}), got {period}",
            )


def parse_scenario(data: dict[str, Any], source: str = "") -> Scenario:
    """Validate TOML data (already parsed) and build a :class:`Scenario`."""
    top = {"name", "gravity", "arms", *list(_SECTIONS), "uncertainty"}
    for key in data:
        if key not in top:
            raise ScenarioError(source, key, f"unknown key (known keys: {', '.join(sorted(top))})")
    for key in ("name", "gravity", "arms", *list(_SECTIONS)):
        if key not in data:
            raise ScenarioError(source, key, "missing key")
    name = data["name"]
    if not isinstance(name, str) or not name:
        raise ScenarioError(source, "name", f"expected a non-empty string, got {name!r}")
    gravity = _convert_value(
        data["gravity"], {"kind": "float", "n": 0, "check": ">=0"}, source, "gravity"
    )
    arms_raw = data["arms"]
    if not isinstance(arms_raw, list) or len(arms_raw) != 2:
        got = len(arms_raw) if isinstance(arms_raw, list) else type(arms_raw).__name__
        raise ScenarioError(source, "arms", f"expected exactly 2 [[arms]] tables, got {got}")
    arms = tuple(_convert(ArmParams, a, source, f"arms[{i}]") for i, a in enumerate(arms_raw))
    sections = {k: _convert(cls, data[k], source, k) for k, cls in _SECTIONS.items()}
    sc = Scenario(name=name, gravity=gravity, arms=arms, source=source, **sections)  # type: ignore[arg-type]
    _check_cross(sc, source)
    if "uncertainty" in data:  # optional (absent: None, old files stay valid)
        keys = {f.name: f.metadata for f in dataclasses.fields(PlantParams)}
        u = parse_uncertainty(data["uncertainty"], keys, source)
        sc = dataclasses.replace(sc, uncertainty=u)
    return sc


def load_scenario(name_or_path: str | Path = "paper") -> Scenario:
    """Load a built-in scenario by name (``paper``, ``realistic``, ``uncertain``) or a TOML file
    by path."""
    if isinstance(name_or_path, str) and name_or_path in BUILTIN_SCENARIOS:
        text = resources.files("dualarm").joinpath(f"scenarios/{name_or_path}.toml").read_text()
        source = name_or_path
    else:
        path = Path(name_or_path)
        source = str(path)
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


def dumps_scenario(sc: Scenario) -> str:
    """The scenario as TOML text that :func:`load_scenario` reads back to an equal scenario."""
    d = sc.to_dict()
    lines = [f"name = {_toml(d['name'])}", f"gravity = {_toml(d['gravity'])}"]
    for arm in d["arms"]:
        lines += ["", "[[arms]]"] + [f"{k} = {_toml(v)}" for k, v in arm.items()]
    for sec in _SECTIONS:
        lines += ["", f"[{sec}]"] + [f"{k} = {_toml(v)}" for k, v in d[sec].items()]
    if sc.uncertainty is not None:
        lines += ["", *sc.uncertainty.toml_lines()]
    return "\n".join(lines) + "\n"


def _toml(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return repr(v)


def as_array(values: tuple[float, ...]) -> np.ndarray:
    """A scenario vector as a float array."""
    return np.asarray(values, dtype=float)
