"""GA convergence figure: best and mean score per generation, feasible individuals.

Matplotlib object API only (no pyplot); the file is written atomically.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dualarm.report.style import PathLike, new_figure, save_figure

__all__ = ["convergence_figure"]


def convergence_figure(
    history: Any,
    path: PathLike,
    title: str = "",
    dpi: int = 120,
    ylabel: str = "score [s]\n($T_f$, penalised if infeasible)",
) -> str:
    """GA convergence: best and mean score per generation, feasible count on a twin axis.

    Parameters
    ----------
    history : sequence of objects with attributes generation, best, mean, feasible,
        evaluations (:class:`dualarm.plan.search.ga.GenerationStats`), or an object with such a
        ``history`` attribute (a GAResult)
    """
    hist = list(getattr(history, "history", history))
    if not hist:
        raise ValueError("convergence_figure needs at least one generation")
    gen = np.array([h.generation for h in hist], dtype=float)
    best = np.array([h.best for h in hist], dtype=float)
    mean = np.array([h.mean for h in hist], dtype=float)
    feas = np.array([h.feasible for h in hist], dtype=float)
    evals = int(hist[-1].evaluations)

    fig, axes = new_figure(1, height=3.6)
    ax = axes[0]
    ax.set_xlabel("generation")
    twin = ax.twinx()
    twin.bar(gen, feas, width=0.8, color="tab:green", alpha=0.2, label="feasible individuals")
    twin.set_ylabel("feasible individuals", color="tab:green")
    twin.set_ylim(0, max(1.0, float(np.nanmax(feas))) * 1.05)
    twin.tick_params(axis="y", colors="tab:green")
    ax.set_zorder(twin.get_zorder() + 1)
    ax.patch.set_visible(False)
    ax.plot(gen, mean, color="tab:orange", marker=".", label="mean score")
    ax.plot(gen, best, color="tab:blue", marker="o", markersize=4, label="best score")
    vals = np.concatenate([best, mean])
    vals = vals[np.isfinite(vals)]
    if vals.size and vals.min() > 0 and vals.max() / vals.min() > 30:
        ax.set_yscale("log")
    ax.set_ylabel(ylabel)
    lines, labels = ax.get_legend_handles_labels()
    bars, blabels = twin.get_legend_handles_labels()
    ax.legend(
        lines + bars,
        labels + blabels,
        loc="lower left",
        bbox_to_anchor=(0.0, 1.01),
        ncol=3,
        fontsize="small",
        frameon=False,
        borderaxespad=0.0,
    )
    head = title or "GA convergence"
    fig.suptitle(f"{head} (best {best[-1]:.6g} after {evals} evaluations)")
    return save_figure(fig, path, dpi)
