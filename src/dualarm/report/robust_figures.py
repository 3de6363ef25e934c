"""Figures of robust planning (docs/architecture.md, "Robust planning"): the torque envelope over sampled plants against
the limits, the robust T_f against the number of samples N (and the certified ε), and the
margin histograms of a Monte Carlo. Data in, files out: the arrays come from
:mod:`dualarm.plan.robust.montecarlo` and :mod:`dualarm.plan.robust.scenario_approach`; nothing is
simulated here. Units: s, N m; margins as in eq. 19 (joint angles [rad], velocities and torques
normalised).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from dualarm.report.style import (
    JOINT_COLORS,
    LEGEND,
    PathLike,
    darker,
    limit_lines,
    new_figure,
    save_figure,
)

__all__ = ["duration_vs_samples_figure", "margin_histograms_figure", "torque_envelope_figure"]

KIND_LABELS = {
    "joint_angle": "joint angle margin [rad]",
    "joint_velocity": "joint velocity margin 1 - |q̇|/q̇max",
    "torque": "torque margin 1 - |τ|/τmax",
}
KIND_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")


def torque_envelope_figure(
    t: np.ndarray,
    tau_lo: np.ndarray,
    tau_hi: np.ndarray,
    tau_max: np.ndarray,
    path: PathLike,
    *,
    nominal: np.ndarray | None = None,
    samples: int | None = None,
    title: str = "",
    dpi: int = 120,
) -> str:
    """The band [tau_lo, tau_hi] (S, 6) [N m] of the controller's torque over the sampled
    plants at times t (S,) [s], per arm and joint, against ±tau_max (6,); ``nominal`` (S, 6)
    the torque on the nominal plant, drawn as a line."""
    fig, axes = new_figure(2, height=2.6)
    ratio = np.fmax(np.abs(tau_lo), np.abs(tau_hi)) / np.asarray(tau_max, dtype=float)
    k, c_peak = np.unravel_index(int(np.nanargmax(ratio)), ratio.shape)
    for arm, ax in enumerate(axes):
        for j in range(3):
            c = 3 * arm + j
            color = JOINT_COLORS[j]
            ax.fill_between(
                t,
                tau_lo[:, c],
                tau_hi[:, c],
                color=color,
                alpha=0.4,
                linewidth=0,
                label=f"joint {j + 1}: range over {samples or 'the'} plants",
            )
            for edge in (tau_lo[:, c], tau_hi[:, c]):
                ax.plot(t, edge, color=color, lw=0.5)
            if nominal is not None:
                ax.plot(
                    t,
                    nominal[:, c],
                    color=darker(color, 0.45),
                    lw=0.5,
                    label="nominal plant" if j == 0 else None,
                )
        lim = np.asarray(tau_max[3 * arm : 3 * arm + 3], dtype=float)
        limit_lines(ax, -lim, lim, "torque limit ±τmax")
        if c_peak // 3 == arm:
            peak = (
                tau_hi[k, c_peak]
                if abs(tau_hi[k, c_peak]) >= abs(tau_lo[k, c_peak])
                else tau_lo[k, c_peak]
            )
            ax.plot(
                t[k], peak, "kx", ms=8, label=f"largest |τ|/τmax: {100 * ratio[k, c_peak]:.2f} %"
            )
        ax.set_ylabel(f"arm {arm + 1} torque τ [N m]")
        ax.legend(**LEGEND)
    fig.suptitle(title or "controller torque over the sampled plants", fontsize="medium")
    return save_figure(fig, path, dpi)


def duration_vs_samples_figure(
    curves: Mapping[str, Sequence[tuple[int, float, float]]],
    path: PathLike,
    *,
    nominal: Mapping[str, float] | None = None,
    confidence: float | None = None,
    title: str = "",
    dpi: int = 120,
) -> str:
    """Robust T_f [s] against N per trajectory kind: ``curves[kind]`` is a list of
    (N, T_f, ε); each point is labelled with its certified ε; ``nominal[kind]`` the nominal
    optimum, dashed."""
    fig = Figure(figsize=(8.0, 4.4), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.grid(True, alpha=0.3, which="both")
    for i, (kind, pts) in enumerate(curves.items()):
        color = KIND_COLORS[i % len(KIND_COLORS)]
        pts = sorted(pts)
        n = [p[0] for p in pts]
        T = [p[1] for p in pts]
        ax.plot(n, T, "o-", color=color, label=f"{kind}: robust $T_f$")
        for N, Tf, eps in pts:
            ax.annotate(
                f"ε={100 * eps:.2g}%",
                (N, Tf),
                textcoords="offset points",
                xytext=(0, 7),
                ha="center",
                fontsize="x-small",
                color=color,
            )
        if nominal and kind in nominal:
            ax.axhline(nominal[kind], color=color, ls="--", lw=1.0, label=f"{kind}: nominal $T_f$")
    ax.set_xscale("log")
    ax.margins(x=0.08, y=0.15)
    ax.set_xlabel("plants sampled N")
    ax.set_ylabel("shortest feasible $T_f$ [s]")
    conf = f" (ε at confidence {confidence:g})" if confidence is not None else ""
    ax.set_title(title or f"robust minimum time against the number of samples{conf}")
    ax.legend(**LEGEND)
    return save_figure(fig, path, dpi)


def margin_histograms_figure(
    by_kind: np.ndarray,
    kinds: Sequence[str],
    path: PathLike,
    *,
    title: str = "",
    bins: int = 40,
    dpi: int = 120,
) -> str:
    """One histogram per constraint kind of the samples' smallest margins (M, len(kinds)); the
    limit (margin 0) is a red line and the count below it is in each panel's title."""
    fig = Figure(figsize=(8.0, 0.9 + 2.2 * len(kinds)), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(kinds), 1, squeeze=False)[:, 0]
    m_total = by_kind.shape[0]
    for i, (ax, kind) in enumerate(zip(axes, kinds, strict=True)):
        v = by_kind[:, i]
        v = v[np.isfinite(v)]
        ax.grid(True, alpha=0.3)
        ax.hist(v, bins=bins, color=KIND_COLORS[i % len(KIND_COLORS)], alpha=0.8)
        lo, hi = (float(v.min()), float(v.max())) if v.size else (0.0, 0.0)
        if lo <= 0.0 or lo < 0.25 * (hi - lo) + 1e-12:  # the limit is on the scale
            ax.axvline(0.0, color="tab:red", lw=1.2, label="limit (margin 0)")
        else:  # a line at 0 would squash the histogram into a sliver
            ax.plot(
                [],
                [],
                color="tab:red",
                lw=1.2,
                label=f"limit (margin 0) off scale,\nleft of {lo:.4g}",
            )
        below = int(np.sum(v < 0))
        ax.set_title(
            f"{kind.replace('_', ' ')}: {below} of {m_total} samples below 0", fontsize="small"
        )
        ax.set_xlabel(KIND_LABELS.get(kind, f"{kind} margin"))
        ax.set_ylabel("samples")
        ax.legend(**LEGEND)
    fig.suptitle(title or "smallest margin of each sample")
    return save_figure(fig, path, dpi)
