"""Checks made before a simulation starts, so that a mistake in the input is one line naming the
value (exit 2) instead of a half-done run: the plant's start pose must be reachable, and the
recorded arrays of a run must fit in memory (:data:`MAX_RECORD_BYTES`).

Units: m, rad, s, bytes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from dualarm.errors import ScenarioError, SimulationError, UnreachableError
from dualarm.scenario import as_array
from dualarm.sim.sampling import sample_count

if TYPE_CHECKING:
    from dualarm.model.system import DualArmSystem
    from dualarm.scenario import Scenario
    from dualarm.trajectory.trajectory import Trajectory

MAX_RECORD_BYTES = 2 * 1024**3
"""The most memory the recorded arrays of one simulate/simulate_batch call may take (2 GiB)."""

KERNEL_FLOATS = 37
"""Floats the kernel records per sample: z, ż (3 each), q, q̇, τ, applied τ, wrench (6 each), V."""

ROLLOUT_FLOATS = 16
"""Floats a Rollout adds per sample: t, the reference z, ż, z̈ (3 each) and the contact frame (6)."""


def check_plant_start(sc: Scenario, plant_model: DualArmSystem, z_start: np.ndarray) -> None:
    """The plant's start pose ``z_start`` (task.start + plant.initial_error) is reachable by
    both arms of ``plant_model``.

    Raises ScenarioError naming ``plant.initial_error`` (the task's own start is checked by
    the model when the start configuration is computed).
    """
    err = as_array(sc.plant.initial_error)
    if not np.any(err):
        return
    try:
        plant_model.raw_joint_angles(z_start)
    except UnreachableError as exc:
        z = ", ".join(f"{v:.6g}" for v in z_start)
        raise ScenarioError(
            sc.source,
            "plant.initial_error",
            f"{list(sc.plant.initial_error)} puts the object's start at z = [{z}], where arm "
            f"{exc.arm} is {exc.reason}",
        ) from None


def record_bytes(n_rollouts: int, n_samples: int) -> int:
    """Estimated bytes of the arrays recorded for ``n_rollouts`` runs of ``n_samples`` each
    (a batch also holds a reordered copy of the kernel's arrays)."""
    kernel = KERNEL_FLOATS * (2 if n_rollouts > 1 else 1)
    return 8 * n_rollouts * n_samples * (kernel + ROLLOUT_FLOATS)


def check_record_size(dt: float, trajectories: Sequence[Trajectory], ends: np.ndarray) -> None:
    """SimulationError (bad input) when recording these runs at step ``dt`` [s] would exceed
    MAX_RECORD_BYTES."""
    counts = [
        sample_count(float(e) - tr.t0, dt) if np.isfinite(e) and e > tr.t0 else 0
        for tr, e in zip(trajectories, ends, strict=True)
    ]
    n = max(counts, default=0)
    need = record_bytes(len(counts), n)
    if need <= MAX_RECORD_BYTES:
        return
    span = float(np.max(ends - np.array([tr.t0 for tr in trajectories])))
    raise SimulationError(
        f"simulating {span:g} s at dt = {dt:g} s records {n:,} samples per run "
        f"({need / 1024**3:.3g} GiB for {len(counts)} run{'s' if len(counts) != 1 else ''}), "
        f"beyond the {MAX_RECORD_BYTES / 1024**3:g} GiB limit: use a shorter duration or "
        f"end time, or a larger simulation.dt"
    )
