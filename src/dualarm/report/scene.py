"""The robot drawn on matplotlib axes: arms from their joint angles, bases, the object box and
the reference pose, and a figure whose fixed limits cover a whole rollout.

Used by :mod:`dualarm.report.animation`. The arms are drawn with forward kinematics of the
plant's geometry, the object as a filled box of the scenario's size centred at z = (x, y) and
turned by θ, the reference pose z_d as a dashed outline. Matplotlib object API only (no
pyplot). Units: m, rad.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from dualarm.report.style import ARM_COLORS

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.lines import Line2D

    from dualarm.model.system import DualArmSystem
    from dualarm.sim.simulate import Rollout

__all__ = [
    "BOX_EDGE",
    "BOX_FACE",
    "Scene",
    "arm_points",
    "base_scale",
    "box_corners",
    "draw_bases",
    "new_scene",
    "object_size",
    "scene_figure",
    "scene_limits",
]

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


def arm_points(system: DualArmSystem, q: np.ndarray) -> list[np.ndarray]:
    """Per arm (..., 4, 2): base, joints 2 and 3, end-effector [m]."""
    q = np.asarray(q, dtype=float)
    return [arm.joint_positions(q[..., 3 * i : 3 * i + 3]) for i, arm in enumerate(system.arms)]


def object_size(system: DualArmSystem) -> tuple[float, float]:
    """Width and height of the scenario's object [m]."""
    size = system.scenario.object.size
    return float(size[0]), float(size[1])


@dataclass
class Scene:
    """The artists of one drawn pose, updatable for animation frames."""

    links: list[Line2D]
    joints: list[Line2D]
    box: Polygon
    ghost: Polygon | None

    def update(
        self,
        system: DualArmSystem,
        q: np.ndarray,
        z: np.ndarray,
        z_ref: np.ndarray | None = None,
    ) -> list[Artist]:
        """Move the artists to joint angles ``q`` (6,) and object pose ``z`` (3,); the ghost
        to ``z_ref`` (hidden when None). Returns the artists."""
        size = object_size(system)
        for pts, link, joint in zip(arm_points(system, q), self.links, self.joints, strict=True):
            link.set_data(pts[:, 0], pts[:, 1])
            joint.set_data(pts[:3, 0], pts[:3, 1])
        self.box.set_xy(box_corners(size, z))
        artists: list[Artist] = [*self.links, *self.joints, self.box]
        if self.ghost is not None:
            if z_ref is None:
                self.ghost.set_visible(False)
            else:
                self.ghost.set_visible(True)
                self.ghost.set_xy(box_corners(size, z_ref))
            artists.append(self.ghost)
        return artists


def draw_bases(ax: Axes, system: DualArmSystem, scale: float) -> list[Polygon]:
    """A grey pedestal and hatched ground under each arm's base (``scale``: pedestal half
    width [m], see :func:`base_scale`)."""
    out: list[Polygon] = []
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


def new_scene(
    ax: Axes,
    system: DualArmSystem,
    *,
    colors: tuple[Any, Any] | None = None,
    alpha: float = 1.0,
    box_face: Any = None,
    ghost: bool = True,
    zorder: float = 3.0,
) -> Scene:
    """Empty artists of one pose on ``ax`` (arms, joints, box, and the reference ghost when
    ``ghost``), to be placed with :meth:`Scene.update`."""
    colors = colors or ARM_COLORS
    links: list[Line2D] = []
    joints: list[Line2D] = []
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
    return Scene(links, joints, box, gh)


def base_scale(system: DualArmSystem) -> float:
    """Size of the base pedestals [m]: 4 % of the longer arm's reach."""
    reach = max(float(np.sum(arm.lengths)) for arm in system.arms)
    return 0.04 * reach


def scene_limits(
    system: DualArmSystem, rollout: Rollout, margin: float = 0.08
) -> tuple[float, float, float, float]:
    """(xmin, xmax, ymin, ymax) covering every arm, box and reference pose of the rollout."""
    size = object_size(system)
    pts = [p.reshape(-1, 2) for p in arm_points(system, rollout.q)]
    pts.append(box_corners(size, rollout.z).reshape(-1, 2))
    pts.append(box_corners(size, rollout.z_ref).reshape(-1, 2))
    s = base_scale(system)
    for arm in system.arms:
        b = np.asarray(arm.base, dtype=float)
        pts.append(np.array([b - [1.8 * s, 2.3 * s], b + [1.8 * s, 0.0]]))
    allp = np.concatenate(pts)
    allp = allp[np.all(np.isfinite(allp), axis=1)]
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = margin * float(max(hi - lo))
    return lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad


def plane_axes(
    limits: tuple[float, float, float, float],
    width: float,
    margins: tuple[float, float, float, float] = (0.75, 0.25, 1.0, 0.45),
    right_extra: float = 0.0,
) -> tuple[Figure, Axes, float, float]:
    """A figure ``width`` inches wide with one equal-aspect x-y axes [m] over ``limits``
    (x0, x1, y0, y1), its margins (left, right, bottom, top) fixed in inches (no layout engine,
    so that animation frames draw once each), ``right_extra`` inches kept free on the right;
    returns the figure, the axes, the axes' width and the figure's height [in]."""
    x0, x1, y0, y1 = limits
    left, right, bottom, top = margins
    ax_w = width - left - right - right_extra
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
    return fig, ax, ax_w, height


def scene_figure(
    system: DualArmSystem, rollout: Rollout, width: float, colorbar: bool = False
) -> tuple[Figure, Axes, Axes | None]:
    """Figure with one equal-aspect axes whose fixed limits cover the whole motion: title
    above, x label and legend below, optional colour bar on the right (:func:`plane_axes`)."""
    left, bottom = 0.75, 1.0
    fig, ax, ax_w, height = plane_axes(
        scene_limits(system, rollout), width, right_extra=0.95 if colorbar else 0.0
    )
    cax = None
    if colorbar:
        ax_h = height - bottom - 0.45
        cax = fig.add_axes(
            ((left + ax_w + 0.2) / width, bottom / height, 0.15 / width, ax_h / height)
        )
    return fig, ax, cax
