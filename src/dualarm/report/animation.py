"""Pictures of the robot: one pose (:func:`draw_frame`), an animated GIF of a rollout
(:func:`animate`) and several poses overlaid (:func:`snapshot_figure`).

The arms are drawn from their joint angles (forward kinematics of the plant's geometry), the
object as a filled box of the scenario's size centred at z = (x, y) and turned by θ, the
reference pose z_d as a dashed outline. Matplotlib object API only (no pyplot); files are
written atomically. Units: m, rad, s.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from matplotlib import colormaps
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import ListedColormap, Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from dualarm.report.export import atomic_path, save_figure_atomic

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes

    from dualarm.model.system import DualArmSystem
    from dualarm.sim.simulate import Rollout

PathLike = str | os.PathLike[str]

__all__ = ["animate", "box_corners", "draw_frame", "frame_indices", "snapshot_figure"]

ARM_COLORS = ("tab:blue", "tab:red")
BOX_FACE = "burlywood"
BOX_EDGE = "saddlebrown"


def box_corners(size: tuple[float, float] | np.ndarray, z: np.ndarray) -> np.ndarray:
    """(..., 4, 2) corners of a box of ``size`` (width along x_v, height along y_v) [m]
    centred at z[..., :2] and turned by z[..., 2] [rad], counter-clockwise."""
    z = np.asarray(z, dtype=float)
    w, h = 0.5 * float(size[0]), 0.5 * float(size[1])
    local = np.array([[-w, -h], [w, -h], [w, h], [-w, h]])
    c, s = np.cos(z[..., 2])[..., None], np.sin(z[..., 2])[..., None]
    x = z[..., None, 0] + c * local[:, 0] - s * local[:, 1]
    y = z[..., None, 1] + s * local[:, 0] + c * local[:, 1]
    return np.stack([x, y], axis=-1)


def _arm_points(system: DualArmSystem, q: np.ndarray) -> list[np.ndarray]:
    """Per arm (..., 4, 2): base, joints 2 and 3, end-effector [m]."""
    q = np.asarray(q, dtype=float)
    return [arm.joint_positions(q[..., 3 * i : 3 * i + 3]) for i, arm in enumerate(system.arms)]


def _object_size(system: DualArmSystem) -> tuple[float, float]:
    size = system.scenario.object.size
    return float(size[0]), float(size[1])


@dataclass
class _Scene:
    """The artists of one drawn pose, updatable for animation frames."""

    links: list
    joints: list
    box: Polygon
    ghost: Polygon | None

    def update(self, system: DualArmSystem, q: np.ndarray, z: np.ndarray, z_ref=None) -> list:
        size = _object_size(system)
        for pts, link, joint in zip(_arm_points(system, q), self.links, self.joints, strict=True):
            link.set_data(pts[:, 0], pts[:, 1])
            joint.set_data(pts[:3, 0], pts[:3, 1])
        self.box.set_xy(box_corners(size, z))
        artists: list = [*self.links, *self.joints, self.box]
        if self.ghost is not None:
            if z_ref is None:
                self.ghost.set_visible(False)
            else:
                self.ghost.set_visible(True)
                self.ghost.set_xy(box_corners(size, z_ref))
            artists.append(self.ghost)
        return artists


def _draw_bases(ax: Axes, system: DualArmSystem, scale: float) -> list:
    """A grey pedestal and hatched ground under each arm's base."""
    out = []
    for arm in system.arms:
        bx, by = (float(v) for v in arm.base)
        s = scale
        tri = Polygon(
            [[bx, by], [bx - s, by - 1.6 * s], [bx + s, by - 1.6 * s]],
            closed=True,
            facecolor="0.55",
            edgecolor="0.2",
            zorder=1,
        )
        ground = Polygon(
            [
                [bx - 1.8 * s, by - 1.6 * s],
                [bx + 1.8 * s, by - 1.6 * s],
                [bx + 1.8 * s, by - 2.3 * s],
                [bx - 1.8 * s, by - 2.3 * s],
            ],
            closed=True,
            facecolor="none",
            edgecolor="0.3",
            hatch="////",
            linewidth=0.8,
            zorder=1,
        )
        ax.add_patch(tri)
        ax.add_patch(ground)
        out += [tri, ground]
    return out


