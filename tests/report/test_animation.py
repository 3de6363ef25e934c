"""GIF animation and still pictures of the robot."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image, ImageSequence

from dualarm.errors import OutputError
from dualarm.report import scene
from dualarm.report.animation import (
    animate,
    box_corners,
    draw_frame,
    frame_indices,
    snapshot_figure,
)


def test_frame_indices():
    t = np.arange(401) * 0.001
    idx = frame_indices(t, fps=25)
    assert len(idx) == 11 and idx[0] == 0 and idx[-1] == 400
    np.testing.assert_array_equal(idx, np.arange(0, 401, 40))
    assert len(frame_indices(t, fps=25, speed=2.0)) == 6
    # the end is always shown even when the step does not land on it
    idx = frame_indices(np.arange(411) * 0.001, fps=25)
    assert len(idx) == 12 and idx[-1] == 410
    with pytest.raises(ValueError):
        frame_indices(t, fps=0)


def test_box_corners():
    c = box_corners((0.3, 0.2), np.array([1.0, 2.0, np.pi / 2]))
    np.testing.assert_allclose(c.mean(axis=0), [1.0, 2.0])
    # turned by 90°: the width now lies along y
    np.testing.assert_allclose(np.ptp(c, axis=0), [0.2, 0.3], atol=1e-12)
    assert box_corners((0.3, 0.2), np.zeros((5, 3))).shape == (5, 4, 2)
    assert box_corners is scene.box_corners  # drawn in report.scene, importable from here


@pytest.mark.medium
def test_animate_gif(tmp_path, paper_system, short_rollout):
    path = tmp_path / "anim.gif"
    out = animate(paper_system, short_rollout, path, fps=25, dpi=40)
    assert out == str(path)
    with Image.open(path) as im:
        assert im.format == "GIF"
        n = sum(1 for _ in ImageSequence.Iterator(im))
        assert im.size[0] >= 150
    assert n == len(frame_indices(short_rollout.t, 25)) == 11
    assert [p.name for p in tmp_path.iterdir()] == ["anim.gif"]


def test_animate_unwritable(tmp_path, paper_system, short_rollout):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(OutputError, match="not a directory"):
        animate(paper_system, short_rollout, blocker / "a.gif", fps=5, dpi=30)
    assert [p.name for p in tmp_path.iterdir()] == ["file"]


def test_snapshot_and_draw_frame(tmp_path, paper_system, short_rollout):
    p = snapshot_figure(paper_system, short_rollout, tmp_path / "snap.png", n=4, dpi=50)
    with Image.open(p) as im:
        assert im.format == "PNG" and im.size[0] >= 250
    fig = Figure()
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ro = short_rollout
    artists = draw_frame(ax, paper_system, ro.q[0], ro.z[0], z_ref=ro.z_ref[-1])
    assert len(artists) >= 6
    # the end-effectors touch the box faces at the grasp points
    link = artists[0]
    tip = np.array(link.get_data())[:, -1]
    box = artists[4].get_xy()[:4]
    np.testing.assert_allclose(tip, box[[0, 3]].mean(axis=0), atol=1e-6)
