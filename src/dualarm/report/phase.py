"""Figures of the fastest kinds: the phase plane ṡ(s) along the straight path, and the torques of
a verified motion against their limits.

Data in, files out: the curves and the rollout are computed elsewhere (``dualarm.study``).
Matplotlib object API only (no pyplot); files are written atomically. Units: s, N m.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from dualarm.report.style import (
    JOINT_COLORS,
    LEGEND,
    PathLike,
    joint_symbol,
    limit_lines,
    new_figure,
    save_figure,
)

if TYPE_CHECKING:
    from dualarm.sim.simulate import Rollout

__all__ = ["phase_plane_figure", "torque_limits_figure"]

_STYLES = {"bound": dict(color="0.2", linestyle=(0, (5, 3)), linewidth=1.6)}


def phase_plane_figure(
    curves: Mapping[str, tuple[np.ndarray, np.ndarray]],
    path: PathLike,
    title: str = "",
    dpi: int = 120,
) -> str:
    """ṡ against s for each labelled curve (s (N,), ṡ (N,) [1/s]), one panel.

    A label starting with "bound" is drawn dashed and dark (the time-optimal bound: every
    feasible time law lies under it where torques bind).
    """
    if not curves:
        raise ValueError("phase_plane_figure needs at least one curve")
    fig, axes = new_figure(1, height=4.2, width=8.0)
    ax = axes[0]
    for k, (label, (s, sd)) in enumerate(curves.items()):
        s, sd = np.asarray(s, dtype=float), np.asarray(sd, dtype=float)
        if s.shape != sd.shape or s.ndim != 1:
            raise ValueError(f"curve {label!r} needs s and ṡ of one shape (N,)")
        style = _STYLES["bound"] if label.startswith("bound") else dict(color=f"C{k % 10}")
        ax.plot(s, sd, label=label, **style)
    ax.set_xlabel("path parameter s (0 at the start, 1 at the goal)")
    ax.set_ylabel(r"path velocity $\dot s$ [1/s]")
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(bottom=0.0)
    ax.legend(**LEGEND)
    fig.suptitle(title or "Phase plane along the straight path")
    return save_figure(fig, path, dpi)


def torque_limits_figure(
    rollout: Rollout,
    path: PathLike,
    title: str = "",
    binding: Mapping[str, Any] | None = None,
    dpi: int = 120,
) -> str:
    """The controller's torques of a rollout against their limits: one panel per arm (τ and
    ±τmax), and a third panel with max_j |τ_j| / τmax_j over time against 1."""
    tau = np.asarray(rollout.tau, dtype=float)
    tmax = np.asarray(rollout.limits["torque_max"], dtype=float)
    t = rollout.t
    fig, axes = new_figure(3, height=2.3)
    for i in range(2):
        ax = axes[i]
        sl = slice(3 * i, 3 * i + 3)
        syms = [joint_symbol(r"\tau", i + 1, j + 1) for j in range(3)]
        for j in range(3):
            ax.plot(t, tau[:, 3 * i + j], color=JOINT_COLORS[j], label=syms[j])
        limit_lines(ax, -tmax[sl], tmax[sl], "±torque limit", [f"±{s} limit" for s in syms])
        b = binding or {}
        if b.get("kind") == "torque" and int(b["arm"]) == i + 1:
            ax.plot(
                [float(b["time"])],
                [float(b["value"])],
                marker="o",
                markersize=10,
                markerfacecolor="none",
                markeredgecolor="crimson",
                linestyle="none",
                label=f"binding at t = {float(b['time']):.3f} s",
            )
        ax.set_ylabel(f"arm {i + 1} torque [N m]")
        ax.legend(**LEGEND)
    ratio = np.nanmax(np.abs(tau) / tmax, axis=1)
    ax = axes[2]
    ax.plot(t, ratio, color="tab:purple", label=r"max$_j$ |$\tau_j$| / $\tau_{max,j}$")
    ax.axhline(1.0, color="crimson", linestyle=(0, (5, 3)), linewidth=1.2, label="limit")
    ax.set_ylabel("torque / limit")
    ax.set_ylim(0.0, max(1.05, float(np.nanmax(ratio)) * 1.02))
    ax.legend(**LEGEND)
    tr = rollout.trajectory
    fig.suptitle(
        title or f"{rollout.scenario}: {tr.kind}, $T_f$ = {tr.duration:.4g} s, torques vs limits"
    )
    return save_figure(fig, path, dpi)
