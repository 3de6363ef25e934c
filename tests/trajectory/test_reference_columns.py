"""Reference files are read by column name (issue 19, item 1 and the byte-order mark of item
15): any order of ``t,x,y,theta`` and the optional derivatives is the same motion."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.trajectory import task_trajectory

runner = CliRunner()
CANONICAL = ["t", "x", "y", "theta", "dx", "dy", "dtheta", "ddx", "ddy", "ddtheta"]


def samples(paper, T=2.0, n=41):
    tr = task_trajectory(paper, "quintic", T)
    t = np.linspace(0.0, T, n)
    z, zd, zdd = tr.evaluate(t)
    return np.column_stack([t, z, zd, zdd])


def write(path, names, rows, bom=False):
    text = ",".join(names) + "\n"
    text += "\n".join(",".join(f"{v:.17g}" for v in r) for r in rows) + "\n"
    path.write_text(("\ufeff" if bom else "") + text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    "order",
    [
        ["y", "x", "theta", "t"],
        ["theta", "t", "y", "x"],
        ["ddtheta", "dx", "t", "ddx", "y", "dy", "x", "dtheta", "theta", "ddy"],
    ],
)
def test_columns_in_any_order_are_the_same_motion(tmp_path, paper, order):
    rows = samples(paper)
    idx = [CANONICAL.index(c) for c in order]
    canonical = CANONICAL[: 4 if len(order) == 4 else 10]
    a = dualarm.reference_trajectory(write(tmp_path / "a.csv", canonical, rows[:, : len(order)]))
    b = dualarm.reference_trajectory(write(tmp_path / "b.csv", order, rows[:, idx]), paper)
    c = dualarm.reference_trajectory(rows[:, idx], paper, columns=order)  # an array, named
    assert b.duration == a.duration == 2.0
    for other in (b, c):
        np.testing.assert_array_equal(other.breaks, a.breaks)
        np.testing.assert_array_equal(other.coefs, a.coefs)  # the same numbers, bit for bit


def test_the_issue_s_y_x_theta_t_file_is_a_2_s_motion(tmp_path, paper):
    # before: t was read from the first column (y), a 0.45-s motion, INFEASIBLE at -6.7e7 N m
    rows = samples(paper, n=201)[:, [2, 1, 3, 0]]
    f = write(tmp_path / "yxt.csv", ["y", "x", "theta", "t"], rows)
    r = runner.invoke(app, ["simulate", "--reference", str(f)])
    assert r.exit_code == 0, r.output
    assert "paper reference yxt.csv T_f = 2 s: feasible" in r.stdout


def test_a_byte_order_mark_is_accepted(tmp_path, paper):
    rows = samples(paper)[:, :4]
    plain = dualarm.reference_trajectory(write(tmp_path / "a.csv", CANONICAL[:4], rows))
    marked = dualarm.reference_trajectory(write(tmp_path / "b.csv", CANONICAL[:4], rows, bom=True))
    np.testing.assert_array_equal(marked.coefs, plain.coefs)


def test_named_array_columns_are_checked(paper):
    rows = samples(paper)[:, :4]
    with pytest.raises(dualarm.DualArmError, match="the reference array: columns: unknown"):
        dualarm.reference_trajectory(rows, paper, columns=["t", "x", "y", "phi"])
    with pytest.raises(dualarm.DualArmError, match="3 column names for 4 columns"):
        dualarm.reference_trajectory(rows, paper, columns=["t", "x", "y"])
