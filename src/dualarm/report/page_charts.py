"""Interactive charts of a study for the HTML page (:mod:`dualarm.report.page`): the phase plane
of the kinds against the bound, a search's convergence, the margin histograms of sampled
plants, and a sweep's T_f over its axes (heat maps over two, lines over one).

Data in, plotly figures out, from the same data as the PNGs of :mod:`dualarm.report.phase`,
:mod:`dualarm.report.convergence`, :mod:`dualarm.report.robust_figures` and
:mod:`dualarm.report.sweep_figures` (whose grid helpers the heat maps share). Units: s, 1/s;
margins as in eq. 19.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from dualarm.report.axis_units import axis_label
from dualarm.report.page_figures import titled_layout
from dualarm.report.robust_figures import KIND_COLORS, KIND_LABELS
from dualarm.report.sweep_figures import (
    MAX_ANNOTATED,
    MAX_MAPS,
    _fmt,
    _grid,
    _levels,
    _numeric,
    _same,
)

__all__ = ["convergence_chart", "histogram_chart", "phase_chart", "sweep_charts"]


def plain(label: str) -> str:
    """A matplotlib label without its mathtext: ``$T_f$`` -> ``T_f``."""
    return re.sub(r"\$([^$]*)\$", r"\1", label).replace("\\", "")


def phase_chart(curves: Mapping[str, tuple[np.ndarray, np.ndarray]], title: str) -> go.Figure:
    """ṡ [1/s] against s for each labelled curve; labels starting with "bound" dashed dark."""
    fig = go.Figure()
    for label, (s, sd) in curves.items():
        name = plain(label)
        bound = label.startswith("bound")
        fig.add_trace(
            go.Scatter(
                x=np.asarray(s, dtype=np.float32),
                y=np.asarray(sd, dtype=np.float32),
                mode="lines",
                name=name,
                line=dict(color="#333", dash="dash", width=2) if bound else dict(width=1.6),
                hovertemplate=f"{name}<br>s = %{{x:.4f}}<br>ṡ = %{{y:.5g}} 1/s<extra></extra>",
            )
        )
    fig.update_xaxes(
        title_text="path parameter s (0 at the start, 1 at the goal) [-]", range=[0, 1]
    )
    fig.update_yaxes(title_text="path velocity ṡ [1/s]", rangemode="tozero")
    return titled_layout(fig, title, height=460)


def convergence_chart(history: Any, title: str, ylabel: str = "score [s]") -> go.Figure:
    """Best and mean score per generation of a search (GA, CMA-ES), feasible individuals as
    bars on a second axis; ``history`` as for :func:`dualarm.report.convergence_figure`."""
    hist = list(getattr(history, "history", history))
    gen = [h.generation for h in hist]
    fig = make_subplots(specs=[[{"secondary_y": True}]])
    fig.add_trace(
        go.Bar(
            x=gen,
            y=[h.feasible for h in hist],
            name="feasible individuals",
            marker_color="rgba(44,160,44,0.3)",
            hovertemplate="generation %{x}<br>feasible %{y}<extra></extra>",
        ),
        secondary_y=True,
    )
    for key, color in (("mean", "#ff7f0e"), ("best", "#1f77b4")):
        fig.add_trace(
            go.Scatter(
                x=gen,
                y=[float(getattr(h, key)) for h in hist],
                mode="lines+markers",
                name=f"{key} score",
                line=dict(color=color),
                hovertemplate=f"generation %{{x}}<br>{key} %{{y:.6g}} s<extra></extra>",
            ),
            secondary_y=False,
        )
    fig.update_xaxes(title_text="generation [-]")
    fig.update_yaxes(title_text=f"{ylabel} (T_f, penalised if infeasible)", secondary_y=False)
    fig.update_yaxes(title_text="feasible individuals [-]", secondary_y=True)
    evals = int(hist[-1].evaluations) if hist else 0
    best = float(hist[-1].best) if hist else float("nan")
    return titled_layout(fig, f"{title} (best {best:.6g} s after {evals} evaluations)", height=420)


_HIST_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b")
"""The histograms' colours (matplotlib's of KIND_COLORS); red is the limit's."""
assert len(_HIST_COLORS) == len(KIND_COLORS)


