"""Static figures of a rollout, of a GA run and of torque comparisons (the paper's Fig. 4-21).

Figures are built with the matplotlib object API (:class:`matplotlib.figure.Figure` on an Agg
canvas): no pyplot, no global state, no GUI. Every file is written atomically
(:func:`dualarm.report.export.save_figure_atomic`). Units are SI: m, rad, s, N, N m.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure

from dualarm.report.export import ensure_dir, save_figure_atomic

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from dualarm.model.system import DualArmSystem
    from dualarm.sim.simulate import Rollout
    from dualarm.trajectory.polynomial import Trajectory

PathLike = str | os.PathLike[str]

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

JOINT_COLORS = ("tab:blue", "tab:orange", "tab:green")
ARM_COLORS = ("tab:blue", "tab:red")
# Limit lines of the three joints usually coincide; interleaved dashes keep every colour visible.
_LIMIT_DASHES = ((0, (4, 8)), (4, (4, 8)), (8, (4, 8)))
_LEGEND = dict(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", borderaxespad=0.0)

_KIND_INFO = {
    # kind: (figure, symbol, unit, limit-key)
    "joint_angle": ("joint_angles", r"\theta", "rad", None),
    "joint_velocity": ("joint_velocities", r"\dot\theta", "rad/s", "velocity_max"),
    "torque": ("joint_torques", r"\tau", "N m", "torque_max"),
}


# ---- helpers --------------------------------------------------------------------------------
def _figure(nrows: int, height: float = 2.3, width: float = 8.0) -> tuple[Figure, list[Axes]]:
    fig = Figure(figsize=(width, 0.9 + height * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, 1, sharex=True, squeeze=False)[:, 0]
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time t [s]")
    return fig, list(axes)


def _save(fig: Figure, path: PathLike, dpi: int) -> str:
    try:
        save_figure_atomic(fig, path, dpi=dpi)
    finally:
        fig.clear()
    return str(path)


def _run_title(rollout: Rollout) -> str:
    tr = rollout.trajectory
    text = f"scenario {rollout.scenario}: {tr.kind} trajectory, $T_f$ = {tr.duration:.4g} s"
    if not rollout.completed:
        text += f" (stopped: {rollout.status})"
    return text


def _limits(rollout: Rollout, limits: Mapping[str, Any] | None) -> dict[str, np.ndarray]:
    out = {k: np.asarray(v, dtype=float) for k, v in (rollout.limits or {}).items()}
    if limits:
        out.update({k: np.asarray(v, dtype=float) for k, v in limits.items()})
    return out


def _darker(color: str, factor: float = 0.6) -> tuple[float, float, float]:
    r, g, b = to_rgb(color)
    return (r * factor, g * factor, b * factor)


def _sym(symbol: str, arm: int, joint: int) -> str:
    return f"${symbol}_{{{arm}{joint}}}$"


def _limit_lines(ax: Axes, lo: np.ndarray | None, hi: np.ndarray | None, label: str) -> None:
    """Dashed horizontal limit lines in each joint's colour; one legend entry."""
    for j in range(3):
        for k, v in enumerate((lo, hi)):
            if v is None or not np.isfinite(v[j]):
                continue
            ax.axhline(
                v[j],
                color=JOINT_COLORS[j],
                linestyle=_LIMIT_DASHES[j],
                linewidth=1.2,
                zorder=1.5,
                label=label if (j == 0 and k == 0) else None,
            )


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
    _, symbol, unit, _ = _KIND_INFO[kind]
    text = f"binding {_sym(symbol, arm, joint)} = {value:.4g} {unit}\nat t = {time:.3f} s"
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


