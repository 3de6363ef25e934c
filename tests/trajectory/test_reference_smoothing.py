"""Dense references written at ordinary precision are fitted, not interpolated (issue 19, item
2): a C² spline through every sample of a 1 kHz motion written to 6 decimals differentiates
the rounding twice (55 N m, infeasible, where the motion needs 26.2 N m)."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

import dualarm
from dualarm.cli import app
from dualarm.trajectory import task_trajectory
from dualarm.trajectory.reference_file import reference_fit
from dualarm.trajectory.smoothing import printed_quantum

runner = CliRunner()

PEAK_TOL = 1e-3
"""[N m] between the fitted references and the exact quintic: the rounding noise (σ = 2.9e-7 m
at 6 decimals) averaged by a fit over 2001 samples moves the feed-forward torque by ~1e-5 N m
(measured 4e-6); 1e-3 N m is 1/30000 of the limit, far below the 29 N m the interpolation of
the 6-decimal file was off by."""


@pytest.fixture(scope="module")
def files(tmp_path_factory, paper):
    """The 2-s quintic on paper at 1 kHz, written to 6 and to 9 decimals."""
    tr = task_trajectory(paper, "quintic", 2.0)
    t = np.linspace(0.0, 2.0, 2001)
    rows = np.column_stack([t, tr.evaluate(t)[0]])
    out = {}
    for d in (6, 9):
        f = tmp_path_factory.mktemp("dense") / f"q{d}.csv"
        body = "\n".join(",".join(f"{v:.{d}f}" for v in r) for r in rows)
        f.write_text("t,x,y,theta\n" + body + "\n")
        out[d] = f
    return tr, out


def peak(paper, tr):
    ro = dualarm.simulate(paper, tr)
    return ro.feasible, float(np.abs(ro.tau).max())


def test_6_and_9_decimals_give_the_quintic_s_verdict_and_peak_torque(paper, files):
    exact, f = files
    ok, tau = peak(paper, exact)
    assert ok and abs(tau - 26.2078) < 1e-3
    for d in (6, 9):
        ref, fit = reference_fit(f[d], paper)
        assert fit.method == "smoothed" and fit.note.startswith(f"note: {f[d]}: fitted")
        ok_d, tau_d = peak(paper, ref)
        assert ok_d, d
        assert abs(tau_d - tau) < PEAK_TOL, (d, tau_d, tau)


def test_interpolating_the_6_decimals_is_noise_and_is_warned(paper, files):
    # the behaviour before the fix, still there with smooth="off": infeasible, and warned
    _, f = files
    ref, fit = reference_fit(f[6], paper, smooth="off")
    assert fit.method == "interpolated" and fit.noise.ratio > 1.0  # noise above the signal
    assert fit.note.startswith(f"warning: {f[6]}: the interpolated accelerations are mostly")
    ok, tau = peak(paper, ref)
    assert not ok and tau > 50.0


def test_exact_samples_are_interpolated_as_before(paper):
    # written to 17 digits at 100 Hz: no noise worth a fit, the C² interpolation is kept
    tr = task_trajectory(paper, "quintic", 2.0)
    t = np.linspace(0.0, 2.0, 201)
    _, fit = reference_fit(np.column_stack([t, tr.evaluate(t)[0]]), paper)  # an array
    assert fit.method == "interpolated" and fit.noise is None and fit.note is None
    _, fit2 = reference_fit(np.column_stack([t, tr.evaluate(t)[0]]), paper, smooth=1e-7)
    assert fit2.method == "smoothed" and "the given noise level" in fit2.note


def test_cli_smooth_option(paper, files):
    _, f = files
    r = runner.invoke(app, ["simulate", "--reference", str(f[6])])
    assert r.exit_code == 0, r.output
    assert "feasible" in r.stdout
    assert r.stderr.count("\n") == 1 and "fitted a smoothing spline" in r.stderr
    r = runner.invoke(app, ["simulate", "--reference", str(f[6]), "--smooth", "off"])
    assert r.exit_code == 1 and "INFEASIBLE" in r.stdout
    assert r.stderr.count("\n") == 1 and "mostly rounding noise" in r.stderr
    for bad in ("sometimes", "-1", "nan"):
        r = runner.invoke(app, ["simulate", "--reference", str(f[6]), "--smooth", bad])
        assert r.exit_code == 2 and "--smooth must be auto, off or" in r.stderr, r.output
    r = runner.invoke(app, ["simulate", "-T", "2", "--smooth", "off"])
    assert r.exit_code == 2 and "--smooth applies to --reference" in r.stderr


@pytest.mark.parametrize(
    "text,quantum",
    [("1.400000", 1e-6), ("-0.5", 0.1), ("12", 1.0), ("2.5e-03", 1e-4), ("+3E2", 100.0)],
)
def test_printed_quantum(text, quantum):
    assert printed_quantum(text) == pytest.approx(quantum, rel=1e-12)
