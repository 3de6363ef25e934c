"""The constraints of eq. 19, as the planner uses them: the evaluation itself lives in the
simulation layer (``dualarm.sim``, so that a rollout carries its own verdict) and is re-exported
here for the planner's callers."""

from dualarm.sim import (
    CONSTRAINTS,
    FAILURE_PENALTY,
    Binding,
    Margins,
    margins_of,
    rollout_margins,
)

__all__ = [
    "CONSTRAINTS",
    "FAILURE_PENALTY",
    "Binding",
    "Margins",
    "margins_of",
    "rollout_margins",
]