def _joint_figure(
    rollout: Rollout,
    data: np.ndarray,
    symbol: str,
    unit: str,
    what: str,
    lo: np.ndarray | None,
    hi: np.ndarray | None,
    limit_label: str,
    binding: Mapping[str, Any] | None,
    kind: str,
    second: np.ndarray | None = None,
) -> Figure:
    """Two panels (arm 1, arm 2), three joints each, limits dashed; ``second`` (N, 6) is drawn
    dashed where it differs from ``data`` (the applied torque)."""
    fig, axes = _figure(2, height=2.6)
    t = rollout.t
    for i, ax in enumerate(axes):
        for j in range(3):
            col = 3 * i + j
            ax.plot(t, data[:, col], color=JOINT_COLORS[j], label=_sym(symbol, i + 1, j + 1))
            if second is not None:
                differs = ~np.isclose(second[:, col], data[:, col], rtol=1e-9, atol=1e-9)
                if np.any(differs):
                    # keep one neighbour on each side so short stretches show as segments
                    show = differs.copy()
                    show[1:] |= differs[:-1]
                    show[:-1] |= differs[1:]
                    ax.plot(
                        t,
                        np.where(show, second[:, col], np.nan),
                        color=_darker(JOINT_COLORS[j]),
                        linestyle=(0, (2.0, 1.2)),
                        linewidth=2.2,
                        zorder=3,
                        label=f"{_sym(symbol, i + 1, j + 1)} applied",
                    )
        sl = slice(3 * i, 3 * i + 3)
        _limit_lines(
            ax,
            None if lo is None else lo[sl],
            None if hi is None else hi[sl],
            limit_label,
        )
        if binding is not None and binding["kind"] == kind and int(binding["arm"]) == i + 1:
            _mark_binding(ax, binding)
        ax.set_ylabel(f"arm {i + 1} {what} [{unit}]")
        ax.legend(**_LEGEND)
    return fig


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


