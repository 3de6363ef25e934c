"""Pictures of the robot: one pose (:func:`draw_frame`), an animated GIF of a rollout
(:func:`animate`) and several poses overlaid (:func:`snapshot_figure`).

The arms are drawn from their joint angles (forward kinematics of the plant's geometry), the
object as a filled box of the scenario's size centred at z = (x, y) and turned by θ, the
reference pose z_d as a dashed outline. Matplotlib object API only (no pyplot); files are
written atomically. Units: m, rad, s. The drawing of one scene is in
:mod:`dualarm.report.scene`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib import colormaps
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.cm import ScalarMappable
from matplotlib.colors import ListedColormap, Normalize

from dualarm.report.export import atomic_path, save_figure_atomic
from dualarm.report.scene import base_scale, box_corners, draw_bases, new_scene, scene_figure
from dualarm.report.style import PathLike

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes

    from dualarm.model.system import DualArmSystem
    from dualarm.sim.simulate import Rollout

__all__ = ["animate", "box_corners", "draw_frame", "frame_indices", "snapshot_figure"]


def draw_frame(
    ax: Axes,
    system: DualArmSystem,
    q: np.ndarray,
    z: np.ndarray,
    z_ref: np.ndarray | None = None,
    *,
    colors: tuple[str, str] | None = None,
    alpha: float = 1.0,
    bases: bool = True,
) -> list[Artist]:
    """Draw one pose on ``ax``: links as thick lines, joints as dots, the bases, the object
    (filled box) and, when given, the reference pose ``z_ref`` as a dashed outline.

    Parameters
    ----------
    q : (6,) joint angles [rad]; z, z_ref : (3,) object pose [x, y, θ] [m, m, rad]
    colors : colours of arm 1 and arm 2; alpha : opacity of arms and box
    bases : draw the base pedestals (once per axes when overlaying poses)

    Returns the created artists. Axis limits and aspect are left to the caller.
    """
    scene = new_scene(ax, system, colors=colors, alpha=alpha, ghost=z_ref is not None)
    artists: list[Artist] = scene.update(system, q, z, z_ref)
    if bases:
        artists += draw_bases(ax, system, base_scale(system))
    ax.set_aspect("equal")
    return artists


def frame_indices(t: np.ndarray, fps: float = 25, speed: float = 1.0) -> np.ndarray:
    """Sample indices of the animation frames: one every ``speed / fps`` seconds of simulated
    time from t[0] (the nearest sample), plus the last sample when the step does not land on it.
    """
    if not (fps > 0 and speed > 0):
        raise ValueError(f"fps and speed must be positive, got {fps}, {speed}")
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        raise ValueError("the rollout has no samples")
    step = speed / fps
    n = int(np.floor((t[-1] - t[0]) / step + 1e-9)) + 1
    targets = t[0] + step * np.arange(n)
    idx = np.clip(np.searchsorted(t, targets), 0, len(t) - 1)
    prev = np.clip(idx - 1, 0, len(t) - 1)
    idx = np.where(np.abs(t[prev] - targets) < np.abs(t[idx] - targets), prev, idx)
    idx = np.unique(idx)
    if idx[-1] != len(t) - 1:
        idx = np.append(idx, len(t) - 1)
    return idx


def _legend_below(ax: Axes) -> None:
    """Legend under the axes, so it never hides the robot."""
    handles, labels = ax.get_legend_handles_labels()
    ax.legend(
        handles,
        labels,
        loc="lower center",
        bbox_to_anchor=(0.5, 0.01),
        bbox_transform=ax.figure.transFigure,
        ncol=min(5, max(1, len(labels))),
        fontsize="small",
        frameon=False,
    )


def _title(rollout: Rollout) -> str:
    tr = rollout.trajectory
    return f"scenario {rollout.scenario}: {tr.kind} trajectory, $T_f$ = {tr.duration:.4g} s"


def animate(
    system: DualArmSystem,
    rollout: Rollout,
    path: PathLike,
    fps: float = 25,
    speed: float = 1.0,
    dpi: int = 80,
) -> str:
    """Write an animated GIF of the rollout: both arms carrying the object, the reference
    pose as a dashed ghost, a time stamp, fixed limits covering the whole motion.

    Parameters
    ----------
    fps : frames per second of the GIF; speed : simulated seconds per real second (frames are
        the samples nearest to every ``speed / fps`` s, see :func:`frame_indices`)
    """
    idx = frame_indices(rollout.t, fps, speed)
    fig, ax, _ = scene_figure(system, rollout, width=6.0)
    try:
        ax.set_title(_title(rollout), fontsize="medium")
        draw_bases(ax, system, base_scale(system))
        scene = new_scene(ax, system, ghost=True)
        stamp = ax.text(
            0.02,
            0.97,
            "",
            transform=ax.transAxes,
            va="top",
            ha="left",
            family="monospace",
            bbox=dict(facecolor="white", edgecolor="0.7", alpha=0.85),
        )
        _legend_below(ax)

        def update(k: int) -> list:
            artists = scene.update(system, rollout.q[k], rollout.z[k], rollout.z_ref[k])
            stamp.set_text(f"t = {rollout.t[k]:6.3f} s")
            return [*artists, stamp]

        # Saving grabs each frame with savefig, which draws it; the extra draw_idle that
        # FuncAnimation requests after every frame is wasted work on this private canvas.
        fig.canvas.draw_idle = lambda *args, **kwargs: None  # type: ignore[method-assign]
        with atomic_path(path, suffix=".gif") as tmp:
            anim = FuncAnimation(fig, update, frames=idx, blit=False, repeat=False)
            writer = PillowWriter(fps=fps)  # type: ignore[arg-type]  # a float rate works
            anim.save(str(tmp), writer=writer, dpi=dpi)
    finally:
        fig.clear()
    return str(path)


def snapshot_figure(
    system: DualArmSystem, rollout: Rollout, path: PathLike, n: int = 6, dpi: int = 120
) -> str:
    """Write a still picture of ``n`` poses evenly spaced in time overlaid, light (early) to
    dark (late), with the object's path and its reference; a colour bar gives the time."""
    if n < 1:
        raise ValueError(f"n must be at least 1, got {n}")
    N = len(rollout.t)
    idx = np.unique(np.round(np.linspace(0, N - 1, n)).astype(int))
    fig, ax, cax = scene_figure(system, rollout, width=7.0, colorbar=True)
    try:
        ax.set_title(f"{len(idx)} poses, {_title(rollout)}", fontsize="medium")
        draw_bases(ax, system, base_scale(system))
        t0, t1 = float(rollout.t[0]), float(rollout.t[-1])
        norm = Normalize(t0, t1 if t1 > t0 else t0 + 1.0)
        cm_arm = (colormaps["Blues"], colormaps["Reds"])
        cm_box = colormaps["YlOrBr"]
        for m, k in enumerate(idx):
            f = 0.35 + 0.65 * float(norm(rollout.t[k]))
            colors = (cm_arm[0](f), cm_arm[1](f))
            scene = new_scene(
                ax,
                system,
                colors=colors,
                alpha=0.9,
                box_face=cm_box(0.15 + 0.5 * f),
                ghost=False,
                zorder=3.0 + m,
            )
            scene.update(system, rollout.q[k], rollout.z[k])
            if m != len(idx) - 1:
                for a in (*scene.links, scene.box):
                    a.set_label(None)
        ax.plot(
            rollout.z_ref[:, 0],
            rollout.z_ref[:, 1],
            color="0.3",
            linestyle="--",
            linewidth=1.0,
            label="reference path",
            zorder=20,
        )
        ax.plot(
            rollout.z[:, 0],
            rollout.z[:, 1],
            color="black",
            linewidth=1.0,
            label="object centre",
            zorder=21,
        )
        _legend_below(ax)
        greys = ListedColormap(colormaps["Greys"](np.linspace(0.35, 1.0, 256)))
        sm = ScalarMappable(norm=norm, cmap=greys)
        cb = fig.colorbar(sm, cax=cax)
        cb.set_label("time t [s]")
        cb.set_ticks(np.asarray(rollout.t)[idx])
        cb.ax.set_yticklabels([f"{rollout.t[k]:.2f}" for k in idx])
        return str(save_figure_atomic(fig, path, dpi=dpi))
    finally:
        fig.clear()
