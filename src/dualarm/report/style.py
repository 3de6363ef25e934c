"""What the static figures share: colours, the legend's place, a figure, saving, limit lines.

Matplotlib object API only (:class:`matplotlib.figure.Figure` on an Agg canvas): no pyplot, no
global state, no GUI. Files are written atomically
(:func:`dualarm.report.export.save_figure_atomic`).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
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
    "LIMIT_DASHES",
    "PathLike",
    "darker",
    "joint_symbol",
    "limit_lines",
    "new_figure",
    "save_figure",
]

JOINT_COLORS = ("tab:blue", "tab:orange", "tab:green")
ARM_COLORS = ("tab:blue", "tab:red")
# Limit lines of the three joints usually coincide; interleaved dashes keep every colour visible.
LIMIT_DASHES = ((0, (4, 8)), (4, (4, 8)), (8, (4, 8)))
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


def _shared(values: np.ndarray | None) -> bool:
    return values is None or bool(np.all(values == values[0]))


def limit_lines(
    ax: Axes,
    lo: np.ndarray | None,
    hi: np.ndarray | None,
    label: str,
    joint_labels: Sequence[str] | None = None,
) -> None:
    """Dashed horizontal limit lines (lower ``lo``, upper ``hi``, (3,) each) in each joint's
    colour; infinite limits are not drawn.

    The legend gets one entry, ``label``, when the three joints have the same limits (their
    lines coincide) or ``joint_labels`` is None; otherwise one entry per joint,
    ``joint_labels[j]``, in that joint's colour.
    """
    per_joint = joint_labels is not None and not (_shared(lo) and _shared(hi))
    labelled: set[int] = set()
    for j in range(3):
        for v in (lo, hi):
            if v is None or not np.isfinite(v[j]):
                continue
            key = j if per_joint else 0
            text = None
            if key not in labelled:
                labelled.add(key)
                text = joint_labels[j] if per_joint and joint_labels is not None else label
            ax.axhline(
                v[j],
                color=JOINT_COLORS[j],
                linestyle=LIMIT_DASHES[j],
                linewidth=1.2,
                zorder=1.5,
                label=text,
            )
