"""The canonical text of a scenario that a sweep's resume keys and its folder's identity hash
(:func:`dualarm.study.sweep.cases.row_key`, :func:`dualarm.study.sweep.sweep_dir.spec_identity`).

Frozen, byte for byte: the ``key`` column of ``results.csv`` and the folder's marker hold
hashes of it, so a change of it would re-key every row already written and refuse to resume
every sweep folder already made. It is therefore not the scenario's TOML file form
(:func:`dualarm.scenario.dumps_scenario`, written by tomli-w, whose layout is the library's to
change) but a fixed rendering of the same data (the scenario's ``to_dict``): one ``key = value``
line per key, floats as ``repr``, a section per table, each distribution of ``[uncertainty]``
inline. Nothing reads it back.
"""

from __future__ import annotations

from typing import Any

from dualarm.scenario import Scenario

__all__ = ["scenario_key_text"]

_SECTIONS = ("object", "task", "controller", "plant", "simulation", "optimizer")
_SETTINGS = ("samples", "validation", "confidence", "seed")


def scenario_key_text(sc: Scenario) -> str:
    """The canonical text of ``sc`` (module docstring): equal scenarios give equal text."""
    d = sc.to_dict()
    lines = [f"name = {_value(d['name'])}", f"gravity = {_value(d['gravity'])}"]
    for arm in d["arms"]:
        lines += ["", "[[arms]]"] + [f"{k} = {_value(v)}" for k, v in arm.items()]
    for sec in _SECTIONS:
        lines += ["", f"[{sec}]"] + [f"{k} = {_value(v)}" for k, v in d[sec].items()]
    if "grasp" in d:
        lines += ["", "[grasp]"] + [f"{k} = {_value(v)}" for k, v in d["grasp"].items()]
    if "uncertainty" in d:
        u = d["uncertainty"]
        lines += ["", "[uncertainty]"] + [f"{k} = {u[k]!r}" for k in _SETTINGS]
        lines += [f"{k} = {_inline(v)}" for k, v in u.items() if k not in _SETTINGS]
    return "\n".join(lines) + "\n"


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return repr(v)


def _inline(v: Any) -> str:
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_inline(x)}" for k, x in v.items()) + " }"
    if isinstance(v, list):
        return "[" + ", ".join(_inline(x) for x in v) + "]"
    return repr(float(v))
