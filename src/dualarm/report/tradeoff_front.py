"""A trade-off front as files: ``front.csv``, ``front.parquet`` and ``front.png`` (DESIGN §14).

Data in (the rows of :meth:`dualarm.plan.tradeoff.Front.rows`, plain dicts), files out; the
figure plots the objective against the duration T_f: the best feasible motion per duration
(hollow where a point is dominated by another), the naive alternative (the time-optimal motion
stretched), T* marked, and optionally a second front (the multi-objective search). Units: s and
the objective's own (J, s, rad² s⁻⁵).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from dualarm.report.export import atomic_path, ensure_dir
from dualarm.report.style import PathLike, save_figure

COLUMNS = (
    "duration", "objective", "value", "energy", "losses", "jerk", "feasible",
    "saving_vs_stretched", "method",
)  # fmt: skip
"""The columns of DESIGN §14, first and in this order; the rows' other keys follow."""
UNITS = {"energy": "J", "losses": "s", "jerk": "rad² s⁻⁵"}


def _table(rows: Sequence[Mapping[str, Any]]) -> Any:
    import pyarrow as pa

    keys = list(COLUMNS) + [k for k in (rows[0] if rows else {}) if k not in COLUMNS]
    return pa.Table.from_pylist([{k: r.get(k) for k in keys} for r in rows])


def write_front_table(rows: Sequence[Mapping[str, Any]], out: PathLike) -> list[Path]:
    """Write ``out/front.csv`` and ``out/front.parquet`` (atomically), one row per duration."""
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    folder = ensure_dir(out)
    folder.mkdir(parents=True, exist_ok=True)
    table = _table(rows)
    pq_path, csv_path = folder / "front.parquet", folder / "front.csv"
    with atomic_path(pq_path, suffix=".parquet") as tmp:
        pq.write_table(table, tmp)
    with atomic_path(csv_path, suffix=".csv") as tmp:
        pacsv.write_csv(table, tmp, pacsv.WriteOptions(quoting_style="needed"))
    return [csv_path, pq_path]


def front_figure(
    rows: Sequence[Mapping[str, Any]],
    path: PathLike,
    *,
    t_star: float,
    title: str = "",
    other: Sequence[tuple[float, float]] | None = None,
    other_label: str = "multi-objective search",
    dpi: int = 120,
) -> str:
    """The front: objective value against T_f [s], T* marked (module docstring)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.grid(True, alpha=0.3)
    obj = str(rows[0]["objective"]) if rows else "objective"
    T = np.array([float(r["duration"]) for r in rows])
    J = np.array([float(r["value"]) for r in rows])
    naive = np.array([float(r.get("stretched_value", np.nan)) for r in rows])
    ok = np.array([bool(r["feasible"]) for r in rows])
    dom = np.array([bool(r.get("dominated", False)) for r in rows])
    ax.plot(T, naive, "--", color="0.5", marker=".", label="time-optimal, stretched to T_f")
    ax.plot(T[ok], J[ok], "-", color="tab:blue", lw=1.2)
    good, bad = ok & ~dom, ok & dom
    ax.plot(T[good], J[good], "o", color="tab:blue", label="best feasible (closed loop)")
    if np.any(bad):
        ax.plot(T[bad], J[bad], "o", mfc="none", color="tab:blue", label="dominated")
    if other is not None and len(other):
        F = np.asarray(other, dtype=float)
        F = F[np.argsort(F[:, 0])]
        ax.plot(F[:, 0], F[:, 1], "s", ms=4, color="tab:orange", label=other_label)
    ax.axvline(t_star, color="tab:red", lw=1.0, ls=":")
    ax.annotate(
        f"T* = {t_star:.4g} s", (t_star, 1.0), xycoords=("data", "axes fraction"),
        xytext=(4, -14), textcoords="offset points", color="tab:red",
    )  # fmt: skip
    ax.set_xlabel("duration T_f [s]")
    ax.set_ylabel(f"{obj} [{UNITS.get(obj, '')}]")
    if title:
        ax.set_title(title, fontsize=10)
    ax.legend(loc="best", fontsize=8)
    return save_figure(fig, path, dpi)
