"""The constraints of eq. 19 on sampled motion: joint angles, joint velocities and torques.

Margins are the smallest slack over every simulation sample: for joint angles the distance to
the nearer bound [rad]; for velocities and torques the normalised slack 1 - |value| / limit.
A margin below zero is a violation. The *binding* constraint is the one with the smallest
margin: which kind, arm, joint, when, with what value against what limit.

It lives in ``sim`` so that a :class:`~dualarm.sim.Rollout` carries its own verdict; the planner
uses the same evaluation (``dualarm.plan.constraints`` re-exports it). Units: rad, rad/s, N m.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dualarm.errors import distinct

if TYPE_CHECKING:
    from dualarm.sim.simulate import Rollout

CONSTRAINTS = ("joint_angle", "joint_velocity", "torque")
"""The constraint kinds of eq. 19, in the order of the rows of :class:`Margins`."""

FAILURE_PENALTY = 10.0
"""Violation added when a simulation cannot finish (left the workspace, singular, diverged)."""


@dataclass(frozen=True)
class Binding:
    """The constraint with the smallest margin (arm and joint counted from 1)."""

    kind: str
    arm: int
    joint: int
    time: float
    value: float
    limit: float
    margin: float

    def to_dict(self) -> dict[str, float | int | str]:
        return {
            "kind": self.kind,
            "arm": self.arm,
            "joint": self.joint,
            "time": self.time,
            "value": self.value,
            "limit": self.limit,
        }

    def describe(self) -> str:
        unit = {"joint_angle": "rad", "joint_velocity": "rad/s", "torque": "N m"}[self.kind]
        # the magnitude against a symmetric limit, the value itself against an angle bound
        mag = self.value if self.kind == "joint_angle" else abs(self.value)
        _, limit = distinct(mag, self.limit, digits=5)
        value = distinct(
            self.value,
            self.limit if self.kind == "joint_angle" else np.copysign(self.limit, self.value),
            digits=5,
        )[0]
        return (
            f"{self.kind.replace('_', ' ')} of arm {self.arm} joint {self.joint} at "
            f"t = {self.time:.4g} s: {value} {unit} (limit "
            f"{'' if self.kind == 'joint_angle' else '±'}{limit})"
        )


@dataclass(frozen=True, eq=False)
class Margins:
    """Per kind (rows, in the order of CONSTRAINTS) and joint (6 columns) the smallest margin, the
    time [s] and the value where it occurred; ``status`` 0 when the rollout completed."""

    margin: np.ndarray
    time: np.ndarray
    value: np.ndarray
    limits: np.ndarray
    status: int = 0
    reason: str = ""

    @property
    def by_kind(self) -> dict[str, float]:
        """Smallest margin of each kind (the ``margins`` of the optimize JSON, README "Commands")."""
        return {k: float(self.margin[i].min()) for i, k in enumerate(CONSTRAINTS)}

    @property
    def completed(self) -> bool:
        return self.status in (0, 1)

    @property
    def feasible(self) -> bool:
        return self.status == 0 and bool(np.all(self.margin >= 0.0))

    @property
    def violation(self) -> float:
        """Summed violation (>= 0) for the optimizer's penalty rule; failures add a penalty."""
        v = float(np.sum(np.maximum(0.0, -self.margin[np.isfinite(self.margin)])))
        if self.status not in (0, 1):
            v += FAILURE_PENALTY
        return v

    @property
    def binding(self) -> Binding:
        i, j = np.unravel_index(int(np.argmin(self.margin)), self.margin.shape)
        value = float(self.value[i, j])
        if i == 0:  # the nearer bound
            lo, hi = self.limits[0, j], self.limits[1, j]
            limit = float(lo if value - lo < hi - value else hi)
        else:  # symmetric limits: the magnitude, as in the optimize JSON
            limit = float(self.limits[i + 1, j])
        return Binding(
            CONSTRAINTS[i],
            int(j // 3 + 1),
            int(j % 3 + 1),
            float(self.time[i, j]),
            value,
            limit,
            float(self.margin[i, j]),
        )


def margins_of(
    t: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    tau: np.ndarray,
    limits: np.ndarray,
    status: int = 0,
    reason: str = "",
) -> Margins:
    """Margins of sampled joint angles, velocities and torques (N, 6) at times t (N,)."""
    m = np.stack(
        [
            np.minimum(q - limits[0], limits[1] - q),
            1.0 - np.abs(qd) / limits[2],
            1.0 - np.abs(tau) / limits[3],
        ]
    )  # (3, N, 6)
    if m.shape[1] == 0:
        nan = np.full((3, 6), np.nan)
        return Margins(np.full((3, 6), -np.inf), nan, nan, limits, status or 2, reason)
    k = np.argmin(m, axis=1)  # (3, 6)
    vals = np.stack([q, qd, tau])
    cols = np.arange(6)
    margin = np.take_along_axis(m, k[:, None, :], axis=1)[:, 0, :]
    value = np.stack([vals[i, k[i], cols] for i in range(3)])
    return Margins(margin, t[k], value, limits, status, reason)


def rollout_margins(rollout: Rollout) -> Margins:
    """Margins of a recorded :class:`~dualarm.sim.simulate.Rollout` (the controller's torque)."""
    limits = np.stack(list(rollout.limits.values()))  # the rows of DualArmSystem.limits
    reason = "" if rollout.status_code == 0 else rollout.status
    return margins_of(
        rollout.t, rollout.q, rollout.qd, rollout.tau, limits, rollout.status_code, reason
    )
