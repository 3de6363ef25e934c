"""Figures of a sweep's results table (data in, files out): T_f over the axes, one panel per
trajectory kind.

- One axis: T_f against the axis value (a line per kind's panel); cases without an answer are
  marked along the bottom (infeasible, invalid, error).
- Two axes or more: a heat map of T_f over the first two axes, one figure per combination of
  the other axes' values (at most :data:`MAX_MAPS`). Over a workspace grid (the axes
  ``task.goal[0]`` and ``task.goal[1]``) the map is drawn in the robot's plane, equal aspect,
  with the arms and the object at the start pose (:mod:`dualarm.report.scene`) and every cell
  at its goal position; cells without an answer are marked: unreachable or otherwise invalid
  goals grey with a cross hatch, infeasible ones dark with a slanted hatch, errors red. Maps of
  up to :data:`MAX_ANNOTATED` cells a side write each cell's T_f in it; axis labels carry the
  key's unit where it has one (:mod:`dualarm.report.axis_units`).

Units: T_f in s, positions in m.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap, LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import FuncFormatter

from dualarm.errors import DualArmError
from dualarm.report.axis_units import axis_label
from dualarm.report.scene import base_scale, draw_bases, new_scene
from dualarm.report.style import LEGEND, save_figure
from dualarm.schema import is_number

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from dualarm.model.system import DualArmSystem

__all__ = ["MAX_MAPS", "STATUS_STYLE", "sweep_figures"]

MAX_MAPS = 16
LOG_SPAN = 4.0
MAX_TICKS = 12
MAX_ANNOTATED = 12
"""Heat maps with at most this many cells a side carry each cell's T_f as text."""
WORKSPACE = ("task.goal[0]", "task.goal[1]")
STATUS_STYLE = {  # status: (face colour, hatch, marker, legend label)
    "infeasible": ("0.35", "//", "v", "infeasible"),
    "invalid": ("0.82", "xx", "x", "invalid (unreachable or bad value)"),
    "error": ("tab:red", "..", "*", "error"),
}


def sweep_figures(
    rows: Sequence[Mapping[str, Any]],
    axes: Sequence[str],
    kinds: Sequence[str],
    out_dir: str | Path,
    *,
    system: DualArmSystem | None = None,
    dpi: int = 120,
) -> list[str]:
    """Write the figures of a sweep table into ``out_dir``; returns the paths.

    ``rows``: table rows (``status``, ``duration``, ``trajectory`` and one value per axis
    column); ``axes``: the axis columns in spec order; ``system``: the base scenario's model,
    to draw the arms over a workspace grid (None: no arms).
    """
    out = Path(out_dir)
    if len(axes) == 1:
        return [_lines(rows, axes[0], kinds, out / "sweep_lines.png", dpi)]
    if len(axes) < 2:
        return []
    extra = list(axes[2:])
    combos = list(itertools.product(*(_levels(rows, c) for c in extra)))
    files = []
    for n, combo in enumerate(combos[:MAX_MAPS]):
        sub = [r for r in rows if all(_same(r[c], v) for c, v in zip(extra, combo, strict=True))]
        title = ", ".join(f"{c} = {_fmt(v)}" for c, v in zip(extra, combo, strict=True))
        name = "sweep_map.png" if not extra else f"sweep_map_{n:02d}.png"
        files.append(_map(sub, axes[0], axes[1], kinds, out / name, title, system, dpi))
    return files


# ---- one axis ---------------------------------------------------------------------------------
def _lines(
    rows: Sequence[Mapping[str, Any]], col: str, kinds: Sequence[str], path: Path, dpi: int
) -> str:
    levels = _levels(rows, col)
    numeric = _numeric(levels)
    fig = Figure(figsize=(7.5, 0.9 + 2.4 * len(kinds)), layout="constrained")
    FigureCanvasAgg(fig)
    axs = fig.subplots(len(kinds), 1, sharex=True, squeeze=False)[:, 0]
    for ax, kind in zip(axs, kinds, strict=True):
        pts = [r for r in rows if r["trajectory"] == kind]
        x = [_position(r[col], levels, numeric) for r in pts]
        ok = [(xi, r["duration"]) for xi, r in zip(x, pts, strict=True) if r["status"] == "ok"]
        if ok:
            ox, oy = zip(*sorted(ok), strict=True)
            ax.plot(ox, oy, "o-", color="tab:blue", label="$T_f$")
        for status, (color, _, marker, label) in STATUS_STYLE.items():
            bad = [xi for xi, r in zip(x, pts, strict=True) if r["status"] == status]
            if bad:
                ax.plot(
                    bad,
                    np.zeros(len(bad)),
                    linestyle="none",
                    marker=marker,
                    color=color,
                    transform=ax.get_xaxis_transform(),
                    clip_on=False,
                    label=label,
                )
        ax.set_ylabel(f"{kind}: $T_f$ [s]")
        ax.grid(True, alpha=0.3)
        ax.legend(**LEGEND)
    if numeric and _geometric(levels):
        axs[-1].set_xscale("log")
    if not numeric:
        axs[-1].set_xticks(range(len(levels)), [_fmt(v) for v in levels], rotation=30)
    axs[-1].set_xlabel(axis_label(col))
    fig.suptitle(f"Minimum time over {col}")
    return save_figure(fig, path, dpi)


