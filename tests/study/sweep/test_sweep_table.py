"""The sweep's store and table without a cluster: part files, what counts as finished, a chunk
lost for good becomes error rows (tried again on the next run)."""

from __future__ import annotations

import pyarrow.parquet as pq

from dualarm.study.sweep.cases import Row, resolve_cases
from dualarm.study.sweep.run import _Run, chunk_size
from dualarm.study.sweep.spec import parse_sweep_spec
from dualarm.study.sweep.table import SweepStore, arrow_table, columns, table_rows

SPEC = parse_sweep_spec(
    {
        "plan": {"trajectories": ["quintic"], "method": "exact"},
        "axes": [
            {"key": "object.mass", "values": [1.0, 2.0]},
            {"key": "controller.Ks", "values": [200.0, [100.0, 100.0, 100.0, 200.0, 200.0, 200.0]]},
        ],
    }
)


def ok_row(case, duration=1.5):
    return Row(case.keys[0], case.index, "quintic", "exact", "open", "ok", duration=duration)


class LostChunk:
    def result(self):
        raise RuntimeError("worker tcp://10.0.0.1:1234 died 3 times")


def test_a_final_status_wins_and_an_unreadable_part_counts_as_missing(tmp_path):
    cases = resolve_cases(SPEC)
    store = SweepStore(tmp_path)
    by_index = {c.index: c for c in cases}
    err = Row(cases[0].keys[0], 0, "quintic", "exact", "open", "error", "boom")
    store.write_part([err], by_index)
    store.write_part([ok_row(cases[0]), ok_row(cases[1])], by_index)
    (tmp_path / "parts" / "part-broken.parquet").write_bytes(b"not parquet")
    found = store.finished()
    assert set(found) == {cases[0].keys[0], cases[1].keys[0]}
    assert found[cases[0].keys[0]]["status"] == "ok"


def test_a_lost_chunk_becomes_error_rows_that_are_tried_again(tmp_path):
    cases = resolve_cases(SPEC)
    store = SweepStore(tmp_path)
    run = _Run(SPEC, cases, store, None)
    run._collect(LostChunk(), cases[:2])
    rows = run.rows()
    assert [r["status"] for r in rows] == ["error", "error"]
    assert rows[0]["reason"] == "RuntimeError: worker tcp://10.0.0.1:1234 died 3 times"
    again = _Run(SPEC, cases, SweepStore(tmp_path), None)
    assert again.reused == 0 and not again.finished(cases[0])  # error rows are not final


def test_the_table_types_and_a_vector_axis_as_text(tmp_path):
    cases = resolve_cases(SPEC)
    results = {c.keys[0]: ok_row(c, 1.0 + c.index).to_dict() for c in cases[:3]}
    rows = table_rows(SPEC, cases, results)
    table = arrow_table(SPEC, rows)
    assert table.column_names == columns(SPEC)
    assert table.column("object.mass").type == "double"
    assert table.column("controller.Ks").to_pylist() == [
        "200.0",
        "[100.0, 100.0, 100.0, 200.0, 200.0, 200.0]",
        "200.0",
    ]
    assert table.column("binding_arm").to_pylist() == [None] * 3  # nulls, not zeros
    files = SweepStore(tmp_path).write_results(SPEC, rows)
    assert pq.read_table(files[0]).to_pylist() == table.to_pylist()


def test_chunk_size_keeps_a_few_tasks_per_worker():
    assert chunk_size(400, 2) == 13  # 31 tasks
    assert chunk_size(40, 2) == 2
    assert chunk_size(5, 16) == 1
    assert chunk_size(100000, 2) == 64  # capped: an interruption loses little
    assert chunk_size(400, 2, fixed=7) == 7
