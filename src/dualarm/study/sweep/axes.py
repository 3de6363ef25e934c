"""The axes of a sweep: dotted keys into the scenario schema (``dualarm scenario show``, README "Sweeps") and their
values.

A key is ``gravity`` or ``<table>.<field>`` (``object.mass``, ``task.goal``,
``controller.Ks``, ``plant.object_mass_scale``, ...). Arm keys spell the arm as the scenario's
own error messages do: ``arms.torque_max`` writes both arms, ``arms[0].torque_max`` only arm 1
(the left arm), ``arms[1].torque_max`` only arm 2. A vector key takes per value the whole vector
(a list of its length) or one number for every component; with ``index`` one number for that
component. ``values`` lists the values; ``linspace = [start, stop, count]`` and ``logspace``
(the same, geometrically spaced: the end points are values, not exponents) make numbers.

``uncertainty.<key>`` axes write the scenario's ``[uncertainty]`` section (a robust sweep,
``plan.robust = true``, plans each case against its own set): ``uncertainty.samples``,
``validation``, ``seed`` take integers, ``uncertainty.confidence`` numbers, and a plant key
(``uncertainty.initial_error``, ``uncertainty.object_mass_scale``, ...) takes whole
distributions, ``values = [{ uniform = [0.9, 1.1] }, ...]``, checked by the scenario when the
case is resolved (a base scenario without the section gets one holding only the axis's key).

Only the type of a value is checked here (a mistake in the spec, ScenarioError naming the spec
and the key); its range is the case's business (a mass <= 0 makes an invalid case, not a bad
spec). Units: those of the scenario (SI).
"""

from __future__ import annotations

import dataclasses
import math
import typing
from dataclasses import dataclass
from typing import Any

import numpy as np

from dualarm.errors import ScenarioError
from dualarm.scenario import ArmParams, PlantParams, Scenario
from dualarm.schema import is_number
from dualarm.uncertainty import SETTINGS as UNCERTAINTY_SETTINGS

AXIS_KEYS = ("key", "index", "values", "linspace", "logspace")
_GENERATORS = ("values", "linspace", "logspace")


@dataclass(frozen=True)
class Axis:
    """One axis: where it writes into the scenario and its values (in spec order).

    ``arms``: the arm indices (0, 1) it writes for an ``arms`` key, () otherwise; ``section``:
    the scenario table (``object``, ``task``, ...; "" for a top-level key, ``arms`` for arms);
    ``kind`` and ``n``: the field's type in the scenario schema.
    """

    key: str
    index: int | None
    values: tuple[Any, ...]
    section: str
    field: str
    arms: tuple[int, ...]
    kind: str
    n: int

    @property
    def column(self) -> str:
        """The column name in the results table: ``object.mass``, ``task.goal[0]``."""
        return self.key if self.index is None else f"{self.key}[{self.index}]"

    @property
    def atoms(self) -> set[tuple[Any, ...]]:
        """The scenario entries this axis writes (to find axes that overlap)."""
        comps = range(max(self.n, 1)) if self.index is None else (self.index,)
        arms = self.arms or (None,)
        return {(self.section, a, self.field, c) for a in arms for c in comps}

    def apply(self, data: dict[str, Any], value: Any) -> None:
        """Write ``value`` into scenario data ``data`` (the form of ``Scenario.to_dict``)."""
        if self.arms:
            tables = [data["arms"][i] for i in self.arms]
        elif self.section == "uncertainty":
            tables = [data.setdefault("uncertainty", {})]
        else:
            tables = [data[self.section]] if self.section else [data]
        for table in tables:
            if self.index is not None:
                vec = list(table[self.field])
                vec[self.index] = value
                table[self.field] = vec
            elif self.kind == "vec" and not isinstance(value, list):
                table[self.field] = [value] * self.n
            else:
                table[self.field] = value


def _sections() -> dict[str, Any]:
    """The scenario's tables by name (``object``, ``task``, ...), from its type hints."""
    hints = typing.get_type_hints(Scenario)
    return {k: v for k, v in hints.items() if dataclasses.is_dataclass(v)}


def _field_of(key: str, src: str, where: str) -> tuple[str, str, tuple[int, ...], dict[str, Any]]:
    """(section, field, arms, metadata) of a dotted scenario key."""
    arms: tuple[int, ...] = ()
    sections = _sections()
    head, _, rest = key.partition(".")
    if key == "gravity":
        return "", "gravity", (), {"kind": "float", "n": 0}
    if head == "uncertainty":
        return "uncertainty", rest, (), _uncertainty_meta(key, rest, src, where)
    if head == "arms" or head in ("arms[0]", "arms[1]"):
        arms = (0, 1) if head == "arms" else (int(head[5]),)
        cls: type = ArmParams
        section = "arms"
    elif head in sections:
        cls, section = sections[head], head
    else:
        known = ", ".join(["gravity", "arms", "arms[0]", "arms[1]", *sections])
        raise ScenarioError(src, where, f"unknown key {key!r} (known tables: {known})")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    if rest not in fields:
        raise ScenarioError(
            src, where, f"unknown key {key!r} (known keys of {head}: {', '.join(fields)})"
        )
    return section, rest, arms, dict(fields[rest].metadata)