# ---- two axes ---------------------------------------------------------------------------------
def _map(
    rows: Sequence[Mapping[str, Any]],
    cx: str,
    cy: str,
    kinds: Sequence[str],
    path: Path,
    title: str,
    system: DualArmSystem | None,
    dpi: int,
) -> str:
    workspace = {cx, cy} == set(WORKSPACE)
    if workspace and cx != WORKSPACE[0]:
        cx, cy = cy, cx
    lx, ly = _levels(rows, cx), _levels(rows, cy)
    ex, ey = _edges(lx), _edges(ly)
    grids = {k: _grid(rows, k, cx, cy, lx, ly) for k in kinds}
    ok = [g[0][np.isfinite(g[0])] for g in grids.values()]
    allv = np.concatenate(ok) if ok else np.array([])
    norm = _norm(allv)
    width = 4.6 * len(kinds) + 1.6
    fig = Figure(figsize=(width, 5.2), layout="constrained")
    FigureCanvasAgg(fig)
    axs = fig.subplots(1, len(kinds), squeeze=False)[0]
    mesh = None
    for ax, kind in zip(axs, kinds, strict=True):
        T, status = grids[kind]
        mesh = ax.pcolormesh(ex, ey, np.ma.masked_invalid(T), cmap="viridis", norm=norm, zorder=0.5)
        _mark(ax, ex, ey, status)
        if workspace and system is not None:
            _draw_start(ax, system, ex, ey)
        else:
            _axis_ticks(ax, lx, ex, "x")
            _axis_ticks(ax, ly, ey, "y")
        _annotate(ax, T, lx, ly, ex, ey, norm)
        ax.set_xlabel("goal x [m]" if workspace else axis_label(cx))
        ax.set_ylabel("goal y [m]" if workspace else axis_label(cy))
        ax.set_title(kind)
    if mesh is not None:
        cb = fig.colorbar(mesh, ax=list(axs), label="minimum time $T_f$ [s]", shrink=0.85)
        plain = FuncFormatter(lambda v, _: f"{v:g}")
        cb.ax.yaxis.set_major_formatter(plain)
        cb.ax.yaxis.set_minor_formatter(plain)
    handles = [
        Patch(facecolor=c, hatch=h, edgecolor="0.15", label=lab)
        for s, (c, h, _, lab) in STATUS_STYLE.items()
        if any((g[1] == s).any() for g in grids.values())
    ]
    if handles:
        fig.legend(
            handles=handles, loc="outside lower center", ncols=len(handles), fontsize="small"
        )
    head = (
        "Minimum-time map over the goal position"
        if workspace
        else f"Minimum time over {cx} and {cy}"
    )
    fig.suptitle(head + (f"\n{title}" if title else ""))
    return save_figure(fig, path, dpi)


def _grid(
    rows: Sequence[Mapping[str, Any]], kind: str, cx: str, cy: str, lx: list[Any], ly: list[Any]
) -> tuple[np.ndarray, np.ndarray]:
    """(T_f, status) on the (len(ly), len(lx)) grid; NaN and '' where no answer."""
    T = np.full((len(ly), len(lx)), np.nan)
    status = np.full((len(ly), len(lx)), "", dtype=object)
    for r in rows:
        if r["trajectory"] != kind:
            continue
        i, j = _index(ly, r[cy]), _index(lx, r[cx])
        status[i, j] = r["status"]
        if r["status"] == "ok" and r["duration"] is not None:
            T[i, j] = r["duration"]
    return T, status


def _annotate(
    ax: Axes,
    T: np.ndarray,
    lx: list[Any],
    ly: list[Any],
    ex: np.ndarray,
    ey: np.ndarray,
    norm: Normalize,
) -> None:
    """Each answered cell's T_f [s] at its centre (grids up to MAX_ANNOTATED a side), white on
    the dark end of the colour scale, black on the light end."""
    if len(lx) > MAX_ANNOTATED or len(ly) > MAX_ANNOTATED:
        return
    cx, cy = _centres(lx, ex), _centres(ly, ey)
    size = "small" if max(len(lx), len(ly)) <= 6 else "x-small"
    for i, j in zip(*np.nonzero(np.isfinite(T)), strict=True):
        v = float(T[i, j])
        color = "white" if float(norm(v)) < 0.6 else "black"
        ax.text(cx[j], cy[i], f"{v:.4g}", ha="center", va="center", color=color,
                fontsize=size, zorder=4)  # fmt: skip


def _centres(levels: list[Any], edges: np.ndarray) -> np.ndarray:
    """Where each level's cell is centred on its axis: the level itself when numeric."""
    if _numeric(levels):
        return np.asarray(levels, dtype=float)
    return 0.5 * (edges[:-1] + edges[1:])


