"""A kind's own settings (``optimize(..., options={...})``) as a frozen dataclass.

Each kind declares its options as a frozen dataclass beside its planner (``ToppOptions``,
``SplineOptions``, ``FreeOptions``; cubic and quintic take none, :class:`NoOptions`), its
fields the option names, their types and defaults. :func:`kind_options` builds one from the
mapping the caller gave: an unknown name or a value of the wrong type is bad input
(DualArmError, exit code 2 on the CLI), one line naming the option; ranges stay the planner's
to check.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from dualarm.errors import DualArmError

__all__ = ["NoOptions", "kind_options", "option_names"]

T = TypeVar("T")


@dataclass(frozen=True)
class NoOptions:
    """The options of a kind that takes none (cubic, quintic)."""


def option_names(cls: type) -> tuple[str, ...]:
    """The option names of an options dataclass, in field order."""
    return tuple(f.name for f in dataclasses.fields(cls))


def kind_options(cls: type[T], options: Mapping[str, Any] | None, kind: str) -> T:
    """``options`` (None: none given) as the ``kind``'s options dataclass ``cls``, the defaults
    for what is not given; DualArmError naming any key it does not know or a value of the wrong
    type (an integer for ``int``, a number, not a bool, for ``float``, a bool for ``bool``)."""
    opts = dict(options or {})
    allowed = option_names(cls)
    unknown = sorted(set(opts) - set(allowed))
    if unknown:
        raise DualArmError(
            f"unknown option(s) {', '.join(unknown)} for the {kind} kind "
            f"(it takes: {', '.join(allowed) or 'none'})"
        )
    hints = typing.get_type_hints(cls)
    for name, value in opts.items():
        accepted = _alternatives(hints[name])
        if not any(_is_a(value, t) for t in accepted):
            want = " or ".join(_WORDS.get(t, getattr(t, "__name__", str(t))) for t in accepted)
            raise DualArmError(f"the {kind} option {name} must be {want}, got {value!r}")
    return cls(**opts)


_WORDS = {int: "an integer", float: "a number", bool: "true or false", type(None): "none"}


def _alternatives(hint: Any) -> tuple[Any, ...]:
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        return typing.get_args(hint)
    return (hint,)


def _is_a(value: object, t: Any) -> bool:
    boolean = isinstance(value, bool | np.bool_)
    if t is type(None):
        return value is None
    if t is bool:
        return boolean
    if t is int:
        return isinstance(value, int | np.integer) and not boolean
    if t is float:
        return isinstance(value, int | float | np.integer | np.floating) and not boolean
    return isinstance(value, t)
