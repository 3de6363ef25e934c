"""A closed-loop run as data: :class:`Rollout` (every recorded sample, with its verdict under
eq. 19) and :class:`BatchMargins` (what the kernels track for a batch without recording).
Units: m, rad, s, N, N m.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from dualarm.model.limits import Limits
from dualarm.sim.constraints import Margins, margins_of
from dualarm.sim.kernels import OK, STATUS_TEXT
from dualarm.sim.measures import Measures, measures_from_arrays
from dualarm.trajectory.trajectory import Trajectory

LIMIT_KEYS = ("joint_min", "joint_max", "velocity_max", "torque_max")
"""Names of the rows of ``DualArmSystem.limits``, as a :class:`Rollout` carries them."""


@dataclass(frozen=True, eq=False)
class Rollout:
    """One closed-loop run. Arrays have one row per sample.

    t (N,) [s]; z, zd (N, 3) object pose and velocity; z_ref, zd_ref, zdd_ref (N, 3) reference;
    e_p (N, 3) = z_ref - z; q, qd (N, 6) joint angles [rad] and velocities [rad/s] of the plant;
    tau (N, 6) controller output [N m] (the command in effect); tau_applied (N, 6) after
    saturation; wrench (N, 6) each arm's wrench on the object (f_x, f_y, m) in the base frame;
    contact (N, 2, 3) the same as (normal f, tangential λ, moment m); V (N,) eq. 13.
    ``margins`` and ``feasible`` are its verdict under eq. 19 (:mod:`dualarm.sim.constraints`).
    """

    scenario: str
    trajectory: Trajectory
    t: np.ndarray
    z: np.ndarray
    zd: np.ndarray
    z_ref: np.ndarray
    zd_ref: np.ndarray
    zdd_ref: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    tau_applied: np.ndarray
    wrench: np.ndarray
    contact: np.ndarray
    V: np.ndarray
    status_code: int
    limits: dict[str, np.ndarray] = field(repr=False)
    grasp: tuple[float, ...] | None = field(default=None, repr=False)
    """(f_min, f_max, μ, m_max, force scale) when the scenario limits the contact wrenches."""
    internal_wrench: np.ndarray | None = field(default=None, repr=False)
    """(N, 6) the planned internal wrench F_int in the base frame [N, N, N m] per sample, with
    ``load_distribution = "optimal"`` (None: the paper's E⁺ alone)."""

    @property
    def e_p(self) -> np.ndarray:
        """(N, 3) tracking error z_ref - z (eq. 5)."""
        return self.z_ref - self.z

    @property
    def status(self) -> str:
        return STATUS_TEXT[self.status_code]

    @property
    def completed(self) -> bool:
        """True when the run reached its end time."""
        return self.status_code == OK

    @cached_property
    def margins(self) -> Margins:
        """The constraint margins of eq. 19 over every recorded sample."""
        return rollout_margins(self)

    @cached_property
    def measures(self) -> Measures:
        """Time, energy, losses and jerk of the run over its reference (:mod:`.measures`)."""
        return rollout_measures(self)

    @property
    def covers_motion(self) -> bool:
        """True when the samples reach the end of the reference (not cut short by ``t_end``)."""
        return len(self.t) > 0 and self.t[-1] >= self.trajectory.breaks[-1] - 1e-9 * max(
            1.0, abs(self.trajectory.breaks[-1])
        )

    @property
    def feasible(self) -> bool:
        """True when the run completed the whole motion inside every limit of eq. 19 (a run
        stopped before the reference's end is not a verdict on the motion)."""
        return self.completed and self.covers_motion and self.margins.feasible

    def grasp_summary(self) -> dict[str, list[float]]:
        """Per contact: the smallest normal force [N] (negative: the arm pulls on the object,
        which a rigid, bonded grasp allows and a pressing one does not), the largest
        tangential force [N] and the largest moment [N m], over the run."""
        c = self.contact
        return {
            "min_normal_force": c[:, :, 0].min(axis=0).tolist(),
            "max_abs_tangential_force": np.abs(c[:, :, 1]).max(axis=0).tolist(),
            "max_abs_moment": np.abs(c[:, :, 2]).max(axis=0).tolist(),
        }


@dataclass(frozen=True)
class BatchMargins:
    """Constraint tracking from the kernel, for a batch of B rollouts.

    margin (B, R, 6): per kind (joint angle [rad], velocity, torque [normalised]; R = 4 with the
    grasp row when the scenario has grasp limits) and joint the smallest margin; index (B, R, 6):
    sample where it occurred; value (B, R, 6): the joint angle, velocity, torque or grasp value
    there; status (B,); samples (B,) samples evaluated; times (B, 3, 6) the
    time of each index [s].
    """

    margin: np.ndarray
    index: np.ndarray
    value: np.ndarray
    status: np.ndarray
    samples: np.ndarray
    times: np.ndarray


def rollout_margins(rollout: Rollout) -> Margins:
    """Margins of a recorded :class:`Rollout` (the controller's torque)."""
    limits = Limits(*(rollout.limits[k] for k in LIMIT_KEYS))  # DualArmSystem.limits, in order
    reason = "" if rollout.status_code == 0 else rollout.status
    return margins_of(
        rollout.t, rollout.q, rollout.qd, rollout.tau, limits, rollout.status_code, reason,
        rollout.contact, rollout.grasp,
    )  # fmt: skip


def rollout_measures(rollout: Rollout) -> Measures:
    """The measures of a recorded run (:mod:`dualarm.sim.measures`) over [t0, T_f] of its
    reference (samples past the reference's end, a settling tail, are left out)."""
    tr = rollout.trajectory
    keep = rollout.t <= tr.breaks[-1] + 1e-12
    return measures_from_arrays(
        rollout.t[keep],
        rollout.qd[keep],
        rollout.tau[keep],
        rollout.limits["torque_max"],
        tr.duration,
    )
