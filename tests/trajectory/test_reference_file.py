"""Your own motion in: ``simulate --reference FILE.csv`` and ``dualarm.reference_trajectory``,
a C² spline through the samples, checked and judged like any other run; each mistake in the
file is one line naming the file, the line and the column."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.trajectory import task_trajectory

runner = CliRunner()
HEADER = "t,x,y,theta,dx,dy,dtheta,ddx,ddy,ddtheta"


def quintic_samples(paper, T=2.0, n=201):
    tr = task_trajectory(paper, "quintic", T)
    t = np.linspace(0.0, T, n)
    z, zd, zdd = tr.evaluate(t)
    return tr, np.column_stack([t, z, zd, zdd])


def write(tmp_path, rows, header=HEADER, name="motion.csv"):
    f = tmp_path / name
    text = header + "\n" + "\n".join(",".join(f"{v:.17g}" for v in r) for r in rows) + "\n"
    f.write_text(text)
    return f


def test_samples_of_the_quintic_reproduce_the_quintic(tmp_path, paper):
    # with values, velocities and accelerations the quintic Hermite spline of the samples of a
    # quintic is that quintic (up to rounding): the closed loop runs the same motion
    tr, rows = quintic_samples(paper, n=11)
    ref = dualarm.reference_trajectory(write(tmp_path, rows), paper)
    t = np.linspace(0.0, 2.0, 1001)
    for a, b in zip(ref.evaluate(t), tr.evaluate(t), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-12)
    ro_ref, ro = dualarm.simulate(paper, ref), dualarm.simulate(paper, tr)
    np.testing.assert_allclose(ro_ref.tau, ro.tau, atol=1e-8)
    assert ro_ref.feasible == ro.feasible


@pytest.mark.parametrize("columns", [4, 7, 10])
def test_the_spline_is_c2(paper, columns):
    _, rows = quintic_samples(paper, n=9)
    ref = dualarm.reference_trajectory(rows[:, :columns], paper)
    inner = ref.breaks[1:-1]
    for k in range(3):  # value, velocity and acceleration continuous at every knot
        left = ref.evaluate(inner - 1e-9)[k]
        right = ref.evaluate(inner + 1e-9)[k]
        np.testing.assert_allclose(left, right, atol=1e-6)
    if columns == 4:  # poses only: at rest at both ends (clamped spline)
        np.testing.assert_allclose(ref.evaluate(np.array([0.0, 2.0]))[1], 0.0, atol=1e-14)


def test_simulate_reference_verdicts(tmp_path, paper):
    _, rows = quintic_samples(paper, T=2.0)
    f = write(tmp_path, rows)
    r = runner.invoke(app, ["simulate", "--reference", str(f), "--export", str(tmp_path / "p.csv")])
    assert r.exit_code == 0, r.output
    assert "paper reference motion.csv T_f = 2 s: feasible" in r.stdout
    assert (tmp_path / "p.csv").read_text().startswith("t,x,y,theta,")
    _, fast = quintic_samples(paper, T=1.4)  # too fast: the torque limit breaks
    r = runner.invoke(app, ["simulate", "--reference", str(write(tmp_path, fast, name="f.csv"))])
    assert r.exit_code == 1 and "INFEASIBLE" in r.stdout and "torque" in r.stdout


def bad(tmp_path, text, *needles, scenario=("-s", "paper")):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    r = runner.invoke(app, ["simulate", "--reference", str(f), *scenario])
    assert r.exit_code == 2, r.output
    err = r.stderr.strip()
    assert len(err.splitlines()) == 1 and err.startswith(f"dualarm: error: {f}"), err
    for n in needles:
        assert n in err, err


START = "0.54,1.4,0"


@pytest.mark.parametrize(
    "text,needles",
    [
        ("", ("empty file",)),
        ("t,x,y\n0,0.54,1.4\n1,0.6,1.5\n", ("line 1", "missing column(s) theta")),
        (f"t,x,y,theta,speed\n0,{START},1\n1,{START},1\n", ("line 1", "unknown column 'speed'")),
        (f"t,x,y,theta,dx\n0,{START},0\n1,{START},0\n", ("dx given without dy, dtheta",)),
        (
            f"t,x,y,theta,ddx,ddy,ddtheta\n0,{START},0,0,0\n1,{START},0,0,0\n",
            ("accelerations need the velocities",),
        ),
        (f"t,x,y,theta\n0,{START}\n", ("at least 2 rows",)),
        (f"t,x,y,theta\n0,{START}\n1,0.6,abc,0\n", ("line 3, column y", "'abc' is not a number")),
        (f"t,x,y,theta\n0,{START}\n1,0.6,1.5\n", ("line 3", "expected 4 values, got 3")),
        (f"t,x,y,theta\n0,{START}\n1,0.6,inf,0\n", ("line 3, column y", "finite")),
        (
            f"t,x,y,theta\n0,{START}\n1,0.6,1.5,0\n1,0.7,1.6,0\n",
            ("line 4, column t", "increase strictly"),
        ),
        (
            "t,x,y,theta\n0,0.6,1.4,0\n1,0.7,1.5,0\n",
            ("line 2, column x", "starts at 0.6", "task.start x = 0.54"),
        ),
    ],
)
def test_bad_reference_files(tmp_path, text, needles):
    bad(tmp_path, text, *needles)


def test_reference_file_that_is_missing_or_a_directory(tmp_path):
    r = runner.invoke(app, ["simulate", "--reference", str(tmp_path)])
    assert r.exit_code == 2 and "is a directory" in r.stderr
    r = runner.invoke(app, ["simulate", "--reference", str(tmp_path / "none.csv")])
    assert r.exit_code == 2 and "no such reference file" in r.stderr


def test_reference_options_exclude_the_polynomial_ones(tmp_path, paper):
    _, rows = quintic_samples(paper)
    f = str(write(tmp_path, rows))
    r = runner.invoke(app, ["simulate", "--reference", f, "-T", "2"])
    assert r.exit_code == 2 and "exactly one of --duration T or --reference" in r.stderr
    r = runner.invoke(app, ["simulate", "--reference", f, "-t", "cubic"])
    assert r.exit_code == 2 and "leave it out with --reference" in r.stderr


def test_reference_arrays_in_the_api(paper):
    with pytest.raises(dualarm.DualArmError, match=r"shape \(N, 4\), \(N, 7\) or \(N, 10\)"):
        dualarm.reference_trajectory(np.zeros((5, 5)))
    with pytest.raises(dualarm.DualArmError, match="increase strictly"):
        dualarm.reference_trajectory(np.zeros((3, 4)))
    far = np.array([[0.0, 1.0, 1.4, 0.0], [1.0, 1.1, 1.4, 0.0]])
    with pytest.raises(dualarm.DualArmError, match="row 0, column x"):
        dualarm.reference_trajectory(far, paper)
    shifted = np.array([[5.0, *paper.task.start], [7.0, *paper.task.goal]])
    ref = dualarm.reference_trajectory(shifted, paper)
    assert ref.t0 == 0.0 and ref.duration == 2.0  # times count from the first row
