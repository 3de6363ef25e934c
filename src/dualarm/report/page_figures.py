"""Interactive figures of one motion for the HTML page (:mod:`dualarm.report.page`): joint
angles, velocities and torques against their limits, the object's pose desired vs actual, and
the torque envelope over sampled plants. Hovering a curve gives its time and value.

Data in, plotly figures out: the rollouts and envelopes are computed elsewhere. Long series
are thinned to at most :data:`MAX_POINTS` samples per curve, keeping every curve's largest and
smallest sample (the peaks the limits are about). Units: s, rad, rad/s, N m, m.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

if TYPE_CHECKING:
    from dualarm.sim import Rollout

__all__ = ["MAX_POINTS", "envelope_figure", "joint_figures", "object_figure", "thin"]

MAX_POINTS = 800
COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c")
LIMIT_DASH = "dash"
_QUANTITIES = {
    # rollout attribute: (plot name, symbol, unit, lower limit key, upper limit key)
    "q": ("Joint angles", "θ", "rad", "joint_min", "joint_max"),
    "qd": ("Joint velocities", "θ̇", "rad/s", "velocity_max", "velocity_max"),
    "tau": ("Joint torques (controller output)", "τ", "N m", "torque_max", "torque_max"),
}


def thin(t: np.ndarray, n: int = MAX_POINTS, *series: np.ndarray) -> np.ndarray:
    """Indices of at most about ``n`` evenly spaced samples of ``t`` (S,), with the first,
    the last and, for each column of each ``series`` (S, k), its largest and smallest sample."""
    size = len(t)
    if size <= n:
        return np.arange(size)
    idx = [np.linspace(0, size - 1, n).round().astype(int)]
    for s in series:
        a = np.asarray(s, dtype=float).reshape(size, -1)
        idx += [np.nanargmax(a, axis=0), np.nanargmin(a, axis=0)]
    return np.unique(np.concatenate(idx))


def _line(x: Any, y: Any, name: str, unit: str, **style: Any) -> go.Scatter:
    return go.Scatter(
        x=np.asarray(x, dtype=np.float32),
        y=np.asarray(y, dtype=np.float32),
        mode="lines",
        name=name,
        hovertemplate=f"t = %{{x:.4f}} s<br>{name} = %{{y:.5g}} {unit}<extra></extra>",
        **style,
    )


def _limit(
    t0: float, t1: float, value: float, name: str, unit: str, color: str, legend: bool = True
) -> go.Scatter:
    """A limit as a dashed horizontal line, hoverable; limits of one name share one legend
    entry (``legend``: this line shows it)."""
    return go.Scatter(
        x=[t0, t1],
        y=[value, value],
        mode="lines",
        name=name,
        legendgroup=name,
        showlegend=legend,
        line=dict(color=color, dash=LIMIT_DASH, width=1.4),
        hovertemplate=f"{name} = {value:.5g} {unit}<extra></extra>",
    )


def titled_layout(fig: go.Figure, title: str, height: int = 560) -> go.Figure:
    fig.update_layout(
        title=dict(text=title, font=dict(size=14)),
        height=height,
        hovermode="closest",
        margin=dict(l=80, r=20, t=70, b=60),
        legend=dict(font=dict(size=11)),
    )
    return fig


def joint_figures(
    rollout: Rollout, label: str, binding: Mapping[str, Any] | None
) -> list[go.Figure]:
    """Joint angles, velocities and torques of ``rollout``, one panel per arm, three joints each,
    limits dashed in the joint's colour; the binding constraint (its JSON dict) is circled.
    ``label`` names the scenario, kind, method and T_f (each plot's title)."""
    t = np.asarray(rollout.t, dtype=float)
    lim = {k: np.asarray(v, dtype=float) for k, v in (rollout.limits or {}).items()}
    kinds = {"q": "joint_angle", "qd": "joint_velocity", "tau": "torque"}
    figs = []
    for attr, (what, sym, unit, lo_key, hi_key) in _QUANTITIES.items():
        data = np.asarray(getattr(rollout, attr), dtype=float)
        keep = thin(t, MAX_POINTS, data)
        fig = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.08)
        for arm in range(2):
            for j in range(3):
                col, name = 3 * arm + j, f"{sym}{arm + 1}{j + 1}"
                color = COLORS[j]
                fig.add_trace(
                    _line(t[keep], data[keep, col], name, unit, line=dict(color=color)),
                    row=arm + 1,
                    col=1,
                )
                lo, hi = lim.get(lo_key), lim.get(hi_key)
                lo_v = None if lo is None else (-lo[col] if lo_key == hi_key else lo[col])
                hi_v = None if hi is None else hi[col]
                for val, first in ((lo_v, True), (hi_v, False)):
                    if val is None or not np.isfinite(val):
                        continue
                    fig.add_trace(
                        _limit(t[0], t[-1], float(val), f"{name} limits", unit, color, first),
                        row=arm + 1,
                        col=1,
                    )
            fig.update_yaxes(
                title_text=f"arm {arm + 1} {what.split(' (')[0].lower()} [{unit}]",
                row=arm + 1,
                col=1,
            )
        b = binding or {}
        if b.get("kind") == kinds[attr]:
            fig.add_trace(
                go.Scatter(
                    x=[float(b["time"])],
                    y=[float(b["value"])],
                    mode="markers",
                    name="binding constraint",
                    marker=dict(
                        size=14, color="rgba(0,0,0,0)", line=dict(color="crimson", width=2)
                    ),
                    hovertemplate=f"binding: t = %{{x:.4f}} s, value %{{y:.5g}} {unit}<extra></extra>",
                ),
                row=int(b["arm"]),
                col=1,
            )
        fig.update_xaxes(title_text="time t [s]", row=2, col=1)
        figs.append(titled_layout(fig, f"{what} vs limits: {label}"))
    return figs


