"""Sweeps on Dask: the table equals direct optimize calls case by case, is written as Parquet
and CSV, and a rerun with the same output folder resumes (an interrupted sweep ends with the
same table as an uninterrupted one, and finished cases are not computed again); a worker
process killed mid-sweep (SIGKILL) loses no finished case and the table ends complete (the
scheduler hands its tasks to another worker, the nanny restarts the dead one).

One LocalCluster (2 workers, one thread each) serves the whole module: starting one costs
seconds.
"""

from __future__ import annotations

import dataclasses
import json
import os
import signal

import pyarrow.csv as pacsv
import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from dualarm.cli import app
from dualarm.errors import DualArmError
from dualarm.plan import optimize
from dualarm.report.page_check import check_numbers, page_cells
from dualarm.study.sweep.cases import resolve_cases, run_case
from dualarm.study.sweep.run import sweep
from dualarm.study.sweep.spec import parse_sweep_spec
from dualarm.study.sweep.table import columns

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        distributed.Client(cluster) as c,
    ):
        yield c


def exact_spec(masses, goals_x, chunk=1, figures=True):
    return parse_sweep_spec(
        {
            "scenario": "paper",
            "plan": {"trajectories": ["cubic", "quintic"], "method": "exact"},
            "axes": [
                {"key": "object.mass", "values": masses},
                {"key": "task.goal", "index": 0, "values": goals_x},
            ],
            "run": {"chunk_size": chunk},
            "output": {"figures": figures},
        }
    )


def results_only(rows):
    """Rows without the wall times (the only column that differs between runs)."""
    return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]


@pytest.mark.slow
def test_sweep_equals_direct_optimize_case_by_case(client, paper, tmp_path):
    s = exact_spec([1.0, 2.5, -1.0], [1.3, 3.3])
    res = sweep(s, client, out=tmp_path)
    assert res.cases == 6 and len(res.rows) == 12 and res.reused == 0
    assert [r["case"] for r in res.rows] == [0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5]
    for r in res.rows:
        m, x = r["object.mass"], r["task.goal[0]"]
        try:
            sc = paper.replace(
                object=dataclasses.replace(paper.object, mass=m),
                task=dataclasses.replace(paper.task, goal=(x, *paper.task.goal[1:])),
            )
            want = optimize(sc, r["trajectory"], "exact")
        except DualArmError as exc:  # a negative mass, an unreachable goal: bad input
            assert exc.exit_code == 2 and r["status"] == "invalid" and r["duration"] is None
            assert r["reason"] == " ".join(str(exc).split())
            continue
        assert r["status"] == "ok" and r["reason"] == ""
        # feasible as optimize says (the exact optimum's own margin can be -5e-12: round-off)
        assert r["feasible"] == want.feasible
        assert r["duration"] == want.duration and r["evaluations"] == want.evaluations
        b = want.binding
        assert (r["binding_kind"], r["binding_arm"], r["binding_joint"]) == (b.kind, b.arm, b.joint)
        assert r["margin_torque"] == want.margins["torque"]
    assert res.counts == {"ok": 4, "invalid": 8}
    assert res.computed == 4  # invalid cases are never planned
    # the files hold the same table, the contract's columns first
    table = pq.read_table(tmp_path / "results.parquet")
    assert table.column_names == columns(s)
    assert table.column_names[:13] == [
        "case", "object.mass", "task.goal[0]", "trajectory", "duration", "feasible", "status",
        "reason", "binding_kind", "binding_arm", "binding_joint", "evaluations", "wall_time",
    ]  # fmt: skip
    assert table.to_pylist() == list(res.rows)
    csv = pacsv.read_csv(tmp_path / "results.csv").to_pylist()
    assert [r["duration"] for r in csv] == [r["duration"] for r in res.rows]
    assert [r["status"] for r in csv] == [r["status"] for r in res.rows]
    assert (tmp_path / "figures" / "sweep_map.png").is_file()
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["rows"] == json.loads(json.dumps(list(res.rows)))
    assert check_numbers(page_cells(tmp_path / "index.html"), summary) >= len(res.rows)


@pytest.mark.medium
def test_a_closed_loop_bisection_sweep_equals_optimize(client, paper):
    s = parse_sweep_spec(
        {
            "plan": {"trajectories": ["quintic"], "method": "bisect", "tol": 1e-4},
            "axes": [{"key": "plant.object_mass_scale", "values": [1.0, 1.2]}],
        }
    )
    res = sweep(s, client)
    for r in res.rows:
        p = dataclasses.replace(paper.plant, object_mass_scale=r["plant.object_mass_scale"])
        want = optimize(paper.replace(plant=p), "quintic", "bisect", tol=1e-4)
        assert r["duration"] == want.duration and r["evaluations"] == want.evaluations
    assert res.rows[1]["duration"] > res.rows[0]["duration"]  # the heavier plant is slower


class StopSweepError(Exception):
    pass


