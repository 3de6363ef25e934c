"""Typed fields of the scenario schema: each dataclass field of a scenario section carries its
metadata (``spec``: kind, length, range, choices), and :func:`convert` builds the frozen
dataclass from a TOML table, checking keys, types, lengths and ranges; every mistake is a
:class:`~dualarm.errors.ScenarioError` naming the file and the key. It knows no section:
:mod:`dualarm.scenario` declares them. Units: those of the keys.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import field
from typing import Any

from dualarm.errors import ScenarioError


def spec(kind: str, n: int = 0, *, check: str = "", default: Any = dataclasses.MISSING, choices=()):
    """Field metadata: kind in {float, int, str, bool, vec}; check in {'', '>0', '>=0', 'sign'}."""
    meta = {"kind": kind, "n": n, "check": check, "choices": tuple(choices)}
    if default is dataclasses.MISSING:
        return field(metadata=meta)
    return field(default=default, metadata=meta)


def plain(value: Any) -> Any:
    """Plain TOML-like data: dicts and lists all the way down (tuples become lists)."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return value


def is_number(v: Any) -> bool:
    """A TOML number: an int or a float, not a bool."""
    return isinstance(v, int | float) and not isinstance(v, bool)


def convert(cls: type, table: Any, src: str, prefix: str) -> Any:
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
        values[name] = convert_value(table[name], f.metadata, src, key)
    return cls(**values)


def convert_value(v: Any, meta: Any, src: str, key: str) -> Any:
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
        if meta["choices"] and v not in meta["choices"]:
            raise ScenarioError(src, key, f"must be one of {', '.join(meta['choices'])}, got {v!r}")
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
        if check == ">0" and not x > 0:
            raise ScenarioError(src, key, f"must be > 0, got {x!r}")
        if check == ">=0" and not x >= 0:
            raise ScenarioError(src, key, f"must be >= 0, got {x!r}")
        if check == "sign" and x not in (-1, 1):
            raise ScenarioError(src, key, f"must be -1 or +1, got {x!r}")
    return out
