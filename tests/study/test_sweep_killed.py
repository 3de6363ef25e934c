"""A worker process killed mid-sweep (SIGKILL) loses no finished case and the table ends
complete: the scheduler hands its tasks to another worker (the nanny restarts the dead one).

Its own LocalCluster: the shared one of test_sweep_run must not lose a worker.
"""

from __future__ import annotations

import os
import signal

import pyarrow.parquet as pq
import pytest

from dualarm.study.sweep_cases import resolve_cases, run_case
from dualarm.study.sweep_run import sweep
from dualarm.study.sweep_spec import parse_sweep_spec

distributed = pytest.importorskip("distributed")


def test_a_killed_worker_loses_no_finished_case(tmp_path):
    spec = parse_sweep_spec(
        {
            "plan": {"trajectories": ["quintic"], "method": "exact"},
            "axes": [
                {"key": "object.mass", "linspace": [1.0, 4.0, 3]},
                {"key": "task.goal", "index": 0, "linspace": [1.1, 1.3, 4]},
            ],
            "run": {"chunk_size": 1},  # 12 tasks: some are in flight when the worker dies
        }
    )
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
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
