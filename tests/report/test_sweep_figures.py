"""Sweep figures from table rows (no cluster, no planning): which files, and that every cell of
a map sits at its axis values with its T_f or its status."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from PIL import Image

from dualarm.report import sweep_figures as sf


def rows_2d(xs, ys, kinds=("cubic", "quintic"), cx="task.goal[0]", cy="task.goal[1]"):
    rows = []
    for (i, x), (j, y), kind in itertools.product(enumerate(xs), enumerate(ys), kinds):
        status = "ok" if (i + j) % 4 else ("invalid", "infeasible", "error")[(i + 2 * j) % 3]
        rows.append(
            {
                cx: x,
                cy: y,
                "trajectory": kind,
                "status": status,
                "duration": 1.0 + i + 10 * j if status == "ok" else None,
            }
        )
    return rows


def test_the_grid_puts_each_row_in_its_cell():
    xs, ys = [0.5, 0.7, 0.9], [1.2, 1.5]
    rows = rows_2d(xs, ys)
    T, status = sf._grid(rows, "quintic", "task.goal[0]", "task.goal[1]", xs, ys)
    assert T.shape == (2, 3)
    for r in (r for r in rows if r["trajectory"] == "quintic"):
        i, j = ys.index(r["task.goal[1]"]), xs.index(r["task.goal[0]"])
        assert status[i, j] == r["status"]
        if r["status"] == "ok":
            assert T[i, j] == r["duration"]
        else:
            assert np.isnan(T[i, j])


def test_cell_edges_are_midpoints_linear_or_geometric():
    assert np.allclose(
        sf._edges([1.0, 2.0, 4.0, 8.0]), [2**-0.5, 2**0.5, 8**0.5, 32**0.5, 128**0.5]
    )
    assert np.allclose(sf._edges([1.0, 2.0, 3.0]), [0.5, 1.5, 2.5, 3.5])
    assert np.allclose(sf._edges(["a", "b"]), [-0.5, 0.5, 1.5])
    assert sf._levels([{"c": 3.0}, {"c": 1.0}, {"c": 3.0}], "c") == [1.0, 3.0]
    assert sf._levels([{"c": "b"}, {"c": "a"}], "c") == ["b", "a"]  # the spec's order


@pytest.mark.medium
def test_a_workspace_map_with_the_arms(tmp_path, paper_system):
    rows = rows_2d(np.linspace(0.4, 1.4, 5).tolist(), np.linspace(1.2, 2.0, 4).tolist())
    (path,) = sf.sweep_figures(rows, ["task.goal[0]", "task.goal[1]"], ["cubic", "quintic"],
                               tmp_path, system=paper_system)  # fmt: skip
    assert path.endswith("sweep_map.png")
    with Image.open(path) as im:
        assert im.size[0] > im.size[1] > 300


@pytest.mark.medium
def test_one_axis_gives_lines_and_extra_axes_one_map_each(tmp_path):
    one = [
        {"object.mass": m, "trajectory": "quintic", "status": s, "duration": d}
        for m, s, d in [(1.0, "ok", 1.5), (2.0, "ok", 1.7), (4.0, "infeasible", None)]
    ]
    (lines,) = sf.sweep_figures(one, ["object.mass"], ["quintic"], tmp_path)
    assert lines.endswith("sweep_lines.png")
    three = [
        {**r, "plant.object_mass_scale": s}
        for s in (1.0, 1.2)
        for r in rows_2d([1.0, 2.0], ["a", "b"], ("cubic",), "object.mass", "optimizer.crossover")
    ]
    axes = ["object.mass", "optimizer.crossover", "plant.object_mass_scale"]
    files = sf.sweep_figures(three, axes, ["cubic"], tmp_path / "maps")
    assert [p.rsplit("/", 1)[1] for p in files] == ["sweep_map_00.png", "sweep_map_01.png"]
