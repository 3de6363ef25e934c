"""What the static figures share: colours, the legend's place, a figure, saving, limit lines.

Matplotlib object API only (:class:`matplotlib.figure.Figure` on an Agg canvas): no pyplot, no
global state, no GUI. Files are written atomically
(:func:`dualarm.report.export.save_figure_atomic`).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure

from dualarm.report.export import save_figure_atomic

if TYPE_CHECKING:
    from matplotlib.axes import Axes

PathLike = str | os.PathLike[str]

__all__ = [
    "ARM_COLORS",
    "JOINT_COLORS",
    "LEGEND",
    "SHARED_LIMIT_COLOR",
    "PathLike",
    "darker",
    "joint_symbol",
    "limit_lines",
    "new_figure",
    "save_figure",
]

JOINT_COLORS = ("tab:blue", "tab:orange", "tab:green")
ARM_COLORS = ("tab:blue", "tab:red")
#: Colour of a limit line that several joints share (drawn once, one legend entry).
SHARED_LIMIT_COLOR = "0.3"
#: Keyword arguments of ``Axes.legend``: the legend right of the axes, outside the data.
LEGEND = dict(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", borderaxespad=0.0)


def new_figure(nrows: int, height: float = 2.3, width: float = 8.0) -> tuple[Figure, list[Axes]]:
    """A figure of ``nrows`` stacked panels sharing the time axis, each ``height`` inches."""
    fig = Figure(figsize=(width, 0.9 + height * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, 1, sharex=True, squeeze=False)[:, 0]
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time t [s]")
    return fig, list(axes)


def save_figure(fig: Figure, path: PathLike, dpi: int) -> str:
    """Write ``fig`` atomically to ``path`` and release it (also on failure)."""
    try:
        save_figure_atomic(fig, path, dpi=dpi)
    finally:
        fig.clear()
    return str(path)


def darker(color: str, factor: float = 0.6) -> tuple[float, float, float]:
    """``color`` with each RGB channel scaled by ``factor``."""
    r, g, b = to_rgb(color)
    return (r * factor, g * factor, b * factor)


def joint_symbol(symbol: str, arm: int, joint: int) -> str:
    """Mathtext ``$symbol_{arm joint}$``, e.g. ``$\\theta_{12}$``."""
    return f"${symbol}_{{{arm}{joint}}}$"


def limit_lines(
    ax: Axes,
    lo: np.ndarray | None,
    hi: np.ndarray | None,
    label: str,
    joint_labels: Sequence[str] | None = None,
    group_label: Callable[[list[int]], str] | None = None,
) -> None:
    """Dashed horizontal limit lines (lower ``lo``, upper ``hi``, (3,) each); infinite limits
    are not drawn. Every line and its legend entry look the same:

    - joints whose (lower, upper) limits are equal share one line, drawn once in a neutral
      colour (:data:`SHARED_LIMIT_COLOR`), with one entry: ``label`` when all three share
      it (or ``joint_labels`` is None), ``group_label(joints)`` for two of them (default the
      joints' labels joined by commas);
    - a joint with limits of its own gets them in its colour, entry ``joint_labels[j]``.
    """
    groups: dict[tuple[float, float], list[int]] = {}
    for j in range(3):
        key = (np.nan if lo is None else float(lo[j]), np.nan if hi is None else float(hi[j]))
        groups.setdefault(tuple(np.nan_to_num(key, nan=np.inf, posinf=np.inf)), []).append(j)
    labelled = False
    for joints in groups.values():
        j = joints[0]
        if joint_labels is None or len(joints) == 3:
            text = None if labelled else label
        elif len(joints) == 1:
            text = joint_labels[j]
        else:
            text = (
                group_label(joints) if group_label else ", ".join(joint_labels[i] for i in joints)
            )
        color = JOINT_COLORS[j] if len(joints) == 1 else SHARED_LIMIT_COLOR
        for v in (lo, hi):
            if v is None or not np.isfinite(v[j]):
                continue
            ax.axhline(v[j], color=color, linestyle="--", linewidth=1.2, zorder=1.5, label=text)
            labelled, text = labelled or text is not None, None
