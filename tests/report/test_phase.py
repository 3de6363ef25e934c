"""The fastest kinds' figures (dualarm.report.phase): files are written, bad data refused."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.image import imread

from dualarm.report.phase import phase_plane_figure, torque_limits_figure


def test_phase_plane_figure(tmp_path):
    s = np.linspace(0, 1, 101)
    curves = {
        "quintic": (s, np.sin(np.pi * s)),
        "bound (toppra)": (s, 1.5 * np.sin(np.pi * s) ** 0.5),
    }
    p = phase_plane_figure(curves, tmp_path / "phase.png", title="test")
    img = imread(p)
    assert img.shape[0] > 300 and img.shape[1] > 500
    with pytest.raises(ValueError):
        phase_plane_figure({}, tmp_path / "x.png")
    with pytest.raises(ValueError, match="one shape"):
        phase_plane_figure({"bad": (s, s[:-1])}, tmp_path / "x.png")


@pytest.mark.medium
def test_torque_limits_figure(tmp_path, short_rollout):
    b = {"kind": "torque", "arm": 2, "joint": 1, "time": 0.2, "value": 31.0, "limit": 30.0}
    p = torque_limits_figure(short_rollout, tmp_path / "tau.png", binding=b)
    assert imread(p).shape[0] > 500
    p = torque_limits_figure(short_rollout, tmp_path / "tau2.png")  # no binding, default title
    assert (tmp_path / "tau2.png").stat().st_size > 1000