def _mark(ax: Axes, ex: np.ndarray, ey: np.ndarray, status: np.ndarray) -> None:
    """Hatched cells for every status other than ok."""
    for s, (color, hatch, _, _) in STATUS_STYLE.items():
        mask = status == s
        if not mask.any():
            continue
        ax.pcolor(
            ex,
            ey,
            np.ma.masked_where(~mask, np.ones(mask.shape)),
            cmap=ListedColormap([color]),
            hatch=hatch,
            edgecolor="0.15",
            linewidth=0.0,
            zorder=0.6,
        )


def _draw_start(ax: Axes, system: DualArmSystem, ex: np.ndarray, ey: np.ndarray) -> None:
    """The arms, bases and object at the start pose; limits covering them and the grid."""
    z0 = np.asarray(system.scenario.task.start, dtype=float)
    pts = [np.array([[ex[0], ey[0]], [ex[-1], ey[-1]]])]
    try:
        q0 = system.start_configuration
    except DualArmError:
        q0 = None
    if q0 is not None:
        scene = new_scene(ax, system, ghost=False, alpha=0.85)
        scene.update(system, q0, z0)
        pts += [arm.joint_positions(q0[3 * i : 3 * i + 3]) for i, arm in enumerate(system.arms)]
    s = base_scale(system)
    draw_bases(ax, system, s)
    for arm in system.arms:
        b = np.asarray(arm.base, dtype=float)
        pts.append(np.array([b - [1.8 * s, 2.3 * s], b + [1.8 * s, 0.0]]))
    ax.plot(*z0[:2], marker="*", color="white", markeredgecolor="k", markersize=13, zorder=5)
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.05 * float(max(hi - lo))
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal", adjustable="box")


def _axis_ticks(ax: Axes, levels: list[Any], edges: np.ndarray, which: str) -> None:
    """Tick labels at the cell centres for non-numeric levels; log scale for geometric ones."""
    numeric = _numeric(levels)
    setter = ax.set_xscale if which == "x" else ax.set_yscale
    if numeric and _geometric(levels):
        setter("log")
    ticks = ax.set_xticks if which == "x" else ax.set_yticks
    if numeric and len(levels) <= MAX_TICKS:
        ticks(levels, [_fmt(v) for v in levels])
    if not numeric:
        centres = 0.5 * (edges[:-1] + edges[1:])
        ticks(centres, [_fmt(v) for v in levels])


def _norm(values: np.ndarray) -> Normalize:
    """The colour scale of T_f: logarithmic when it spans more than LOG_SPAN (long motions
    near the edge of the feasible region would flatten the rest), else linear."""
    if not values.size:
        return Normalize(0.0, 1.0)
    lo, hi = float(values.min()), float(values.max())
    if lo > 0 and hi / lo > LOG_SPAN:
        return LogNorm(lo, hi)
    return Normalize(lo, hi if hi > lo else lo + 1.0)


# ---- helpers ----------------------------------------------------------------------------------
def _levels(rows: Sequence[Mapping[str, Any]], col: str) -> list[Any]:
    """The distinct values of a column: ascending when numeric, else in the spec's order."""
    out: list[Any] = []
    for r in rows:
        if not any(_same(r[col], v) for v in out):
            out.append(r[col])
    return sorted(out) if _numeric(out) else out


def _numeric(levels: list[Any]) -> bool:
    return bool(levels) and all(is_number(v) for v in levels)


def _edges(levels: list[Any]) -> np.ndarray:
    """Cell edges around each level: midpoints (in log for a geometric axis); index cells
    (-0.5, 0.5, 1.5, ...) for non-numeric levels."""
    n = len(levels)
    if not _numeric(levels):
        return np.arange(n + 1, dtype=float) - 0.5
    v = np.asarray(levels, dtype=float)
    if n == 1:
        half = 0.05 * abs(v[0]) or 0.5
        return np.array([v[0] - half, v[0] + half])
    log = _geometric(levels)
    w = np.log(v) if log else v
    mid = 0.5 * (w[:-1] + w[1:])
    e = np.concatenate([[2 * w[0] - mid[0]], mid, [2 * w[-1] - mid[-1]]])
    return np.exp(e) if log else e


def _index(levels: list[Any], value: Any) -> int:
    return next(i for i, v in enumerate(levels) if _same(v, value))


def _position(value: Any, levels: list[Any], numeric: bool) -> float:
    return float(value) if numeric else float(_index(levels, value))


def _geometric(levels: list[Any]) -> bool:
    """True for 3 or more positive values with a constant ratio other than 1."""
    v = np.asarray(levels, dtype=float)
    if len(v) < 3 or np.any(v <= 0):
        return False
    r = v[1:] / v[:-1]
    return bool(np.allclose(r, r[0], rtol=1e-6) and abs(r[0] - 1) > 1e-6)


def _same(a: Any, b: Any) -> bool:
    if is_number(a) and is_number(b):
        return math.isclose(float(a), float(b), rel_tol=1e-12, abs_tol=1e-15)
    return a == b


def _fmt(v: Any) -> str:
    return f"{v:.4g}" if is_number(v) else str(v)
