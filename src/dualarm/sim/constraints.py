"""The constraints of eq. 19 on sampled motion: joint angles, joint velocities and torques, and
with ``[grasp]`` limits (DESIGN §13) the contact wrenches of the plant.

Margins are the smallest slack over every simulation sample: for joint angles the distance to
the nearer bound [rad]; for velocities and torques the normalised slack 1 - |value| / limit;
for the grasp, per arm and component of the contact frame: the normal force's distance to the
nearer bound and the friction slack μ f - |t|, both in units of the object's weight, and the
moment's 1 - |m| / m_max.
A margin below zero is a violation. The *binding* constraint is the one with the smallest
margin: which kind, arm, joint, when, with what value against what limit.

It lives in ``sim`` so that a :class:`~dualarm.sim.Rollout` carries its own verdict; the planner
uses the same evaluation (public in ``dualarm.sim``). Units: rad, rad/s, N m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualarm.errors import distinct
from dualarm.model.limits import Limits, as_limits

CONSTRAINTS = ("joint_angle", "joint_velocity", "torque", "grasp")
"""The constraint kinds of eq. 19, in the order of the rows of :class:`Margins` (the grasp row
only where the scenario has grasp limits)."""
GRASP_COMPONENTS = ("normal", "friction", "moment")
"""The grasp margins' columns per arm (column 3 (arm - 1) + component)."""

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
    component: str = ""
    """For kind ``grasp``: normal (value f), friction (value |t| against μ f) or moment; else
    ""."""

    def to_dict(self) -> dict[str, float | int | str]:
        d: dict[str, float | int | str] = {
            "kind": self.kind,
            "arm": self.arm,
            "joint": self.joint,
            "time": self.time,
            "value": self.value,
            "limit": self.limit,
        }
        if self.kind == "grasp":
            del d["joint"]
            d["component"] = self.component
        return d

    def describe(self) -> str:
        if self.kind == "grasp":
            what = {
                "normal": ("normal force", "N"),
                "friction": ("tangential force", "N"),
                "moment": ("moment", "N m"),
            }[self.component]
            value, limit = distinct(self.value, self.limit, digits=5)
            unit = f" {what[1]}"
            sym = {"normal": "", "friction": "μ f = ", "moment": "±"}[self.component]
            return (
                f"grasp {what[0]} of arm {self.arm} at t = {self.time:.4g} s: {value}{unit} "
                f"(limit {sym}{limit}{unit})"
            )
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
    limits: Limits
    status: int = 0
    reason: str = ""
    grasp: tuple[float, ...] | None = None
    """(f_min, f_max, μ, m_max, force scale) of the grasp row, when there is one."""

    def __post_init__(self) -> None:  # a packed (4, 6) array is taken too
        object.__setattr__(self, "limits", as_limits(self.limits))

    @property
    def by_kind(self) -> dict[str, float]:
        """Smallest margin of each kind (the ``margins`` of the optimize JSON, README "Commands")."""
        kinds = CONSTRAINTS[: len(self.margin)]
        return {k: float(self.margin[i].min()) for i, k in enumerate(kinds)}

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
        if i == 3:
            return self._grasp_binding(int(j), value)
        if i == 0:  # the nearer bound
            lo, hi = self.limits.q_min[j], self.limits.q_max[j]
            limit = float(lo if value - lo < hi - value else hi)
        else:  # symmetric limits: the magnitude, as in the optimize JSON
            limit = float((self.limits.qd_max if i == 1 else self.limits.tau_max)[j])
        return Binding(
            CONSTRAINTS[i],
            int(j // 3 + 1),
            int(j % 3 + 1),
            float(self.time[i, j]),
            value,
            limit,
            float(self.margin[i, j]),
        )

    def _grasp_binding(self, j: int, value: float) -> Binding:
        fmin, fmax, _, mmax, w = self.grasp or (np.nan,) * 5
        comp = GRASP_COMPONENTS[j % 3]
        if comp == "normal":
            limit = fmin if value - fmin < fmax - value else fmax
        elif comp == "friction":  # μ f at that sample, from the margin (μ f - |t|) / w
            limit = float(self.margin[3, j]) * w + value
        else:
            limit = mmax
        return Binding(
            "grasp", j // 3 + 1, j % 3 + 1, float(self.time[3, j]), value, float(limit),
            float(self.margin[3, j]), comp,
        )  # fmt: skip


def grasp_margins(contact: np.ndarray, grasp: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Per sample the grasp margins (N, 6) and the values kept (N, 6): f, |t| and m per arm,
    of contact-frame wrenches ``contact`` (N, 2, 3) under ``grasp`` = (f_min, f_max, μ, m_max,
    force scale) (the kernels' definition, :func:`~dualarm.sim.kernels.samples.track_grasp`)."""
    fmin, fmax, mu, mmax, w = grasp
    f, t, m = contact[..., 0], contact[..., 1], contact[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        g0 = np.minimum(f - fmin, fmax - f) / w
        g1 = (mu * f - np.abs(t)) / w if np.isfinite(mu) else np.full_like(f, np.inf)
        g2 = 1.0 - np.abs(m) / mmax if np.isfinite(mmax) else np.full_like(f, np.inf)
    margin = np.stack([g0, g1, g2], axis=-1).reshape(len(f), 6)
    value = np.stack([f, np.abs(t), m], axis=-1).reshape(len(f), 6)
    return margin, value


def margins_of(
    t: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    tau: np.ndarray,
    limits: Limits | np.ndarray,
    status: int = 0,
    reason: str = "",
    contact: np.ndarray | None = None,
    grasp: tuple[float, ...] | None = None,
) -> Margins:
    """Margins of sampled joint angles, velocities and torques (N, 6) at times t (N,); with
    ``grasp`` limits also of the contact-frame wrenches ``contact`` (N, 2, 3)."""
    lim = as_limits(limits)
    rows = [
        np.minimum(q - lim.q_min, lim.q_max - q),
        1.0 - np.abs(qd) / lim.qd_max,
        1.0 - np.abs(tau) / lim.tau_max,
    ]
    vals_l = [q, qd, tau]
    if grasp is not None:
        if contact is None:
            raise ValueError("grasp margins need the contact wrenches")
        gm, gv = grasp_margins(np.asarray(contact, float), grasp)
        rows.append(gm)
        vals_l.append(gv)
    m = np.stack(rows)  # (R, N, 6)
    R = len(rows)
    if m.shape[1] == 0:
        nan = np.full((R, 6), np.nan)
        return Margins(np.full((R, 6), -np.inf), nan, nan, lim, status or 2, reason, grasp)
    k = np.argmin(m, axis=1)  # (R, 6)
    vals = np.stack(vals_l)
    cols = np.arange(6)
    margin = np.take_along_axis(m, k[:, None, :], axis=1)[:, 0, :]
    value = np.stack([vals[i, k[i], cols] for i in range(R)])
    return Margins(margin, t[k], value, lim, status, reason, grasp)
