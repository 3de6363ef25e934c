"""The benchmark script runs (``--quick``) and writes its report; nothing about time is asserted."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "benchmarks" / "run.py"


def _load_timing():
    """benchmarks/timing.py (no imports of its siblings), under a name that cannot clash."""
    spec = importlib.util.spec_from_file_location(
        "_bench_timing", ROOT / "benchmarks" / "timing.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_paired_ratio_is_the_median_of_round_ratios():
    timing = _load_timing()
    num = {"samples_s": [2.0, 9.0, 3.0]}
    den = {"samples_s": [1.0, 3.0, 1.0]}
    assert timing.paired_ratio(num, den) == 3.0  # ratios 2, 3, 3; not median(num) / median(den)


def test_measure_interleaved_runs_round_robin_after_warmup():
    timing = _load_timing()
    calls: list[str] = []
    stats = timing.measure_interleaved(
        [(None, lambda: calls.append("a")), (None, lambda: calls.append("b"))], 3, warmup=1
    )
    assert calls == ["a", "b"] * 4
    assert [m["n"] for m in stats] == [3, 3]
    assert all(len(m["samples_s"]) == 3 and m["min_s"] <= m["median_s"] for m in stats)


@pytest.fixture(scope="module")
def quick_report(
    tmp_path_factory: pytest.TempPathFactory,
) -> tuple[Path, subprocess.CompletedProcess]:
    out = tmp_path_factory.mktemp("bench")
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick", "--out", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    return out, proc


@pytest.mark.slow
def test_quick_run_exits_cleanly(quick_report):
    _, proc = quick_report
    assert proc.returncode == 0, proc.stderr[-4000:]


@pytest.mark.slow
def test_writes_json_with_every_section(quick_report):
    out, _ = quick_report
    data = json.loads((out / "latest.json").read_text(encoding="utf-8"))
    for key in (
        "machine",
        "config",
        "rollout",
        "batch",
        "public",
        "optimize",
        "bound",
        "kinds",
        "robust",
        "memory",
        "targets",
    ):
        assert key in data, key
    assert data["config"]["quick"] is True
    assert data["errors"] == {}
    m = data["machine"]
    for key in ("cpu_count", "numpy", "numba", "scipy", "python", "date"):
        assert m[key], key
    ro = data["rollout"]
    assert {k["label"] for k in ro["kernel"]} >= {
        "ClosedLoop.run record=False",
        "ClosedLoop.run record=True",
    }
    assert any(k["threads"] == 1 for k in ro["kernel"])
    ref = ro["reference"]
    assert isinstance(ref["available"], bool)
    if ref["available"]:
        assert [r["rtol"] for r in ref["runs"]] == [1e-8]  # quick skips 1e-10
    ba = data["batch"]
    assert {r["batch"] for r in ba["rows"]} == {1, 4}
    assert {r["horizon_s"] for r in ba["rows"]} == {0.5}
    assert 1 in ba["threads"]
    assert ba["speedup"] and ba["spread"]
    rows = data["optimize"]["rows"]
    assert {(r["scenario"], r["kind"], r["method"]) for r in rows} == {
        (s, k, m)
        for s in ("paper", "realistic")
        for k in ("cubic", "quintic")
        for m in ("ga", "bisect", "exact")
    }
    for r in rows:
        if "wall_s" in r:
            assert r["evaluations"] >= 1
            assert r["duration_s"] > 0
        if r["method"] == "ga":
            assert r["ga"] == "6x2"
    assert isinstance(data["bound"]["available"], bool)
    assert data["memory"]["peak_rss_mib"] > 0
    assert set(data["memory"]["phases"]) == {
        "rollout",
        "batch",
        "kernel",
        "public",
        "optimize",
        "bound",
        "kinds",
        "robust",
    }
    ke = data["kernel"]
    assert {(r["batch"], r["threads"]) for r in ke["rows"]} >= {(1, 1), (8, 1)}
    assert ke["calibration"]["gflops"] > 0
    kinds = {(r["scenario"], r["kind"]) for r in data["kinds"]["rows"]}
    assert kinds == {(s, k) for s in ("paper", "realistic") for k in ("topp", "spline", "free")}
    for r in data["kinds"]["rows"]:
        if r["kind"] in ("topp", "spline"):
            assert r["feasible"] and r["ratio_to_bound"] >= 1.0 - 1e-3, r
    rb = data["robust"]
    for r in (rb, rb["fastest"]):
        assert r["samples"] == 5 and r["validation"]["samples"] == 10
        assert r["duration_s"] > 0 and r["nominal_duration_s"] > 0
    assert rb["kind"] == "quintic" and rb["fastest"]["kind"] == "topp"


@pytest.mark.slow
def test_writes_markdown_tables(quick_report):
    out, _ = quick_report
    md = (out / "latest.md").read_text(encoding="utf-8")
    lines = md.splitlines()
    assert lines[0].startswith("# ")
    assert any(line.startswith("|---") for line in lines)
    header = next(i for i, line in enumerate(lines) if line.startswith("| batch |"))
    assert lines[header + 1].startswith("|---")
    assert lines[header + 2].startswith("| 1 |")
    for title in (
        "Single rollout",
        "Batch throughput",
        "optimize()",
        "Fastest kinds",
        "Robust minimum time",
        "Memory",
        "Targets",
    ):
        assert title in md, title


@pytest.mark.slow
def test_no_temporary_files_left(quick_report):
    out, _ = quick_report
    assert sorted(p.name for p in out.iterdir()) == ["latest.json", "latest.md"]