@pytest.mark.medium
def test_an_interrupted_sweep_resumes_to_the_same_table(client, tmp_path):
    s = exact_spec([1.0, 2.5, 4.0], [1.1, 1.2, 1.3], chunk=1, figures=False)  # 9 chunks
    full = sweep(s, client, out=tmp_path / "full")
    assert full.counts == {"ok": 18}

    def stop_after_three(done, total):
        if done >= 3:
            raise StopSweepError

    out = tmp_path / "cut"
    with pytest.raises(StopSweepError):
        sweep(s, client, out=out, on_progress=stop_after_three)
    parts = {p.name: p.stat().st_mtime_ns for p in (out / "parts").iterdir()}
    partial = pq.read_table(out / "results.parquet").to_pylist()
    assert len(parts) == 3 and len(partial) == 6  # what finished is on disk, nothing more

    again = sweep(s, client, out=out)
    assert again.reused == 6 and again.computed == 12  # the finished cases were not recomputed
    for name, mtime in parts.items():
        assert (out / "parts" / name).stat().st_mtime_ns == mtime
    assert results_only(again.rows) == results_only(full.rows)
    on_disk = pq.read_table(out / "results.parquet").to_pylist()
    assert results_only(on_disk) == results_only(full.rows)

    # a lost part file: only its cases are computed again
    victim = sorted((out / "parts").iterdir())[0]
    lost = len(pq.read_table(victim))
    victim.unlink()
    third = sweep(s, client, out=out)
    assert third.computed == lost and third.reused == 18 - lost
    assert results_only(third.rows) == results_only(full.rows)

    # nothing left to do: no work at all
    done = sweep(s, client, out=out)
    assert done.computed == 0 and done.reused == 18 and done.workers == 0


@pytest.mark.slow
def test_the_command_line_runs_a_sweep_on_its_own_cluster(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(
        'scenario = "paper"\n[plan]\ntrajectories = ["quintic"]\nmethod = "exact"\n'
        '[[axes]]\nkey = "object.mass"\nvalues = [1.0, 2.5, -3.0]\n'
    )
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["sweep", str(spec), "--out", str(out), "--workers", "1"])
    assert r.exit_code == 0, r.output
    assert "3 rows (1 invalid, 2 ok) for 3 cases: 2 computed, 0 reused" in r.stdout
    assert {p.name for p in out.iterdir()} >= {"results.parquet", "results.csv", "parts"}
    assert (out / "figures" / "sweep_lines.png").is_file()
    r = CliRunner().invoke(app, ["sweep", str(spec), "--out", str(out)])
    assert r.exit_code == 0 and "0 computed, 3 reused" in r.stdout, r.output


@pytest.mark.medium
def test_workers_and_scheduler_are_checked(tmp_path, monkeypatch):
    from dualarm.study.sweep import run as sweep_run

    spec = tmp_path / "spec.toml"
    spec.write_text('[[axes]]\nkey = "object.mass"\nvalues = [1.0]\n')
    args = ["sweep", str(spec), "--out", str(tmp_path / "o")]
    r = CliRunner().invoke(app, [*args, "--workers", "0"])
    assert r.exit_code == 2 and "--workers" in r.stderr
    r = CliRunner().invoke(app, [*args, "--workers", "2", "--scheduler", "tcp://x:1"])
    assert r.exit_code == 2 and "--workers" in r.stderr
    monkeypatch.setattr(sweep_run, "CONNECT_TIMEOUT_S", 1.0)
    r = CliRunner().invoke(app, [*args, "--scheduler", "tcp://127.0.0.1:9"])
    assert r.exit_code == 2 and "cannot connect to the scheduler" in r.stderr, r.output


@pytest.mark.medium
def test_a_running_scheduler_by_its_address(client, tmp_path):
    s = exact_spec([2.5], [1.3], figures=False)
    res = sweep(s, scheduler=client.scheduler.address, out=tmp_path)
    assert res.counts == {"ok": 2} and res.workers == 2  # the module's cluster did the work
    assert client.status == "running"  # and is left running


@pytest.mark.medium
def test_a_killed_worker_loses_no_finished_case(client, tmp_path):
    """Last in the module: the nanny restarts the killed worker, but later tests need not
    wait for it."""
    spec = parse_sweep_spec(
        {
            "plan": {"trajectories": ["quintic"], "method": "exact"},
            "axes": [
                {"key": "object.mass", "linspace": [1.0, 4.0, 3]},
                {"key": "task.goal", "index": 0, "linspace": [1.1, 1.3, 4]},
            ],
            "run": {"chunk_size": 1},  # 12 tasks: some are in flight when the worker dies
            "output": {"figures": False},
        }
    )
    pids = client.run(os.getpid)
    killed: dict[str, object] = {}

    def kill_one(done: int, total: int) -> None:
        if done >= 2 and not killed:
            killed["parts"] = sorted(p.name for p in (tmp_path / "parts").iterdir())
            killed["pid"] = max(pids.values())
            os.kill(killed["pid"], signal.SIGKILL)

    res = sweep(spec, client, out=tmp_path, on_progress=kill_one)
    assert killed, "the sweep ended before a worker could be killed"
    assert killed["pid"] not in client.run(os.getpid).values()  # it really died
    assert len(res.rows) == 12 and res.counts == {"ok": 12}
    assert res.computed == 12  # every row computed once: no duplicate, none lost
    parts_after = {p.name for p in (tmp_path / "parts").iterdir()}
    assert set(killed["parts"]) <= parts_after and len(parts_after) == 12
    reference = [r for c in resolve_cases(spec) for r in run_case(c, spec.plan)]  # no kill
    assert [r["duration"] for r in res.rows] == [r.duration for r in reference]
    assert pq.read_table(tmp_path / "results.parquet").num_rows == 12