def _new_scene(
    ax: Axes,
    system: DualArmSystem,
    *,
    colors: tuple[str, str] | None = None,
    alpha: float = 1.0,
    box_face: str | None = None,
    ghost: bool = True,
    zorder: float = 3.0,
) -> _Scene:
    colors = colors or ARM_COLORS
    links, joints = [], []
    for i in range(2):
        (link,) = ax.plot(
            [],
            [],
            color=colors[i],
            linewidth=6,
            solid_capstyle="round",
            alpha=alpha,
            zorder=zorder,
            label=f"arm {i + 1}",
        )
        (joint,) = ax.plot(
            [],
            [],
            linestyle="none",
            marker="o",
            markersize=6,
            markerfacecolor="white",
            markeredgecolor="0.1",
            alpha=alpha,
            zorder=zorder + 0.2,
        )
        links.append(link)
        joints.append(joint)
    box = Polygon(
        np.zeros((4, 2)),
        closed=True,
        facecolor=box_face or BOX_FACE,
        edgecolor=BOX_EDGE,
        linewidth=1.5,
        alpha=alpha,
        zorder=zorder - 0.5,
        label="object",
    )
    ax.add_patch(box)
    gh = None
    if ghost:
        gh = Polygon(
            np.zeros((4, 2)),
            closed=True,
            fill=False,
            edgecolor="0.25",
            linestyle="--",
            linewidth=1.2,
            zorder=zorder + 0.5,
            label="reference $z_d$",
        )
        ax.add_patch(gh)
    return _Scene(links, joints, box, gh)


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
    scene = _new_scene(ax, system, colors=colors, alpha=alpha, ghost=z_ref is not None)
    artists: list[Artist] = scene.update(system, q, z, z_ref)
    if bases:
        artists += _draw_bases(ax, system, _base_scale(system))
    ax.set_aspect("equal")
    return artists


def _base_scale(system: DualArmSystem) -> float:
    reach = max(float(np.sum(arm.lengths)) for arm in system.arms)
    return 0.04 * reach


def _scene_limits(system: DualArmSystem, rollout: Rollout, margin: float = 0.08):
    """(xmin, xmax, ymin, ymax) covering every arm, box and reference pose of the rollout."""
    size = _object_size(system)
    pts = [p.reshape(-1, 2) for p in _arm_points(system, rollout.q)]
    pts.append(box_corners(size, rollout.z).reshape(-1, 2))
    pts.append(box_corners(size, rollout.z_ref).reshape(-1, 2))
    s = _base_scale(system)
    for arm in system.arms:
        b = np.asarray(arm.base, dtype=float)
        pts.append(np.array([b - [1.8 * s, 2.3 * s], b + [1.8 * s, 0.0]]))
    allp = np.concatenate(pts)
    allp = allp[np.all(np.isfinite(allp), axis=1)]
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = margin * float(max(hi - lo))
    return lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad


def _scene_figure(
    system: DualArmSystem, rollout: Rollout, width: float, colorbar: bool = False
) -> tuple[Figure, Axes, Axes | None]:
    """Figure with one equal-aspect axes whose fixed limits cover the whole motion.

    Margins are fixed in inches (no layout engine, so that animation frames draw once each):
    title above, x label and legend below, optional colour bar on the right.
    """
    x0, x1, y0, y1 = _scene_limits(system, rollout)
    left, right, bottom, top = 0.75, 0.25, 1.0, 0.45
    cb_w = 0.95 if colorbar else 0.0
    ax_w = width - left - right - cb_w
    ax_h = ax_w * (y1 - y0) / (x1 - x0)
    height = ax_h + bottom + top
    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    ax = fig.add_axes((left / width, bottom / height, ax_w / width, ax_h / height))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.25)
    cax = None
    if colorbar:
        cax = fig.add_axes(
            ((left + ax_w + 0.2) / width, bottom / height, 0.15 / width, ax_h / height)
        )
    return fig, ax, cax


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
    fig, ax, _ = _scene_figure(system, rollout, width=6.0)
    try:
        ax.set_title(_title(rollout), fontsize="medium")
        _draw_bases(ax, system, _base_scale(system))
        scene = _new_scene(ax, system, ghost=True)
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
        fig.canvas.draw_idle = lambda *args, **kwargs: None
        with atomic_path(path, suffix=".gif") as tmp:
            anim = FuncAnimation(fig, update, frames=idx, blit=False, repeat=False)
            anim.save(str(tmp), writer=PillowWriter(fps=fps), dpi=dpi)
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
    fig, ax, cax = _scene_figure(system, rollout, width=7.0, colorbar=True)
    try:
        ax.set_title(f"{len(idx)} poses, {_title(rollout)}", fontsize="medium")
        _draw_bases(ax, system, _base_scale(system))
        t0, t1 = float(rollout.t[0]), float(rollout.t[-1])
        norm = Normalize(t0, t1 if t1 > t0 else t0 + 1.0)
        cm_arm = (colormaps["Blues"], colormaps["Reds"])
        cm_box = colormaps["YlOrBr"]
        for m, k in enumerate(idx):
            f = 0.35 + 0.65 * float(norm(rollout.t[k]))
            colors = (cm_arm[0](f), cm_arm[1](f))
            scene = _new_scene(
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
