"""Old name of :mod:`dualarm.sim.scipy_twin` (in the simulator "reference" means z_ref)."""

from dualarm.sim.scipy_twin import (
    ReferenceLoop,
    WorkspaceExitError,
    estimate_object_state,
    sample_times,
    simulate_reference,
)

__all__ = [
    "ReferenceLoop",
    "WorkspaceExitError",
    "estimate_object_state",
    "sample_times",
    "simulate_reference",
]
