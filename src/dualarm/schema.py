"""The one validation mechanism of dualarm's input files: the scenario's sections (declared in
:mod:`dualarm.scenario` and :mod:`dualarm.grasp_section`), its ``[uncertainty]`` section
(:mod:`dualarm.uncertainty`) and sweep specs (:mod:`dualarm.study.sweep.spec`).

Each dataclass field of a section carries its metadata (``spec``: kind, length, range,
choices), and :func:`convert` builds the frozen dataclass from a TOML table, checking keys,
types, lengths and ranges; :func:`convert_value` checks one value against such metadata
(:func:`field_meta` builds it for a value outside a dataclass), :func:`check_table`,
:func:`check_keys` and :func:`check_range` are the pieces the hand-shaped tables (a
distribution, a sweep's plan) use. Every mistake is a one-line
:class:`~dualarm.errors.ScenarioError` naming the file, the key path and what is wrong. It
knows no section. Units: those of the keys.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Iterable
from dataclasses import field
from typing import Any

from dualarm.errors import ScenarioError

KINDS = ("float", "int", "str", "bool", "vec")
CHECKS = ("", ">0", ">=0", "sign")


def field_meta(
    kind: str, n: int = 0, check: str = "", choices: Iterable[str] = ()
) -> dict[str, Any]:
    """The metadata of one value: kind in :data:`KINDS`, ``n`` the length of a vec, check in
    :data:`CHECKS`, ``choices`` the strings a str may be."""
    if kind not in KINDS or check not in CHECKS:
        raise ValueError(f"bad field metadata: kind {kind!r}, check {check!r}")
    return {"kind": kind, "n": n, "check": check, "choices": tuple(choices)}


def spec(
    kind: str,
    n: int = 0,
    *,
    check: str = "",
    default: Any = dataclasses.MISSING,
    choices: Iterable[str] = (),
) -> Any:
    """A dataclass field with :func:`field_meta` metadata (and ``default`` when given)."""
    m = field_meta(kind, n, check, choices)
    if default is dataclasses.MISSING:
        return field(metadata=m)
    return field(default=default, metadata=m)


def plain(value: Any) -> Any:
    """Plain TOML-like data: dicts and lists all the way down (tuples become lists)."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return value


def is_number(v: Any) -> bool:
    """A real number: an int or a float (numpy's included), not a bool."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def check_table(v: Any, src: str, key: str, header: str = "") -> dict[str, Any]:
    """``v`` when it is a table; ScenarioError otherwise (``header``: how the file writes it,
    e.g. ``[plan]``, shown in the message)."""
    if not isinstance(v, dict):
        shown = f" {header}" if header else ""
        raise ScenarioError(src, key, f"must be a table{shown}, got {type(v).__name__}")
    return v


def check_keys(table: dict[str, Any], known: Iterable[str], src: str, prefix: str) -> None:
    """ScenarioError naming the first key of ``table`` that is not among ``known``."""
    known = tuple(known)
    for k in table:
        if k not in known:
            where = f"{prefix}.{k}" if prefix else k
            raise ScenarioError(src, where, f"unknown key (known keys: {', '.join(known)})")


def check_range(x: float, check: str, src: str, key: str, note: str = "") -> None:
    """ScenarioError when ``x`` breaks ``check`` ('>0', '>=0', 'sign' or '' for none);
    ``note`` follows the rule in the message (e.g. `` (a physical value)``)."""
    if check == ">0" and not x > 0:
        raise ScenarioError(src, key, f"must be > 0{note}, got {x!r}")
    if check == ">=0" and not x >= 0:
        raise ScenarioError(src, key, f"must be >= 0{note}, got {x!r}")
    if check == "sign" and x not in (-1, 1):
        raise ScenarioError(src, key, f"must be -1 or +1{note}, got {x!r}")


def convert(cls: type, table: Any, src: str, prefix: str) -> Any:
    """Build dataclass ``cls`` from a TOML table, checking keys, types, lengths and ranges."""
    check_table(table, src, prefix)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    check_keys(table, fields, src, prefix)
    values: dict[str, Any] = {}
    for name, f in fields.items():
        key = f"{prefix}.{name}"
        if name not in table:
            if f.default is dataclasses.MISSING:
                raise ScenarioError(src, key, "missing key")
            values[name] = f.default
            continue
        values[name] = convert_value(table[name], f.metadata, src, key)
    return cls(**values)


def convert_value(v: Any, meta: Any, src: str, key: str) -> Any:
    """``v`` checked against ``meta`` (:func:`field_meta`) and converted: a float, an int, a str, a
    bool or a tuple of floats."""
    kind, n, check = meta["kind"], meta["n"], meta["check"]
    if kind == "float":
        if not is_number(v):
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
        choices = meta.get("choices", ())
        if choices and v not in choices:
            raise ScenarioError(src, key, f"must be one of {', '.join(choices)}, got {v!r}")
        return v
    else:  # vec
        if not isinstance(v, list) or not all(is_number(x) for x in v):
            raise ScenarioError(src, key, f"expected a list of {n} numbers, got {v!r}")
        if len(v) != n:
            raise ScenarioError(src, key, f"expected {n} values, got {len(v)}")
        out = tuple(float(x) for x in v)
        items = list(out)
    for x in items:
        if not math.isfinite(x):
            raise ScenarioError(src, key, f"must be finite, got {x!r}")
        check_range(x, check, src, key)
    return out
