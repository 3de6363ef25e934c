"""The results of a sweep: one tidy row per case and trajectory (README "Sweeps"), on disk.

Layout of the output folder ``DIR``:

- ``DIR/parts/part-<hash>.parquet``: the rows of one finished chunk of cases, each written
  atomically once the chunk is back; the store of record. A rerun with the same ``DIR`` reads
  them and skips every row whose resume key (:func:`dualarm.study.sweep.cases.row_key`) is
  there with a final status (``ok``, ``infeasible``, ``invalid``; ``error`` rows are tried
  again). Deleting a part file makes a rerun compute its cases again.
- ``DIR/results.parquet`` and ``DIR/results.csv``: every finished row of the current spec in
  case order, rewritten atomically as chunks finish (at most every
  :data:`CONSOLIDATE_EVERY_S`) and at the end.

Columns: ``case``, one per axis (``object.mass``, ``task.goal[0]``), then ``trajectory``,
``duration`` [s], ``feasible``, ``status``, ``reason``, ``binding_kind``, ``binding_arm``,
``binding_joint`` (1-based), ``evaluations``, ``wall_time`` [s] (the contract), then the extras
``method``, ``loop``, ``binding_time`` [s], ``binding_value`` and ``binding_limit`` (rad, rad/s
or N m), ``margin_joint_angle`` [rad], ``margin_joint_velocity`` and ``margin_torque``
(normalised), and ``key``. Missing values are nulls (empty in the CSV). An axis whose values are
whole vectors has a text column (the vector as JSON).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from dualarm.report.export import atomic_path, ensure_dir
from dualarm.study.sweep.cases import Case, Row
from dualarm.study.sweep.spec import SweepSpec

CONSOLIDATE_EVERY_S = 2.0
FINAL_STATUSES = ("ok", "infeasible", "invalid")

CONTRACT_COLUMNS = (
    "trajectory",
    "duration",
    "feasible",
    "status",
    "reason",
    "binding_kind",
    "binding_arm",
    "binding_joint",
    "evaluations",
    "wall_time",
)
EXTRA_COLUMNS = (
    "method",
    "loop",
    "binding_time",
    "binding_value",
    "binding_limit",
    "margin_joint_angle",
    "margin_joint_velocity",
    "margin_torque",
    "key",
)
_TYPES: dict[str, pa.DataType] = {
    "case": pa.int64(),
    "trajectory": pa.string(),
    "duration": pa.float64(),
    "feasible": pa.bool_(),
    "status": pa.string(),
    "reason": pa.string(),
    "binding_kind": pa.string(),
    "binding_arm": pa.int64(),
    "binding_joint": pa.int64(),
    "evaluations": pa.int64(),
    "wall_time": pa.float64(),
    "method": pa.string(),
    "loop": pa.string(),
    "binding_time": pa.float64(),
    "binding_value": pa.float64(),
    "binding_limit": pa.float64(),
    "margin_joint_angle": pa.float64(),
    "margin_joint_velocity": pa.float64(),
    "margin_torque": pa.float64(),
    "key": pa.string(),
    "params": pa.string(),
}
_PART_COLUMNS = ("key", "case", "params", *CONTRACT_COLUMNS, *EXTRA_COLUMNS[:-1])


def columns(spec: SweepSpec) -> list[str]:
    """The results table's columns, in order."""
    return ["case", *spec.columns, *CONTRACT_COLUMNS, *EXTRA_COLUMNS]


