"""Torque comparison: several runs' joint torques overlaid (e.g. open vs closed loop).

:class:`TorqueSeries` holds torques that are not a Rollout (open-loop inverse dynamics);
:func:`comparison_figure` draws any mix of them. Matplotlib object API only (no pyplot); the
file is written atomically. Units: s, N m.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from dualarm.report.style import LEGEND, PathLike, joint_symbol, new_figure, save_figure

if TYPE_CHECKING:
    from dualarm.model.system import DualArmSystem
    from dualarm.sim.simulate import Rollout
    from dualarm.trajectory.trajectory import Trajectory

__all__ = ["TorqueSeries", "as_torque_series", "comparison_figure"]


@dataclass(frozen=True, eq=False)
class TorqueSeries:
    """Joint torques that are not a Rollout, e.g. open-loop inverse dynamics.

    t : (N,) time [s]; tau : (N, 6) joint torques [N m]; torque_max : optional (6,) limits.
    """

    t: np.ndarray
    tau: np.ndarray
    torque_max: np.ndarray | None = None

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        tau = np.asarray(self.tau, dtype=float)
        if t.ndim != 1 or tau.shape != (len(t), 6):
            raise ValueError(
                f"TorqueSeries needs t (N,) and tau (N, 6), got {t.shape}, {tau.shape}"
            )
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "tau", tau)
        if self.torque_max is not None:
            object.__setattr__(self, "torque_max", np.asarray(self.torque_max, dtype=float))

    @classmethod
    def from_rollout(cls, rollout: Rollout, applied: bool = False) -> TorqueSeries:
        """The controller output (or, with ``applied``, the applied torque) of a rollout."""
        tau = rollout.tau_applied if applied else rollout.tau
        return cls(rollout.t, tau, (rollout.limits or {}).get("torque_max"))

    @classmethod
    def from_inverse_dynamics(
        cls, system: DualArmSystem, trajectory: Trajectory, n: int = 501
    ) -> TorqueSeries:
        """Open-loop torques τ(t) = inverse dynamics of the model along the reference
        (minimum-norm force distribution), at ``n`` evenly spaced times."""
        t = np.linspace(trajectory.t0, trajectory.t0 + trajectory.duration, n)
        z, zd, zdd = trajectory.evaluate(t)
        q = system.joint_angles(z)
        tau = system.inverse_dynamics(z, zd, zdd, q=q)
        return cls(t, np.asarray(tau), system.torque_max)


def as_torque_series(obj: Any) -> TorqueSeries:
    """A TorqueSeries from a Rollout, a TorqueSeries, a (t, tau) pair or a mapping with keys
    ``t`` and ``tau`` (and optionally ``torque_max``)."""
    if isinstance(obj, TorqueSeries):
        return obj
    if hasattr(obj, "tau") and hasattr(obj, "t") and hasattr(obj, "tau_applied"):
        return TorqueSeries.from_rollout(obj)
    if isinstance(obj, Mapping):
        return TorqueSeries(obj["t"], obj["tau"], obj.get("torque_max"))
    if isinstance(obj, Sequence) and len(obj) == 2:
        return TorqueSeries(obj[0], obj[1])
    raise TypeError(f"cannot read torques from {type(obj).__name__}")


_STYLES = ("-", "--", "-.", ":")


def comparison_figure(
    rollouts: Mapping[str, Any],
    path: PathLike,
    title: str = "",
    joints: Sequence[int] = (0, 3),
    torque_max: Sequence[float] | np.ndarray | None = None,
    dpi: int = 120,
) -> str:
    """Torques of several runs overlaid, one panel per joint (default joint 1 of each arm).

    Parameters
    ----------
    rollouts : label -> Rollout (its controller output τ), :class:`TorqueSeries`,
        (t (N,), tau (N, 6)) pair or {"t": ..., "tau": ...}; e.g. {"open loop (inverse
        dynamics)": TorqueSeries.from_inverse_dynamics(system, traj), "closed loop": rollout}
    joints : indices 0-5 into the 6-vector [arm 1 joints 1-3, arm 2 joints 1-3]
    torque_max : (6,) limits drawn as ±dashed lines; default the first series that has them
    """
    series = {label: as_torque_series(v) for label, v in rollouts.items()}
    if not series:
        raise ValueError("comparison_figure needs at least one series")
    if torque_max is None:
        torque_max = next((s.torque_max for s in series.values() if s.torque_max is not None), None)
    tmax = None if torque_max is None else np.asarray(torque_max, dtype=float)
    fig, axes = new_figure(len(joints), height=2.6)
    for ax, j in zip(axes, joints, strict=True):
        arm, jj = divmod(int(j), 3)
        for k, (label, s) in enumerate(series.items()):
            ax.plot(
                s.t,
                s.tau[:, j],
                color=f"C{k % 10}",
                linestyle=_STYLES[k % len(_STYLES)],
                linewidth=1.5,
                label=label,
            )
        if tmax is not None and np.isfinite(tmax[j]):
            for sign in (-1.0, 1.0):
                ax.axhline(
                    sign * tmax[j],
                    color="0.3",
                    linestyle=(0, (5, 4)),
                    linewidth=1.0,
                    label="±torque limit" if sign > 0 else None,
                )
        sym = joint_symbol(r"\tau", arm + 1, jj + 1)
        ax.set_ylabel(f"{sym} arm {arm + 1} joint {jj + 1} [N m]")
        ax.legend(**LEGEND)
    fig.suptitle(title or "Joint torques compared")
    return save_figure(fig, path, dpi)