# ---- rollout figures ------------------------------------------------------------------------
def rollout_figures(
    rollout: Rollout,
    out_dir: PathLike,
    prefix: str = "",
    limits: Mapping[str, Any] | None = None,
    binding: Mapping[str, Any] | Any | None = None,
    dpi: int = 120,
) -> list[str]:
    """Write the standard figures of a rollout as PNG files into ``out_dir`` (created).

    Files (each name preceded by ``prefix``), see :data:`FIGURE_NAMES`:
    joint_angles, joint_velocities, joint_torques (one panel per arm, three joints, limits
    dashed in the joint's colour; torques: controller output solid, applied torque dashed where
    it differs), object_pose (x, y, θ reference vs actual), tracking_error (|e_p| and V of
    eq. 13, log scale), contact_forces (normal f_i, tangential λ_i, moment m_i of each contact).

    Parameters
    ----------
    limits : overrides of ``rollout.limits`` (keys joint_min, joint_max, velocity_max,
        torque_max, each (6,))
    binding : the binding constraint to mark (a mapping as in the optimize JSON, or a
        :class:`dualarm.plan.constraints.Binding`): kind
        (joint_angle | joint_velocity | torque), arm (1, 2), joint (1-3), time [s], value,
        optional limit

    Returns
    -------
    The written file paths, in the order of :data:`FIGURE_NAMES`.
    """
    out = ensure_dir(out_dir)
    if binding is not None:
        if not isinstance(binding, Mapping) and hasattr(binding, "to_dict"):
            binding = binding.to_dict()  # a dualarm.plan.constraints.Binding
        _check_binding(binding)
    lim = _limits(rollout, limits)
    title = _run_title(rollout)
    paths: list[str] = []

    def path(name: str) -> Path:
        return out / f"{prefix}{name}.png"

    # joint angles
    fig = _joint_figure(
        rollout,
        rollout.q,
        r"\theta",
        "rad",
        "joint angle",
        lim.get("joint_min"),
        lim.get("joint_max"),
        "joint limits",
        binding,
        "joint_angle",
    )
    fig.suptitle(f"Joint angles, {title}")
    paths.append(_save(fig, path("joint_angles"), dpi))

    # joint velocities
    vmax = lim.get("velocity_max")
    fig = _joint_figure(
        rollout,
        rollout.qd,
        r"\dot\theta",
        "rad/s",
        "joint velocity",
        None if vmax is None else -vmax,
        vmax,
        "±velocity limit",
        binding,
        "joint_velocity",
    )
    fig.suptitle(f"Joint velocities, {title}")
    paths.append(_save(fig, path("joint_velocities"), dpi))

    # joint torques
    tmax = lim.get("torque_max")
    fig = _joint_figure(
        rollout,
        rollout.tau,
        r"\tau",
        "N m",
        "joint torque",
        None if tmax is None else -tmax,
        tmax,
        "±torque limit",
        binding,
        "torque",
        second=rollout.tau_applied,
    )
    fig.suptitle(f"Joint torques (controller output), {title}")
    paths.append(_save(fig, path("joint_torques"), dpi))

    # object pose
    fig, axes = _figure(3, height=2.0)
    names = (("x", "m"), ("y", "m"), (r"\theta", "rad"))
    for k, ax in enumerate(axes):
        sym, unit = names[k]
        ax.plot(rollout.t, rollout.z_ref[:, k], color="0.35", linestyle="--", label="reference")
        ax.plot(rollout.t, rollout.z[:, k], color="tab:blue", linewidth=1.3, label="actual")
        ax.set_ylabel(f"object ${sym}$ [{unit}]")
        ax.legend(**_LEGEND)
    fig.suptitle(f"Object pose, {title}")
    paths.append(_save(fig, path("object_pose"), dpi))

    # tracking error and V
    fig, axes = _figure(2, height=2.4)
    err = np.abs(rollout.e_p)
    labels = ("$|e_x|$ [m]", "$|e_y|$ [m]", r"$|e_\theta|$ [rad]")
    for k in range(3):
        ax_vals = np.where(err[:, k] > 0, err[:, k], np.nan)
        axes[0].plot(rollout.t, ax_vals, color=JOINT_COLORS[k], label=labels[k])
    _log_or_linear(axes[0], [err[:, k] for k in range(3)])
    axes[0].set_ylabel("tracking error $|z_d - z|$\n[m], [rad]")
    axes[0].legend(**_LEGEND)
    V = np.asarray(rollout.V, dtype=float)
    axes[1].plot(rollout.t, np.where(V > 0, V, np.nan), color="tab:purple", label="V (eq. 13)")
    _log_or_linear(axes[1], [V])
    axes[1].set_ylabel("Lyapunov function V [J]")
    axes[1].legend(**_LEGEND)
    fig.suptitle(f"Tracking error, {title}")
    paths.append(_save(fig, path("tracking_error"), dpi))

    # contact forces
    fig, axes = _figure(3, height=2.1)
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
        ax.legend(**_LEGEND)
    axes[0].set_title(
        "f > 0 pushes into the object; λ along the normal turned by +90°", fontsize="small"
    )
    fig.suptitle(f"Contact wrenches, {title}")
    paths.append(_save(fig, path("contact_forces"), dpi))
    return paths


# ---- GA convergence -------------------------------------------------------------------------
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
        evaluations (:class:`dualarm.plan.ga.GenerationStats`), or an object with such a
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

    fig, axes = _figure(1, height=3.6)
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
    return _save(fig, path, dpi)