def _uncertainty_meta(key: str, name: str, src: str, where: str) -> dict[str, Any]:
    """The type of an ``uncertainty.<name>`` axis: a setting's, or "dist" (a distribution
    table) for a plant key that may carry one."""
    if name in UNCERTAINTY_SETTINGS:
        return {"kind": "float" if name == "confidence" else "int", "n": 0}
    plant = {f.name: f.metadata for f in dataclasses.fields(PlantParams)}
    random = [k for k, m in plant.items() if m.get("kind") in ("float", "vec")]
    if name not in random:
        known = ", ".join([*UNCERTAINTY_SETTINGS, *random])
        raise ScenarioError(src, where, f"unknown key {key!r} (known keys of uncertainty: {known})")
    return {"kind": "dist", "n": 0}


def parse_axis(t: Any, src: str, where: str) -> Axis:
    """One [[axes]] table (``where``: its place in the spec, e.g. ``axes[0]``)."""
    if not isinstance(t, dict):
        raise ScenarioError(src, where, f"must be an [[axes]] table, got {t!r}")
    for k in t:
        if k not in AXIS_KEYS:
            raise ScenarioError(
                src, f"{where}.{k}", f"unknown key (known keys: {', '.join(AXIS_KEYS)})"
            )
    key = t.get("key")
    if not isinstance(key, str) or not key:
        raise ScenarioError(src, f"{where}.key", f"expected a dotted scenario key, got {key!r}")
    section, name, arms, meta = _field_of(key, src, f"{where}.key")
    kind, n = meta["kind"], meta["n"]
    index = t.get("index")
    label = key
    if index is not None:
        if kind != "vec":
            raise ScenarioError(src, f"{where}.index", f"{key} is not a vector: no index")
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < n:
            raise ScenarioError(
                src, f"{where}.index", f"{key} has {n} components: index 0..{n - 1}, got {index!r}"
            )
        label = f"{key}[{index}]"
    given = [g for g in _GENERATORS if g in t]
    if len(given) != 1:
        raise ScenarioError(
            src, where, f"{label}: give exactly one of values, linspace, logspace (got {given})"
        )
    gen = given[0]
    if gen == "values":
        raw = t["values"]
        if not isinstance(raw, list):
            raise ScenarioError(src, f"{where}.values", f"{label}: expected a list, got {raw!r}")
    else:
        raw = _spaced(t[gen], gen, src, f"{where}.{gen}", label)
    if not raw:
        raise ScenarioError(src, f"{where}.{gen}", f"{label}: the axis is empty")
    if gen != "values" and kind not in ("float", "vec"):
        raise ScenarioError(src, f"{where}.{gen}", f"{label} takes {kind} values: use values")
    scalar = kind != "vec" or index is not None
    values = tuple(_value(v, kind, n, scalar, src, f"{where}.{gen}", label) for v in raw)
    return Axis(key, index, values, section, name, arms, kind, n)


def _spaced(v: Any, gen: str, src: str, where: str, label: str) -> list[float]:
    ok = isinstance(v, list) and len(v) == 3 and all(is_number(x) for x in v[:2])
    if not ok or not isinstance(v[2], int) or isinstance(v[2], bool) or v[2] < 0:
        raise ScenarioError(src, where, f"{label}: expected [start, stop, count], got {v!r}")
    start, stop, count = float(v[0]), float(v[1]), int(v[2])
    if gen == "logspace":
        if not (start > 0 and stop > 0):
            raise ScenarioError(
                src, where, f"{label}: logspace needs start and stop > 0, got {v!r}"
            )
        return [float(x) for x in np.geomspace(start, stop, count)] if count else []
    return [float(x) for x in np.linspace(start, stop, count)]


def _value(v: Any, kind: str, n: int, scalar: bool, src: str, where: str, label: str) -> Any:
    """One axis value checked against the field's type (ranges are the case's business)."""
    bad = f"{label}: a value of the wrong type: "
    if kind in ("float", "vec") and scalar:
        if not is_number(v) or not math.isfinite(v):
            raise ScenarioError(src, where, bad + f"expected a number, got {v!r}")
        return float(v)
    if kind == "vec":
        if is_number(v) and math.isfinite(v):
            return float(v)
        if not isinstance(v, list) or not all(is_number(x) and math.isfinite(x) for x in v):
            raise ScenarioError(src, where, bad + f"expected a number or {n} numbers, got {v!r}")
        if len(v) != n:
            raise ScenarioError(src, where, f"{label}: expected {n} values, got {len(v)} in {v}")
        return [float(x) for x in v]
    if kind == "int" and (not isinstance(v, int) or isinstance(v, bool)):
        raise ScenarioError(src, where, bad + f"expected an integer, got {v!r}")
    if kind == "bool" and not isinstance(v, bool):
        raise ScenarioError(src, where, bad + f"expected true or false, got {v!r}")
    if kind == "str" and not isinstance(v, str):
        raise ScenarioError(src, where, bad + f"expected a string, got {v!r}")
    if kind == "dist" and not isinstance(v, dict):
        raise ScenarioError(
            src, where, bad + f"expected a distribution table ({{ uniform = [lo, hi] }}), got {v!r}"
        )
    return v


def check_overlaps(axes: tuple[Axis, ...], src: str) -> None:
    for i, a in enumerate(axes):
        for j in range(i):
            if a.atoms & axes[j].atoms:
                raise ScenarioError(
                    src,
                    f"axes[{i}].key",
                    f"{a.column} overlaps axes[{j}] ({axes[j].column}): each scenario value "
                    "may vary on one axis only",
                )
