"""Static figures of a rollout (the paper's Fig. 4-21): joints, object pose, tracking, contacts.

:func:`rollout_figures` writes one PNG per figure of :data:`FIGURE_NAMES`; each is drawn by
its own function below. The GA convergence figure lives in :mod:`dualarm.report.convergence`
and the torque comparison in :mod:`dualarm.report.comparison`; both are importable from here
too. Figures are built with the matplotlib object API (:class:`matplotlib.figure.Figure` on an
Agg canvas): no pyplot, no global state, no GUI. Every file is written atomically
(:func:`dualarm.report.export.save_figure_atomic`). Units are SI: m, rad, s, N, N m.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from dualarm.report.comparison import TorqueSeries, as_torque_series, comparison_figure
from dualarm.report.convergence import convergence_figure
from dualarm.report.export import ensure_dir
from dualarm.report.style import (
    ARM_COLORS,
    JOINT_COLORS,
    LEGEND,
    PathLike,
    darker,
    joint_symbol,
    limit_lines,
    new_figure,
    save_figure,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from dualarm.sim.simulate import Rollout

__all__ = [
    "FIGURE_NAMES",
    "TorqueSeries",
    "as_torque_series",
    "comparison_figure",
    "convergence_figure",
    "rollout_figures",
]

#: Base names of the files written by :func:`rollout_figures` (before the prefix).
FIGURE_NAMES = (
    "joint_angles",
    "joint_velocities",
    "joint_torques",
    "object_pose",
    "tracking_error",
    "contact_forces",
)

_KIND_INFO = {
    # binding kind: (symbol, unit, quantity in the axis label)
    "joint_angle": (r"\theta", "rad", "joint angle"),
    "joint_velocity": (r"\dot\theta", "rad/s", "joint velocity"),
    "torque": (r"\tau", "N m", "joint torque"),
}

Limits = dict[str, np.ndarray]
BindingMap = Mapping[str, Any] | None


# ---- helpers --------------------------------------------------------------------------------
def _run_title(rollout: Rollout) -> str:
    tr = rollout.trajectory
    text = f"scenario {rollout.scenario}: {tr.kind} trajectory, $T_f$ = {tr.duration:.4g} s"
    if not rollout.completed:
        text += f" (stopped: {rollout.status})"
    return text


def _limits(rollout: Rollout, limits: Mapping[str, Any] | None) -> Limits:
    out = {k: np.asarray(v, dtype=float) for k, v in (rollout.limits or {}).items()}
    if limits:
        out.update({k: np.asarray(v, dtype=float) for k, v in limits.items()})
    return out


def _check_binding(binding: Mapping[str, Any]) -> tuple[str, int, int, float, float]:
    kind = str(binding.get("kind", ""))
    if kind not in _KIND_INFO:
        raise ValueError(f"binding kind must be one of {sorted(_KIND_INFO)}, got {kind!r}")
    arm, joint = int(binding["arm"]), int(binding["joint"])
    if arm not in (1, 2) or joint not in (1, 2, 3):
        raise ValueError(f"binding arm must be 1 or 2 and joint 1-3, got {arm}, {joint}")
    return kind, arm, joint, float(binding["time"]), float(binding["value"])


def _mark_binding(ax: Axes, binding: Mapping[str, Any]) -> None:
    kind, arm, joint, time, value = _check_binding(binding)
    symbol, unit, _ = _KIND_INFO[kind]
    text = f"binding {joint_symbol(symbol, arm, joint)} = {value:.4g} {unit}\nat t = {time:.3f} s"
    if binding.get("limit") is not None:
        text += f", limit {float(binding['limit']):g}"
    ax.plot(
        [time],
        [value],
        marker="o",
        markersize=11,
        markerfacecolor="none",
        markeredgecolor="crimson",
        markeredgewidth=2.0,
        linestyle="none",
        label=text,
        zorder=5,
    )
    ax.axvline(time, color="crimson", linewidth=0.8, alpha=0.5)


def _plot_differing(
    ax: Axes, t: np.ndarray, data: np.ndarray, second: np.ndarray, label: str, color: str
) -> None:
    """``second`` dashed (darker) where it differs from ``data``, both (N,)."""
    differs = ~np.isclose(second, data, rtol=1e-9, atol=1e-9)
    if not np.any(differs):
        return
    # keep one neighbour on each side so short stretches show as segments
    show = differs.copy()
    show[1:] |= differs[:-1]
    show[:-1] |= differs[1:]
    ax.plot(
        t,
        np.where(show, second, np.nan),
        color=darker(color),
        linestyle=(0, (2.0, 1.2)),
        linewidth=2.2,
        zorder=3,
        label=label,
    )


def _joint_figure(
    rollout: Rollout,
    kind: str,
    data: np.ndarray,
    bounds: tuple[np.ndarray | None, np.ndarray | None],
    limit_labels: tuple[str, str],
    binding: BindingMap,
    second: np.ndarray | None = None,
) -> Figure:
    """Two panels (arm 1, arm 2), three joints each of ``data`` (N, 6), limits dashed in the
    joint's colour; ``second`` (N, 6) is drawn dashed where it differs from ``data`` (the
    applied torque).

    ``bounds`` are the lower and upper limits, (6,) each or None; ``limit_labels`` the legend
    text of limits shared by the three joints and a template (``{sym}``: the joint's symbol)
    for limits that differ between them.
    """
    symbol, unit, what = _KIND_INFO[kind]
    lo, hi = bounds
    fig, axes = new_figure(2, height=2.6)
    t = rollout.t
    for i, ax in enumerate(axes):
        sl = slice(3 * i, 3 * i + 3)
        syms = [joint_symbol(symbol, i + 1, j + 1) for j in range(3)]
        for j in range(3):
            col = 3 * i + j
            ax.plot(t, data[:, col], color=JOINT_COLORS[j], label=syms[j])
            if second is not None:
                _plot_differing(
                    ax, t, data[:, col], second[:, col], f"{syms[j]} applied", JOINT_COLORS[j]
                )
        limit_lines(
            ax,
            None if lo is None else lo[sl],
            None if hi is None else hi[sl],
            limit_labels[0],
            [limit_labels[1].format(sym=s) for s in syms],
            partial(_joined_label, limit_labels[1], syms),
        )
        if binding is not None and binding["kind"] == kind and int(binding["arm"]) == i + 1:
            _mark_binding(ax, binding)
        ax.set_ylabel(f"arm {i + 1} {what} [{unit}]")
        ax.legend(**LEGEND)
    return fig


def _symmetric(limit: np.ndarray | None) -> tuple[np.ndarray | None, np.ndarray | None]:
    return (None, None) if limit is None else (-limit, limit)


def _log_or_linear(ax: Axes, values: Iterable[np.ndarray], decades: float = 3.5) -> None:
    """Log scale when there is positive data, showing at most ``decades`` below the peak
    (dips where a signed error crosses zero are cut off instead of dominating the plot)."""
    pos = np.concatenate(
        [np.ravel(v)[np.isfinite(np.ravel(v)) & (np.ravel(v) > 0)] for v in values]
    )
    if pos.size == 0:
        return
    ax.set_yscale("log")
    hi, lo = float(pos.max()), float(pos.min())
    ax.set_ylim(max(lo, hi * 10.0**-decades) / 1.5, hi * 1.5)


# ---- one function per figure ----------------------------------------------------------------
def _joint_angles(rollout: Rollout, lim: Limits, binding: BindingMap, title: str) -> Figure:
    bounds = (lim.get("joint_min"), lim.get("joint_max"))
    labels = ("joint limits", "{sym} limits")
    fig = _joint_figure(rollout, "joint_angle", rollout.q, bounds, labels, binding)
    fig.suptitle(f"Joint angles, {title}")
    return fig


def _joint_velocities(rollout: Rollout, lim: Limits, binding: BindingMap, title: str) -> Figure:
    bounds = _symmetric(lim.get("velocity_max"))
    labels = ("±velocity limit", "±{sym} limit")
    fig = _joint_figure(rollout, "joint_velocity", rollout.qd, bounds, labels, binding)
    fig.suptitle(f"Joint velocities, {title}")
    return fig


def _joint_torques(rollout: Rollout, lim: Limits, binding: BindingMap, title: str) -> Figure:
    bounds = _symmetric(lim.get("torque_max"))
    labels = ("±torque limit", "±{sym} limit")
    fig = _joint_figure(
        rollout, "torque", rollout.tau, bounds, labels, binding, second=rollout.tau_applied
    )
    fig.suptitle(f"Joint torques (controller output), {title}")
    return fig


def _object_pose(rollout: Rollout, lim: Limits, binding: BindingMap, title: str) -> Figure:
    fig, axes = new_figure(3, height=2.0)
    names = (("x", "m"), ("y", "m"), (r"\theta", "rad"))
    for k, ax in enumerate(axes):
        sym, unit = names[k]
        ax.plot(rollout.t, rollout.z_ref[:, k], color="0.35", linestyle="--", label="reference")
        ax.plot(rollout.t, rollout.z[:, k], color="tab:blue", linewidth=1.3, label="actual")
        ax.set_ylabel(f"object ${sym}$ [{unit}]")
        ax.legend(**LEGEND)
    fig.suptitle(f"Object pose, {title}")
    return fig


def _tracking_error(rollout: Rollout, lim: Limits, binding: BindingMap, title: str) -> Figure:
    fig, axes = new_figure(2, height=2.4)
    err = np.abs(rollout.e_p)
    labels = ("$|e_x|$ [m]", "$|e_y|$ [m]", r"$|e_\theta|$ [rad]")
    for k in range(3):
        ax_vals = np.where(err[:, k] > 0, err[:, k], np.nan)
        axes[0].plot(rollout.t, ax_vals, color=JOINT_COLORS[k], label=labels[k])
    _log_or_linear(axes[0], [err[:, k] for k in range(3)])
    axes[0].set_ylabel("tracking error $|z_d - z|$\n[m], [rad]")
    axes[0].legend(**LEGEND)
    V = np.asarray(rollout.V, dtype=float)
    axes[1].plot(rollout.t, np.where(V > 0, V, np.nan), color="tab:purple", label="V (eq. 13)")
    _log_or_linear(axes[1], [V])
    axes[1].set_ylabel("Lyapunov function V [J]")
    axes[1].legend(**LEGEND)
    fig.suptitle(f"Tracking error, {title}")
    return fig


def _contact_forces(rollout: Rollout, lim: Limits, binding: BindingMap, title: str) -> Figure:
    fig, axes = new_figure(3, height=2.1)
    rows = (
        ("normal force $f_i$ [N]", "$f_{i}$", 0),
        ("tangential force $\\lambda_i$ [N]", "$\\lambda_{i}$", 1),
        ("moment $m_i$ [N m]", "$m_{i}$", 2),
    )
    for ax, (ylabel, sym, k) in zip(axes, rows, strict=True):
        for i in range(2):
            ax.plot(
                rollout.t,
                rollout.contact[:, i, k],
                color=ARM_COLORS[i],
                label=sym.replace("i", str(i + 1)) + f" (arm {i + 1})",
            )
        ax.axhline(0.0, color="0.5", linewidth=0.8)
        ax.set_ylabel(ylabel)
    if rollout.grasp is not None:
        _grasp_limit_lines(axes, rollout)
    for ax in axes:
        ax.legend(**LEGEND)
    axes[0].set_title(
        "f > 0 pushes into the object; λ along the normal turned by +90°"
        + ("; grasp limits dashed" if rollout.grasp is not None else ""),
        fontsize="small",
    )
    fig.suptitle(f"Contact wrenches, {title}")
    return fig


def _joined_label(template: str, syms: list[str], js: list[int]) -> str:
    """``template`` naming the joints ``js`` of ``syms`` together (a limit shared by several)."""
    return template.format(sym=", ".join(syms[j] for j in js))


def _grasp_limit_lines(axes: Any, rollout: Rollout) -> None:
    """The scenario's grasp limits (DESIGN §13) on the contact-wrench panels: f_min and f_max
    on the normal forces, ±μ f_i (each arm's own, it moves with f_i) on the tangential forces,
    ±m_max on the moments."""
    assert rollout.grasp is not None
    fmin, fmax, mu, mmax = rollout.grasp[:4]
    dash = {"linestyle": "--", "linewidth": 1.0}
    for v, name in ((fmin, "$f_{min}$"), (fmax, "$f_{max}$")):
        if np.isfinite(v):
            axes[0].axhline(v, color="0.3", label=f"{name} = {v:g} N", **dash)
    if np.isfinite(mu):
        for i in range(2):
            f = rollout.contact[:, i, 0]
            label = f"±μ $f_{i + 1}$ (μ = {mu:g})"
            axes[1].plot(rollout.t, mu * f, color=ARM_COLORS[i], label=label, **dash)
            axes[1].plot(rollout.t, -mu * f, color=ARM_COLORS[i], **dash)
    if np.isfinite(mmax):
        axes[2].axhline(mmax, color="0.3", label=f"±$m_{{max}}$ = {mmax:g} N m", **dash)
        axes[2].axhline(-mmax, color="0.3", **dash)


_FIGURES: dict[str, Callable[[Rollout, Limits, BindingMap, str], Figure]] = {
    "joint_angles": _joint_angles,
    "joint_velocities": _joint_velocities,
    "joint_torques": _joint_torques,
    "object_pose": _object_pose,
    "tracking_error": _tracking_error,
    "contact_forces": _contact_forces,
}


# ---- rollout figures ------------------------------------------------------------------------
def rollout_figures(
    rollout: Rollout,
    out_dir: PathLike,
    prefix: str = "",
    limits: Mapping[str, Any] | None = None,
    binding: Mapping[str, Any] | Any | None = None,
    dpi: int = 120,
    names: Iterable[str] | None = None,
) -> list[str]:
    """Write the standard figures of a rollout as PNG files into ``out_dir`` (created).

    Files (each name preceded by ``prefix``), see :data:`FIGURE_NAMES`:
    joint_angles, joint_velocities, joint_torques (one panel per arm, three joints, limits
    dashed in the joint's colour, with a legend entry per joint where the joints' limits
    differ; torques: controller output solid, applied torque dashed where it differs),
    object_pose (x, y, θ reference vs actual), tracking_error (|e_p| and V of eq. 13, log
    scale), contact_forces (normal f_i, tangential λ_i, moment m_i of each contact).

    Parameters
    ----------
    limits : overrides of ``rollout.limits`` (keys joint_min, joint_max, velocity_max,
        torque_max, each (6,))
    binding : the binding constraint to mark (a mapping as in the optimize JSON, or a
        :class:`dualarm.sim.Binding`): kind
        (joint_angle | joint_velocity | torque), arm (1, 2), joint (1-3), time [s], value,
        optional limit
    names : a subset of :data:`FIGURE_NAMES` to write (default all)

    Returns
    -------
    The written file paths, in the order of :data:`FIGURE_NAMES`.
    """
    out = ensure_dir(out_dir)
    if binding is not None:
        if not isinstance(binding, Mapping) and hasattr(binding, "to_dict"):
            binding = binding.to_dict()  # a dualarm.sim.Binding
        _check_binding(binding)
    lim = _limits(rollout, limits)
    title = _run_title(rollout)
    chosen = set(FIGURE_NAMES if names is None else names)
    unknown = chosen - set(FIGURE_NAMES)
    if unknown:
        raise ValueError(f"unknown figure(s) {sorted(unknown)}; figures: {FIGURE_NAMES}")
    paths: list[str] = []
    for name in (n for n in FIGURE_NAMES if n in chosen):
        fig = _FIGURES[name](rollout, lim, binding, title)
        paths.append(save_figure(fig, out / f"{prefix}{name}.png", dpi))
    return paths