def histogram_chart(by_kind: np.ndarray, kinds: Sequence[str], title: str) -> go.Figure:
    """One histogram per constraint kind of the samples' smallest margins (M, len(kinds)), the
    limit (margin 0) as a red line."""
    n = len(kinds)
    fig = make_subplots(rows=n, cols=1, vertical_spacing=0.12 if n > 1 else 0.0)
    m = by_kind.shape[0]
    for i, kind in enumerate(kinds):
        v = by_kind[:, i]
        v = v[np.isfinite(v)]
        below = int(np.sum(v < 0))
        label = KIND_LABELS.get(kind, f"{kind} margin")
        fig.add_trace(
            go.Histogram(
                x=v,
                nbinsx=40,
                marker_color=_HIST_COLORS[i % len(_HIST_COLORS)],
                name=f"{kind.replace('_', ' ')}: {below} of {m} below 0",
                hovertemplate="margin %{x}<br>%{y} samples<extra></extra>",
            ),
            row=i + 1,
            col=1,
        )
        fig.add_vline(x=0.0, line=dict(color="red", width=1.5), row=i + 1, col=1)
        fig.update_xaxes(title_text=f"{label} (limit: 0, red)", row=i + 1, col=1)
        fig.update_yaxes(title_text="samples [-]", row=i + 1, col=1)
    return titled_layout(fig, title, height=260 * n + 100)


def sweep_charts(
    rows: Sequence[Mapping[str, Any]], axes: Sequence[str], kinds: Sequence[str], title: str
) -> list[go.Figure]:
    """T_f [s] over a sweep's axes: lines over one axis, heat maps (one panel per kind) over
    the first two axes for each combination of the others' values (at most MAX_MAPS)."""
    if len(axes) == 1:
        return [_sweep_lines(rows, axes[0], kinds, title)]
    if len(axes) < 2:
        return []
    extra = list(axes[2:])
    figs = []
    for combo in list(itertools.product(*(_levels(rows, c) for c in extra)))[:MAX_MAPS]:
        sub = [r for r in rows if all(_same(r[c], v) for c, v in zip(extra, combo, strict=True))]
        where = ", ".join(f"{c} = {_fmt(v)}" for c, v in zip(extra, combo, strict=True))
        figs.append(
            _sweep_map(sub, axes[0], axes[1], kinds, f"{title}{': ' if where else ''}{where}")
        )
    return figs


def _sweep_lines(
    rows: Sequence[Mapping[str, Any]], col: str, kinds: Sequence[str], title: str
) -> go.Figure:
    fig = go.Figure()
    for kind in kinds:
        pts = [r for r in rows if r["trajectory"] == kind]
        fig.add_trace(
            go.Scatter(
                x=[r[col] if _numeric([r[col]]) else str(r[col]) for r in pts],
                y=[r["duration"] if r["status"] == "ok" else None for r in pts],
                mode="lines+markers",
                name=kind,
                text=[r["status"] for r in pts],
                hovertemplate=f"{col} = %{{x}}<br>T_f = %{{y:.6g}} s (%{{text}})<extra></extra>",
            )
        )
    fig.update_xaxes(title_text=axis_label(col))
    fig.update_yaxes(title_text="minimum time T_f [s]")
    return titled_layout(fig, f"Minimum time over {col}, {title}", height=420)


def _sweep_map(
    rows: Sequence[Mapping[str, Any]], cx: str, cy: str, kinds: Sequence[str], title: str
) -> go.Figure:
    lx, ly = _levels(rows, cx), _levels(rows, cy)
    grids = {k: _grid(rows, k, cx, cy, lx, ly) for k in kinds}
    finite = [g[0][np.isfinite(g[0])] for g in grids.values()]
    allv = np.concatenate(finite) if finite else np.array([])
    lo, hi = (float(allv.min()), float(allv.max())) if allv.size else (0.0, 1.0)
    fig = make_subplots(rows=1, cols=len(kinds), subplot_titles=list(kinds))
    for i, kind in enumerate(kinds):
        T, status = grids[kind]
        text = [[s or "no row" for s in row] for row in status]
        fig.add_trace(
            go.Heatmap(
                x=[_fmt(v) for v in lx],
                y=[_fmt(v) for v in ly],
                z=np.where(np.isfinite(T), T, None).tolist(),  # type: ignore[call-overload]
                text=text,
                zmin=lo,
                zmax=hi if hi > lo else lo + 1.0,
                colorscale="Viridis",
                showscale=i == 0,
                colorbar=dict(title=dict(text="T_f [s]")),
                texttemplate="%{z:.4g}" if max(len(lx), len(ly)) <= MAX_ANNOTATED else "",
                hovertemplate=f"{cx} = %{{x}}<br>{cy} = %{{y}}<br>T_f = %{{z:.6g}} s"
                "<br>status %{text}<extra>" + kind + "</extra>",
            ),
            row=1,
            col=i + 1,
        )
        fig.update_xaxes(title_text=axis_label(cx), type="category", row=1, col=i + 1)
        fig.update_yaxes(title_text=axis_label(cy), type="category", row=1, col=i + 1)
    return titled_layout(
        fig, f"Minimum time T_f over {cx} and {cy}, {title} (blank: no answer)", 480
    )