class SweepStore:
    """The part files of one output folder: what is finished, and adding a finished chunk."""

    def __init__(self, out: str | Path) -> None:
        self.out = ensure_dir(out)
        self.parts = ensure_dir(self.out / "parts")

    def finished(self) -> dict[str, dict[str, Any]]:
        """Rows on disk by resume key (a final status wins over ``error``; an unreadable part
        file counts as missing, so its cases are computed again)."""
        found: dict[str, dict[str, Any]] = {}
        for path in sorted(self.parts.glob("part-*.parquet")):
            try:
                rows = pq.read_table(path).to_pylist()
            except (OSError, pa.ArrowException):
                continue
            for r in rows:
                old = found.get(r["key"])
                if old is None or old["status"] not in FINAL_STATUSES:
                    found[r["key"]] = r
        return found

    def write_part(self, rows: Sequence[Row], cases: Mapping[int, Case]) -> Path:
        """Write the rows of one finished chunk as a new part file (atomically)."""
        keys = "".join(r.key for r in rows)
        name = f"part-{hashlib.sha256(keys.encode()).hexdigest()[:16]}.parquet"
        records = []
        for r in rows:
            d = r.to_dict()
            d["params"] = json.dumps(dict(cases[r.case].params), default=str)
            records.append({c: d[c] for c in _PART_COLUMNS})
        schema = pa.schema([(c, _TYPES[c]) for c in _PART_COLUMNS])
        table = pa.Table.from_pylist(records, schema=schema)
        path = self.parts / name
        with atomic_path(path, suffix=".parquet") as tmp:
            pq.write_table(table, tmp)
        return path

    def write_results(self, spec: SweepSpec, rows: Sequence[Mapping[str, Any]]) -> list[Path]:
        """Rewrite ``results.parquet`` and ``results.csv`` (atomically) from the table rows."""
        table = arrow_table(spec, rows)
        pq_path, csv_path = self.out / "results.parquet", self.out / "results.csv"
        with atomic_path(pq_path, suffix=".parquet") as tmp:
            pq.write_table(table, tmp)
        with atomic_path(csv_path, suffix=".csv") as tmp:
            pacsv.write_csv(table, tmp, pacsv.WriteOptions(quoting_style="needed"))
        return [pq_path, csv_path]


def table_rows(
    spec: SweepSpec, cases: Iterable[Case], results: Mapping[str, Mapping[str, Any]]
) -> list[dict[str, Any]]:
    """The table's rows for the cases whose results are known, in case and kind order: the
    case number and axis values from the spec, the answer from ``results`` (by key)."""
    out = []
    for case in cases:
        for key in case.keys:
            r = results.get(key)
            if r is None:
                continue
            row: dict[str, Any] = {"case": case.index}
            row.update({c: _cell(v) for c, v in case.params})
            row.update({c: r.get(c) for c in (*CONTRACT_COLUMNS, *EXTRA_COLUMNS)})
            row["key"] = key
            out.append(row)
    return out


def arrow_table(spec: SweepSpec, rows: Sequence[Mapping[str, Any]]) -> pa.Table:
    """The rows as a typed Arrow table with the columns of :func:`columns`."""
    types = {c: _TYPES.get(c) or _axis_type(spec, c) for c in columns(spec)}
    text = [c for c in spec.columns if types[c] == pa.string()]
    records = []
    for r in rows:
        d = dict(r)
        for c in text:
            if d.get(c) is not None and not isinstance(d[c], str):
                d[c] = json.dumps(d[c])
        records.append(d)
    return pa.Table.from_pylist(records, schema=pa.schema(list(types.items())))


def read_results(out: str | Path) -> list[dict[str, Any]]:
    """The rows of ``DIR/results.parquet`` (empty when there is none yet)."""
    path = Path(out) / "results.parquet"
    with contextlib.suppress(FileNotFoundError):
        return pq.read_table(path).to_pylist()
    return []


def _axis_type(spec: SweepSpec, column: str) -> pa.DataType:
    axis = next(a for a in spec.axes if a.column == column)
    if axis.kind in ("float", "vec") and all(not isinstance(v, list) for v in axis.values):
        return pa.float64()
    if axis.kind in ("float", "vec"):
        return pa.string()
    return {"int": pa.int64(), "bool": pa.bool_(), "str": pa.string(), "dist": pa.string()}[
        axis.kind
    ]


def _cell(value: Any) -> Any:
    """An axis value as a table cell: a whole vector or a distribution becomes its JSON text."""
    return json.dumps(value) if isinstance(value, list | dict) else value
