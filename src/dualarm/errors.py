"""Errors raised by dualarm.

Every error a user can cause derives from :class:`DualArmError`; the command line turns each
into one line on stderr and the exit code named by its ``exit_code`` (2 = bad input,
1 = the problem has no feasible answer).
"""

from __future__ import annotations

from typing import Any


class DualArmError(Exception):
    """Base class of every error dualarm raises on purpose."""

    exit_code = 2


class ScenarioError(DualArmError):
    """A scenario file is malformed, incomplete or non-physical.

    The message names the file, the key and the reason.
    """

    def __init__(self, source: str, key: str, reason: str) -> None:
        self.source = source
        self.key = key
        self.reason = reason
        where = f"{source}: " if source else ""
        keypart = f"{key}: " if key else ""
        super().__init__(f"{where}{keypart}{reason}")


class UnreachableError(DualArmError):
    """An object pose cannot be reached by an arm, violates a joint limit, or is singular."""

    def __init__(self, arm: int, pose: object, reason: str) -> None:
        self.arm = arm
        self.pose = pose
        self.reason = reason
        super().__init__(f"arm {arm} at object pose z={_fmt(pose)}: {reason}")


class InfeasibleError(DualArmError):
    """The planning problem has no feasible answer inside its bounds.

    ``details``: plain data on why (e.g. which sampled plants fail where), for a JSON output;
    the message stays one line.
    """

    exit_code = 1

    def __init__(self, message: str = "", details: dict[str, Any] | None = None) -> None:
        super().__init__(message)
        self.details = details


class SimulationError(DualArmError):
    """A simulation could not be carried out (bad duration, bad reference, ...)."""


class OutputError(DualArmError):
    """An output file cannot be written."""


def distinct(value: float, *others: float, digits: int = 4) -> list[str]:
    """``value`` and ``others`` as text with the fewest significant digits (at least ``digits``)
    that tell ``value`` apart from each other number it differs from, so that a message never
    reads "1.455 outside [-2.5, 1.455]"."""
    nums = [float(value), *(float(o) for o in others)]
    for p in range(digits, 18):
        texts = [f"{v:.{p}g}" for v in nums]
        if all(texts[0] != t for v, t in zip(nums[1:], texts[1:], strict=True) if v != nums[0]):
            return texts
    return [repr(v) for v in nums]


def _fmt(pose: Any) -> str:
    try:
        return "[" + ", ".join(f"{float(v):.6g}" for v in pose) + "]"
    except TypeError:
        return str(pose)
