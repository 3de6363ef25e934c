"""Atomic writers: nothing partial is ever left, strict JSON, CSV shape, OutputError."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from dualarm.errors import OutputError
from dualarm.report.export import (
    atomic_path,
    ensure_dir,
    jsonable,
    rollout_columns,
    rollout_csv,
    save_figure_atomic,
    write_csv_atomic,
    write_json_atomic,
    write_text_atomic,
)


def _strict_loads(text: str):
    def bad(token):
        raise ValueError(f"non-strict JSON token {token}")

    return json.loads(text, parse_constant=bad)


@pytest.mark.parametrize("exc", [RuntimeError("boom"), KeyboardInterrupt()])
def test_atomic_path_leaves_nothing_on_error(tmp_path, exc):
    target = tmp_path / "out.txt"
    with pytest.raises(type(exc)), atomic_path(target) as tmp:
        tmp.write_text("partial")
        assert tmp.parent == tmp_path and tmp != target
        raise exc
    assert list(tmp_path.iterdir()) == []


def test_atomic_path_keeps_old_file_on_error(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("new, partial")
        raise RuntimeError
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_atomic_path_success_replaces_and_cleans(tmp_path):
    target = tmp_path / "sub" / "out.txt"  # missing parent is created
    write_text_atomic(target, "one")
    write_text_atomic(target, "two")
    assert target.read_text() == "two"
    assert [p.name for p in target.parent.iterdir()] == ["out.txt"]
    # ordinary permissions (umask), not the 0600 of mkstemp
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask


def test_atomic_path_suffix(tmp_path):
    with atomic_path(tmp_path / "a.gif", suffix=".gif") as tmp:
        assert tmp.name.endswith(".gif")
        tmp.write_bytes(b"x")
    assert (tmp_path / "a.gif").read_bytes() == b"x"


def test_json_numpy_round_trip_and_nan(tmp_path):
    obj = {
        "array": np.arange(6, dtype=float).reshape(2, 3),
        "f32": np.float32(1.5),
        "i64": np.int64(7),
        "flag": np.bool_(True),
        "nan": float("nan"),
        "inf": np.inf,
        "vec": np.array([1.0, np.nan, -np.inf]),
        "tuple": (1, 2.5),
        "nested": [{"x": np.float64(0.25)}],
        "none": None,
    }
    path = write_json_atomic(tmp_path / "r.json", obj)
    text = path.read_text()
    back = _strict_loads(text)
    assert back["array"] == [[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]]
    assert back["f32"] == 1.5 and back["i64"] == 7 and back["flag"] is True
    assert back["nan"] is None and back["inf"] is None
    assert back["vec"] == [1.0, None, None]
    assert back["tuple"] == [1, 2.5] and back["nested"] == [{"x": 0.25}] and back["none"] is None
    assert "\n  " in text  # indent 2


def test_json_rejects_unknown_type_without_file(tmp_path):
    with pytest.raises(TypeError):
        write_json_atomic(tmp_path / "r.json", {"x": object()})
    assert list(tmp_path.iterdir()) == []
    assert jsonable(np.array([np.nan])) == [None]


def test_parent_is_a_file_raises_output_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    target = blocker / "out.json"
    with pytest.raises(OutputError) as err:
        write_json_atomic(target, {"a": 1})
    msg = str(err.value)
    assert str(target) in msg and "not a directory" in msg and "\n" not in msg
    with pytest.raises(OutputError, match="not a directory"):
        ensure_dir(blocker)
    with pytest.raises(OutputError):
        ensure_dir(blocker / "deeper" / "dir")
    assert blocker.read_text() == "x"


def test_target_is_a_directory_raises_output_error(tmp_path):
    (tmp_path / "d").mkdir()
    with pytest.raises(OutputError, match="directory"):
        write_text_atomic(tmp_path / "d", "x")


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores directory permissions")
def test_read_only_directory_raises_output_error(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(OutputError, match="ro"):
            write_text_atomic(ro / "x.txt", "x")
    finally:
        ro.chmod(0o700)


def test_ensure_dir_creates(tmp_path):
    d = ensure_dir(tmp_path / "a" / "b")
    assert d.is_dir()
    assert ensure_dir(d) == d


def test_csv_header_and_rows(tmp_path):
    rows = np.arange(12, dtype=float).reshape(4, 3)
    rows[1, 2] = np.nan
    path = write_csv_atomic(tmp_path / "t.csv", ["a", "b", "c"], rows)
    lines = path.read_text().splitlines()
    assert lines[0] == "a,b,c" and len(lines) == 5
    back = np.genfromtxt(path, delimiter=",", skip_header=1)
    np.testing.assert_array_equal(back, rows)
    with pytest.raises(ValueError):
        write_csv_atomic(tmp_path / "bad.csv", ["a", "b"], rows)
    assert not (tmp_path / "bad.csv").exists()


def test_rollout_csv(tmp_path, short_rollout):
    ro = short_rollout
    path = rollout_csv(ro, tmp_path / "ro.csv")
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    assert header == rollout_columns()
    assert len(set(header)) == len(header) == 42
    # the exported plan's naming (q_i_j), one naming for --csv and --export (issue 19, item 3)
    for name in ("t", "theta_ref", "q_1_1", "q_2_3", "dq_2_1", "tau_1_3", "tau_applied_2_3"):
        assert name in header
    assert "fx_1" in header and "m_2" in header
    assert header[-5:] == ["f_1", "lambda_1", "f_2", "lambda_2", "V"]
    assert len(lines) == 1 + len(ro.t)
    data = np.genfromtxt(path, delimiter=",", skip_header=1)
    np.testing.assert_allclose(data[:, 0], ro.t, rtol=1e-9)
    np.testing.assert_allclose(data[:, header.index("q_2_1")], ro.q[:, 3], rtol=1e-8)
    np.testing.assert_allclose(data[:, header.index("lambda_2")], ro.contact[:, 1, 1], rtol=1e-8)


def _figure() -> Figure:
    fig = Figure(figsize=(2, 1.5))
    FigureCanvasAgg(fig)
    fig.add_subplot().plot([0, 1], [0, 1])
    return fig


def test_save_figure_atomic_formats(tmp_path):
    fig = _figure()
    png = save_figure_atomic(fig, tmp_path / "f.png", dpi=50)
    svg = save_figure_atomic(fig, tmp_path / "f.svg")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in svg.read_bytes()[:2000]
    with pytest.raises(OutputError, match="format"):
        save_figure_atomic(fig, tmp_path / "f.xyz")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.png", "f.svg"]


def test_save_figure_failure_leaves_nothing(tmp_path, monkeypatch):
    fig = _figure()

    def broken(*args, **kwargs):
        with open(args[0], "wb") as fh:
            fh.write(b"half a png")
        raise RuntimeError("renderer died")

    monkeypatch.setattr(fig, "savefig", broken)
    with pytest.raises(RuntimeError):
        save_figure_atomic(fig, tmp_path / "f.png")
    assert list(tmp_path.iterdir()) == []
