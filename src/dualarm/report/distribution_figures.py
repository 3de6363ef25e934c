"""The figure of the load distribution (DESIGN §13): one motion's joint torques under the
paper's minimum-norm split and under the optimal internal wrench.

Data in, file out: the rollouts are computed elsewhere (``dualarm.study``). Matplotlib object
API only; the file is written atomically. Units: s, N m.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from dualarm.report.style import JOINT_COLORS, LEGEND, PathLike, new_figure, save_figure

if TYPE_CHECKING:
    from dualarm.sim.simulate import Rollout

__all__ = ["distribution_torques_figure"]

_STYLES: dict[str, dict[str, Any]] = {
    "min_norm": {"linestyle": (0, (4, 2)), "linewidth": 1.1},
    "optimal": {"linewidth": 1.5},
}
_LABELS = {"min_norm": "min_norm (E⁺, the paper's)", "optimal": "optimal internal wrench"}


def _joint_label(distribution: str, j: int) -> str | None:
    if distribution == "optimal":
        return f"joint {j + 1}"
    return f"dashed: {distribution}" if j == 0 else None


def distribution_torques_figure(
    rollouts: Mapping[str, Rollout], path: PathLike, title: str = "", dpi: int = 120
) -> str:
    """|τ_j| / τmax_j of each joint over time, one panel per arm, for each distribution's
    rollout of the same reference (``rollouts``: distribution -> rollout), dashed min_norm,
    solid optimal, against the limit 1; a third panel the largest ratio of each. The motion is
    the same (the internal wrench moves nothing), only the torques differ."""
    fig, axes = new_figure(3, height=2.3)
    for d, r in rollouts.items():
        ratio = np.abs(np.asarray(r.tau, dtype=float)) / np.asarray(r.limits["torque_max"])
        style = _STYLES.get(d, {})
        for i in range(2):
            for j in range(3):
                axes[i].plot(
                    r.t,
                    ratio[:, 3 * i + j],
                    color=JOINT_COLORS[j],
                    label=_joint_label(d, j),
                    **style,
                )
        axes[2].plot(
            r.t,
            np.nanmax(ratio, axis=1),
            color="tab:purple" if d == "optimal" else "0.35",
            label=f"{_LABELS.get(d, d)}: peak {float(np.nanmax(ratio)):.3f}",
            **style,
        )
    peak = max(float(np.nanmax(np.abs(r.tau) / r.limits["torque_max"])) for r in rollouts.values())
    for i, ax in enumerate(axes):
        ax.axhline(1.0, color="crimson", linestyle=(0, (5, 3)), linewidth=1.2, label="limit")
        ax.set_ylim(0.0, max(1.05, 1.02 * peak))
        ax.set_ylabel(
            f"arm {i + 1}: |τ| / τmax" if i < 2 else r"max$_j$ |$\tau_j$| / $\tau_{max,j}$"
        )
        ax.legend(**LEGEND)
    fig.suptitle(f"Torques under both load distributions, {title}")
    return save_figure(fig, path, dpi)