def object_figure(rollout: Rollout, label: str) -> go.Figure:
    """The object's pose x, y [m], θ [rad]: desired (the reference) vs actual."""
    t = np.asarray(rollout.t, dtype=float)
    z, zr = np.asarray(rollout.z, dtype=float), np.asarray(rollout.z_ref, dtype=float)
    keep = thin(t, MAX_POINTS, z, zr)
    fig = make_subplots(rows=3, cols=1, shared_xaxes=True, vertical_spacing=0.06)
    for k, (sym, unit) in enumerate((("x", "m"), ("y", "m"), ("θ", "rad"))):
        fig.add_trace(
            _line(
                t[keep], zr[keep, k], f"{sym} desired", unit, line=dict(color="#555", dash="dash")
            ),
            row=k + 1,
            col=1,
        )
        fig.add_trace(
            _line(t[keep], z[keep, k], f"{sym} actual", unit, line=dict(color=COLORS[0])),
            row=k + 1,
            col=1,
        )
        fig.update_yaxes(title_text=f"object {sym} [{unit}]", row=k + 1, col=1)
    fig.update_xaxes(title_text="time t [s]", row=3, col=1)
    return titled_layout(fig, f"Object pose, desired vs actual: {label}", height=620)


def envelope_figure(
    t: np.ndarray,
    tau_lo: np.ndarray,
    tau_hi: np.ndarray,
    tau_max: np.ndarray,
    title: str,
    nominal: np.ndarray | None = None,
) -> go.Figure:
    """The band [tau_lo, tau_hi] (S, 6) [N m] of the controller's torque over sampled plants
    at times t (S,) [s] against ±tau_max (6,), with the nominal plant's torque (S, 6)."""
    t = np.asarray(t, dtype=float)
    lo, hi = np.asarray(tau_lo, dtype=float), np.asarray(tau_hi, dtype=float)
    keep = thin(t, MAX_POINTS, lo, hi)
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.08)
    for arm in range(2):
        for j in range(3):
            c, name, color = 3 * arm + j, f"τ{arm + 1}{j + 1}", COLORS[j]
            row = dict(row=arm + 1, col=1)
            fig.add_trace(
                _line(
                    t[keep], lo[keep, c], f"{name} lowest", "N m", line=dict(color=color, width=0.6)
                ),
                **row,
            )
            fig.add_trace(
                _line(
                    t[keep],
                    hi[keep, c],
                    f"{name} highest",
                    "N m",
                    line=dict(color=color, width=0.6),
                    fill="tonexty",
                ),
                **row,
            )
            if nominal is not None:
                fig.add_trace(
                    _line(
                        t[keep],
                        np.asarray(nominal)[keep, c],
                        f"{name} nominal plant",
                        "N m",
                        line=dict(color=color, width=1.2, dash="dot"),
                    ),
                    **row,
                )
            m = float(tau_max[c])
            for v in (-m, m):
                fig.add_trace(
                    _limit(t[0], t[-1], v, f"{name} limit ±{m:g}", "N m", color, v < 0), **row
                )
        fig.update_yaxes(title_text=f"arm {arm + 1} torque τ [N m]", row=arm + 1, col=1)
    fig.update_xaxes(title_text="time t [s]", row=2, col=1)
    return titled_layout(fig, title)
