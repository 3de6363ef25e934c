"""The names of the trajectory kinds, their methods and the loops they plan in, as string enums.

The registry (:mod:`dualarm.plan.kinds.registry`) and the command line share them; a module
of the lowest layer (docs/architecture.md, *Layers*), so that the command line's options
import nothing heavy. Each member
*is* its text (``StrEnum``: ``"topp" == KindName.TOPP``, ``str(KindName.TOPP) == "topp"``), so
anything accepting a plain name accepts a member; what the package writes (JSON, CSV, the
summary files) is the plain text, ``str(member)``.
"""

from __future__ import annotations

from enum import StrEnum

__all__ = ["KindName", "Loop", "Method"]


class KindName(StrEnum):
    """A trajectory kind (``--trajectory``)."""

    CUBIC = "cubic"
    QUINTIC = "quintic"
    TOPP = "topp"
    SPLINE = "spline"
    FREE = "free"


class Method(StrEnum):
    """A planning method (``--method``): which kinds take which is the registry's."""

    GA = "ga"
    BISECT = "bisect"
    EXACT = "exact"
    LP = "lp"
    CMAES = "cmaes"
    OCP = "ocp"


class Loop(StrEnum):
    """Where a plan is checked (``--loop``): the closed loop (controller in the loop) or the
    open loop (the inverse dynamics of the reference)."""

    CLOSED = "closed"
    OPEN = "open"
