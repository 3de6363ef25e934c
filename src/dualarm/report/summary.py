"""Summaries of a run as plain data, for JSON files: built from results, nothing simulated."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from dualarm.version import __version__

if TYPE_CHECKING:
    from dualarm.sim import Rollout


def rollout_summary(
    rollout: Rollout,
    scenario: str,
    trajectory: str,
    duration: float,
    *,
    feasible: bool,
    margins: Mapping[str, float],
    binding: Mapping[str, Any] | None,
) -> dict[str, Any]:
    """The JSON of ``dualarm simulate --json``: verdict, margins (eq. 19), binding constraint,
    polynomial coefficients (None for a piecewise reference: topp, spline, free), largest
    tracking error [m, m, rad] and torque [N m], grasp forces and the measures (time [s], energy
    [J], losses [s], jerk [rad² s⁻⁵], its peak [rad s⁻³]; None without samples).
    """
    ro = rollout
    one_piece = len(ro.trajectory.coefs) == 1
    some = len(ro.t) > 0
    return {
        "scenario": scenario,
        "trajectory": trajectory,
        "duration": duration,
        "load_distribution": "min_norm" if ro.internal_wrench is None else "optimal",
        "t_end": float(ro.t[-1]) if some else None,
        "feasible": feasible,
        "status": ro.status,
        "coefficients": dict(
            zip(("x", "y", "theta"), ro.trajectory.coefficients.tolist(), strict=True)
        )
        if one_piece
        else None,
        "binding": dict(binding) if binding else None,
        "margins": dict(margins),
        "max_tracking_error": np.abs(ro.e_p).max(axis=0).tolist() if some else None,
        "max_abs_torque": np.abs(ro.tau).max(axis=0).tolist() if some else None,
        "grasp": ro.grasp_summary() if some else None,
        "measures": ro.measures.to_dict() if some else None,
        "version": __version__,
    }
