"""The free path against the straight path in the x-y plane, with the arms drawn at a few poses.

Data in, file out: two references z(t) (the free-path plan and a straight-path one, e.g. the
time-optimal bound's), sampled here; joint angles from the model's inverse kinematics
(:meth:`DualArmSystem.joint_angles`, no simulation). The free path's poses are drawn light
(early) to dark (late) at equal fractions of its duration, the straight path's object at the
same fractions of its own duration as dashed outlines, both object-centre paths as lines.
Matplotlib object API only (no pyplot); the file is written atomically. Units: m, rad, s.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from dualarm.report.export import save_figure_atomic
from dualarm.report.scene import (
    BOX_EDGE,
    arm_points,
    base_scale,
    box_corners,
    draw_bases,
    new_scene,
    object_size,
    plane_axes,
)
from dualarm.report.style import PathLike

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from dualarm.model.system import DualArmSystem
    from dualarm.trajectory.trajectory import Trajectory

__all__ = ["free_path_figure"]


def _sample(system: DualArmSystem, traj: Trajectory, n: int) -> tuple[np.ndarray, np.ndarray]:
    """z (n, 3) uniformly in time over the reference, and q (n, 6) by inverse kinematics."""
    t = np.linspace(traj.t0, traj.t0 + traj.duration, n)
    z = traj(t)
    return z, system.joint_angles(z)


def _limits(system: DualArmSystem, pts: list[np.ndarray], pad: float = 0.06) -> tuple:
    s = base_scale(system)
    for arm in system.arms:
        b = np.asarray(arm.base, dtype=float)
        pts.append(np.array([b - [1.8 * s, 2.3 * s], b + [1.8 * s, 0.0]]))
    allp = np.concatenate([p.reshape(-1, 2) for p in pts])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    d = pad * float(max(hi - lo))
    return lo[0] - d, hi[0] + d, lo[1] - d, hi[1] + d


def _figure(limits: tuple, width: float) -> tuple[Figure, Axes]:
    fig, ax, _, _ = plane_axes(limits, width, margins=(0.75, 0.25, 1.05, 0.5))
    return fig, ax


def free_path_figure(
    system: DualArmSystem,
    free: Trajectory,
    straight: Trajectory,
    path: PathLike,
    *,
    poses: int = 5,
    labels: tuple[str, str] = ("free path", "straight path"),
    title: str | None = None,
    dpi: int = 120,
) -> str:
    """Write the x-y picture of ``free`` against ``straight``; returns the path written.

    Parameters
    ----------
    system : the model whose arms are drawn (inverse kinematics on its elbow branches)
    free, straight : the two references z(t) (for instance the free-path plan and the
        straight path's time-optimal bound), each from its start to its end
    poses : poses drawn (>= 2), at equal fractions of each reference's duration
    labels : legend names of the two references (their durations are appended)
    """
    if int(poses) < 2:
        raise ValueError(f"poses must be at least 2, got {poses}")
    n = 801
    zf, qf = _sample(system, free, n)
    zs, _ = _sample(system, straight, n)
    idx = np.round(np.linspace(0, n - 1, int(poses))).astype(int)
    size = object_size(system)
    pts = [p[idx] for p in arm_points(system, qf)]
    pts += [box_corners(size, zf[idx]), box_corners(size, zs[idx]), zf[:, :2], zs[:, :2]]
    fig, ax = _figure(_limits(system, pts), width=7.0)
    try:
        draw_bases(ax, system, base_scale(system))
        cm_arm = (colormaps["Blues"], colormaps["Reds"])
        for m, k in enumerate(idx):
            f = 0.35 + 0.65 * m / (len(idx) - 1)
            scene = new_scene(
                ax,
                system,
                colors=(cm_arm[0](f), cm_arm[1](f)),
                alpha=0.85,
                box_face=colormaps["YlOrBr"](0.15 + 0.5 * f),
                ghost=False,
                zorder=3.0 + m,
            )
            scene.update(system, qf[k], zf[k])
            if m != len(idx) - 1:
                for a in (*scene.links, scene.box):
                    a.set_label(None)
            ghost = Polygon(
                box_corners(size, zs[k]),
                closed=True,
                fill=False,
                edgecolor=BOX_EDGE,
                linestyle="--",
                linewidth=1.0,
                zorder=20,
                label=f"object on the {labels[1]}" if m == 0 else None,
            )
            ax.add_patch(ghost)
        ax.plot(zs[:, 0], zs[:, 1], color="0.35", linestyle="--", linewidth=1.3, zorder=21,
                label=f"{labels[1]}, T = {straight.duration:.4g} s")  # fmt: skip
        ax.plot(zf[:, 0], zf[:, 1], color="black", linewidth=1.6, zorder=22,
                label=f"{labels[0]}, T = {free.duration:.4g} s")  # fmt: skip
        ax.plot(zf[idx, 0], zf[idx, 1], "o", color="black", markersize=3.5, zorder=23)
        ax.plot(zs[idx, 0], zs[idx, 1], "o", color="0.35", markersize=3.5, zorder=23)
        frac = ", ".join(f"{v:.2g}" for v in np.linspace(0, 1, len(idx)))
        ax.set_title(
            title or f"{labels[0]} vs {labels[1]}: poses at t / T = {frac}", fontsize="medium"
        )
        handles, names = ax.get_legend_handles_labels()
        ax.legend(handles, names, loc="lower center", bbox_to_anchor=(0.5, 0.005),
                  bbox_transform=fig.transFigure, ncol=3, fontsize="small", frameon=False)  # fmt: skip
        return str(save_figure_atomic(fig, path, dpi=dpi))
    finally:
        fig.clear()
