"""Rollout, convergence and comparison figures: the files exist and are valid images; the
joint figures' legends name the limits they draw."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from PIL import Image

from dualarm.report import comparison, convergence, figures
from dualarm.report.comparison import TorqueSeries, as_torque_series, comparison_figure
from dualarm.report.convergence import convergence_figure
from dualarm.report.figures import FIGURE_NAMES, rollout_figures
from dualarm.report.style import JOINT_COLORS, SHARED_LIMIT_COLOR, limit_lines


def _check_png(path, min_w=300, min_h=200):
    p = Path(path)
    assert p.is_file()
    with Image.open(p) as im:
        assert im.format == "PNG"
        im.verify()
    with Image.open(p) as im:
        w, h = im.size
    assert w >= min_w and h >= min_h
    assert w <= 4000 and h <= 4000


@pytest.mark.medium
def test_rollout_figures(tmp_path, short_rollout):
    binding = {"kind": "torque", "arm": 2, "joint": 1, "time": 0.2, "value": -29.9, "limit": 30.0}
    out = tmp_path / "figs"
    paths = rollout_figures(short_rollout, out, prefix="run_", binding=binding, dpi=50)
    assert [Path(p).name for p in paths] == [f"run_{n}.png" for n in FIGURE_NAMES]
    for p in paths:
        _check_png(p)
    # only the figures, no temporary files
    assert sorted(p.name for p in out.iterdir()) == sorted(Path(p).name for p in paths)


@pytest.mark.medium
def test_rollout_figures_saturation_and_limits(tmp_path, realistic_rollout):
    ro = realistic_rollout
    assert np.any(ro.tau != ro.tau_applied)  # the dashed "applied" branch is exercised
    binding = SimpleNamespace(
        to_dict=lambda: {"kind": "joint_velocity", "arm": 1, "joint": 3, "time": 0.1, "value": 1.0}
    )
    limits = {"velocity_max": np.full(6, 5.0)}
    paths = rollout_figures(ro, tmp_path, limits=limits, binding=binding, dpi=40)
    assert len(paths) == len(FIGURE_NAMES)
    for p in paths:
        _check_png(p, 200, 150)


def _limit_entries(ax):
    """(text, colour) of the legend entries that name a limit."""
    leg = ax.get_legend()
    return [
        (text.get_text(), to_rgba(handle.get_color()))
        for text, handle in zip(leg.get_texts(), leg.legend_handles, strict=True)
        if "limit" in text.get_text()
    ]


def _joint_figure(name, rollout, limits=None):
    lim = figures._limits(rollout, limits)
    return figures._FIGURES[name](rollout, lim, None, "test")


def test_joint_angle_legend_matches_its_lines(short_rollout):
    # the paper's joint 1 has other angle limits than joints 2 and 3: joint 1's lines in its
    # colour, the lines joints 2 and 3 share drawn once in the neutral colour, and each legend
    # entry looks like its line
    fig = _joint_figure("joint_angles", short_rollout)
    for arm, ax in enumerate(fig.axes[:2], start=1):
        assert _limit_entries(ax) == [
            (f"$\\theta_{{{arm}1}}$ limits", to_rgba(JOINT_COLORS[0])),
            (f"$\\theta_{{{arm}2}}$, $\\theta_{{{arm}3}}$ limits", to_rgba(SHARED_LIMIT_COLOR)),
        ]
        limit_colors = {
            to_rgba(line.get_color()) for line in ax.lines if line.get_linestyle() == "--"
        }
        assert limit_colors == {to_rgba(JOINT_COLORS[0]), to_rgba(SHARED_LIMIT_COLOR)}
    fig.clear()


def test_shared_limits_have_one_legend_entry(short_rollout):
    # equal torque limits on every joint: their lines coincide, one entry
    fig = _joint_figure("joint_torques", short_rollout)
    for ax in fig.axes[:2]:
        assert [text for text, _ in _limit_entries(ax)] == ["±torque limit"]
    fig.clear()
    fig = _joint_figure("joint_torques", short_rollout, {"torque_max": [10, 20, 30, 10, 20, 30]})
    assert [text for text, _ in _limit_entries(fig.axes[1])] == [
        f"±$\\tau_{{2{j}}}$ limit" for j in (1, 2, 3)
    ]
    fig.clear()


def test_limit_lines_label_the_first_finite_line():
    fig = Figure()
    FigureCanvasAgg(fig)
    ax = fig.subplots()

    def labels():
        return [line.get_label() for line in ax.lines if not line.get_label().startswith("_")]

    lo, hi = np.array([-np.inf, -1.0, -2.0]), np.array([1.0, 1.0, np.inf])
    limit_lines(ax, lo, hi, "limits", ["a", "b", "c"])
    assert len(ax.lines) == 4  # infinite limits are not drawn
    assert labels() == ["a", "b", "c"]
    ax.clear()
    limit_lines(ax, None, np.array([np.inf, 2.0, 2.0]), "shared", ["a", "b", "c"])
    assert len(ax.lines) == 1 and labels() == ["b, c"]  # joint 1 has none; 2 and 3 share
    ax.clear()
    limit_lines(ax, -np.full(3, 2.0), np.full(3, 2.0), "shared", ["a", "b", "c"])
    assert len(ax.lines) == 2 and labels() == ["shared"]  # drawn once, not three times
    assert {line.get_color() for line in ax.lines} == {SHARED_LIMIT_COLOR}
    ax.clear()
    limit_lines(ax, np.array([np.inf, 0.0, 1.0]), None, "one", None)
    assert labels() == ["one"]  # without joint labels: one entry, on the first drawn line


def test_figures_keeps_the_names_imported_from_it():
    assert figures.convergence_figure is convergence.convergence_figure
    assert figures.comparison_figure is comparison.comparison_figure
    assert figures.TorqueSeries is comparison.TorqueSeries
    assert figures.as_torque_series is comparison.as_torque_series


def test_rollout_figures_bad_binding(tmp_path, short_rollout):
    with pytest.raises(ValueError, match="binding kind"):
        rollout_figures(short_rollout, tmp_path, binding={"kind": "speed", "arm": 1, "joint": 1})
    assert list(tmp_path.iterdir()) == []


def _history(n=8):
    return [
        SimpleNamespace(
            generation=g,
            best=2.0 - 0.01 * g,
            mean=5.0 / (g + 1) + 2.0,
            feasible=min(30, 10 + 3 * g),
            evaluations=30 + 25 * g,
        )
        for g in range(n)
    ]


@pytest.mark.medium
def test_convergence_figure(tmp_path):
    p = convergence_figure(_history(), tmp_path / "conv.png", title="GA", dpi=50)
    _check_png(p)
    # a GAResult-like object with .history, and a huge penalty spread (log axis)
    hist = _history(3)
    hist[0].mean = 1e4
    p2 = convergence_figure(SimpleNamespace(history=hist), tmp_path / "conv2.png", dpi=50)
    _check_png(p2)
    with pytest.raises(ValueError):
        convergence_figure([], tmp_path / "none.png")


def test_comparison_figure(tmp_path, paper_system, short_rollout):
    open_loop = TorqueSeries.from_inverse_dynamics(paper_system, short_rollout.trajectory, n=101)
    assert open_loop.tau.shape == (101, 6)
    # the closed loop tracks the model exactly in the paper scenario: torques agree
    tau_cl = np.array([np.interp(open_loop.t, short_rollout.t, c) for c in short_rollout.tau.T]).T
    np.testing.assert_allclose(open_loop.tau, tau_cl, atol=0.05 * np.abs(tau_cl).max())
    p = comparison_figure(
        {
            "open loop (inverse dynamics)": open_loop,
            "closed loop": short_rollout,
            "pair": (open_loop.t, 0.5 * open_loop.tau),
            "dict": {"t": open_loop.t, "tau": 0.25 * open_loop.tau},
        },
        tmp_path / "cmp.png",
        title="compare",
        dpi=50,
    )
    _check_png(p)


def test_torque_series_validation(short_rollout):
    with pytest.raises(ValueError):
        TorqueSeries(np.zeros(3), np.zeros((3, 5)))
    s = as_torque_series(short_rollout)
    assert s.tau is short_rollout.tau or np.array_equal(s.tau, short_rollout.tau)
    np.testing.assert_array_equal(s.torque_max, short_rollout.limits["torque_max"])
    with pytest.raises(TypeError):
        as_torque_series(42)