# ---- torque comparison ----------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class TorqueSeries:
    """Joint torques that are not a Rollout, e.g. open-loop inverse dynamics.

    t : (N,) time [s]; tau : (N, 6) joint torques [N m]; torque_max : optional (6,) limits.
    """

    t: np.ndarray
    tau: np.ndarray
    torque_max: np.ndarray | None = None

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        tau = np.asarray(self.tau, dtype=float)
        if t.ndim != 1 or tau.shape != (len(t), 6):
            raise ValueError(
                f"TorqueSeries needs t (N,) and tau (N, 6), got {t.shape}, {tau.shape}"
            )
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "tau", tau)
        if self.torque_max is not None:
            object.__setattr__(self, "torque_max", np.asarray(self.torque_max, dtype=float))

    @classmethod
    def from_rollout(cls, rollout: Rollout, applied: bool = False) -> TorqueSeries:
        """The controller output (or, with ``applied``, the applied torque) of a rollout."""
        tau = rollout.tau_applied if applied else rollout.tau
        return cls(rollout.t, tau, (rollout.limits or {}).get("torque_max"))

    @classmethod
    def from_inverse_dynamics(
        cls, system: DualArmSystem, trajectory: Trajectory, n: int = 501
    ) -> TorqueSeries:
        """Open-loop torques τ(t) = inverse dynamics of the model along the reference
        (minimum-norm force distribution), at ``n`` evenly spaced times."""
        t = np.linspace(trajectory.t0, trajectory.t0 + trajectory.duration, n)
        z, zd, zdd = trajectory.evaluate(t)
        q = system.joint_angles(z)
        tau = system.inverse_dynamics(z, zd, zdd, q=q)
        return cls(t, np.asarray(tau), system.torque_max)


def as_torque_series(obj: Any) -> TorqueSeries:
    """A TorqueSeries from a Rollout, a TorqueSeries, a (t, tau) pair or a mapping with keys
    ``t`` and ``tau`` (and optionally ``torque_max``)."""
    if isinstance(obj, TorqueSeries):
        return obj
    if hasattr(obj, "tau") and hasattr(obj, "t") and hasattr(obj, "tau_applied"):
        return TorqueSeries.from_rollout(obj)
    if isinstance(obj, Mapping):
        return TorqueSeries(obj["t"], obj["tau"], obj.get("torque_max"))
    if isinstance(obj, Sequence) and len(obj) == 2:
        return TorqueSeries(obj[0], obj[1])
    raise TypeError(f"cannot read torques from {type(obj).__name__}")


_STYLES = ("-", "--", "-.", ":")


def comparison_figure(
    rollouts: Mapping[str, Any],
    path: PathLike,
    title: str = "",
    joints: Sequence[int] = (0, 3),
    torque_max: Sequence[float] | np.ndarray | None = None,
    dpi: int = 120,
) -> str:
    """Torques of several runs overlaid, one panel per joint (default joint 1 of each arm).

    Parameters
    ----------
    rollouts : label -> Rollout (its controller output τ), :class:`TorqueSeries`,
        (t (N,), tau (N, 6)) pair or {"t": ..., "tau": ...}; e.g. {"open loop (inverse
        dynamics)": TorqueSeries.from_inverse_dynamics(system, traj), "closed loop": rollout}
    joints : indices 0-5 into the 6-vector [arm 1 joints 1-3, arm 2 joints 1-3]
    torque_max : (6,) limits drawn as ±dashed lines; default the first series that has them
    """
    series = {label: as_torque_series(v) for label, v in rollouts.items()}
    if not series:
        raise ValueError("comparison_figure needs at least one series")
    if torque_max is None:
        torque_max = next((s.torque_max for s in series.values() if s.torque_max is not None), None)
    tmax = None if torque_max is None else np.asarray(torque_max, dtype=float)
    fig, axes = _figure(len(joints), height=2.6)
    for ax, j in zip(axes, joints, strict=True):
        arm, jj = divmod(int(j), 3)
        for k, (label, s) in enumerate(series.items()):
            ax.plot(
                s.t,
                s.tau[:, j],
                color=f"C{k % 10}",
                linestyle=_STYLES[k % len(_STYLES)],
                linewidth=1.5,
                label=label,
            )
        if tmax is not None and np.isfinite(tmax[j]):
            for sign in (-1.0, 1.0):
                ax.axhline(
                    sign * tmax[j],
                    color="0.3",
                    linestyle=(0, (5, 4)),
                    linewidth=1.0,
                    label="±torque limit" if sign > 0 else None,
                )
        sym = _sym(r"\tau", arm + 1, jj + 1)
        ax.set_ylabel(f"{sym} arm {arm + 1} joint {jj + 1} [N m]")
        ax.legend(**_LEGEND)
    fig.suptitle(title or "Joint torques compared")
    return _save(fig, path, dpi)
