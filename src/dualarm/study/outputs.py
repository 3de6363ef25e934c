"""Outputs of the paper's study (``dualarm reproduce``): the table, summary JSON, polynomials,
figures, from the computed :class:`~dualarm.study.paper.StudyCase` list (the drawing itself is
``report/``'s). Every file is written atomically."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rich.table import Table

from dualarm.report.export import ensure_dir, write_json_atomic, write_text_atomic
from dualarm.report.figures import comparison_figure, convergence_figure, rollout_figures
from dualarm.study.paper import PAPER_TF, StudyCase
from dualarm.study.robust import RobustCase, robust_figures, robust_rows


def study_rows(cases: list[StudyCase]) -> list[dict[str, str]]:
    """The table as plain strings, one dict per case (also written to summary.md)."""
    rows = []
    for c in cases:
        b = c.bisect.binding
        rows.append(
            {
                "scenario": c.scenario.name,
                "trajectory": c.kind,
                "paper T_f [s]": f"{PAPER_TF[c.kind]:.5f}",
                "GA T_f [s]": f"{c.ga.duration:.5f}",
                "GA evals": str(c.ga.evaluations),
                "GA wall [s]": f"{c.ga.wall_time:.2f}",
                "bisect T_f [s]": f"{c.bisect.duration:.6f}",
                "exact open T_f [s]": f"{c.exact.duration:.6f}",
                "toppra bound [s]": f"{c.extras['bound']['duration']:.5f}"
                if "bound" in c.extras
                else "-",
                "closed vs open": f"{100 * c.open_closed_gap:+.2f} %",
                "open plan run closed: peak torque / limit": f"{100 * c.open_plan_peak_torque:.1f} %",
                "binding (closed)": (
                    f"τ arm {b.arm} joint {b.joint} at {b.time:.3f} s"
                    if b and b.kind == "torque"
                    else (b.describe() if b else "-")
                ),
            }
        )
    return rows


def study_table(cases: list[StudyCase]) -> Table:
    return _table(study_rows(cases), "Minimum motion time T_f (eq. 18) under eq. 19")


def robust_table(cases: list[RobustCase]) -> Table:
    """The robust rows (``reproduce``'s second table)."""
    return _table(robust_rows(cases), "Robust minimum time: feasible on all N sampled plants")


def _table(rows: list[dict[str, str]], title: str) -> Table:
    table = Table(title=title, show_lines=False)
    for col in rows[0]:
        table.add_column(col, justify="left" if col in ("scenario", "trajectory") else "right")
    for r in rows:
        table.add_row(*r.values())
    return table


def markdown_table(cases: list[StudyCase]) -> str:
    return _markdown(study_rows(cases))


def _markdown(rows: list[dict[str, str]]) -> str:
    cols = list(rows[0])
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    lines += ["| " + " | ".join(r[c] for c in cols) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def write_study(
    cases: list[StudyCase],
    out_dir: str | Path,
    meta: dict[str, Any],
    robust: list[RobustCase] | None = None,
) -> list[Path]:
    """summary.json, summary.md, polynomials.txt and the figures of every case into out_dir;
    the robust cases add a second table, a ``robust`` list in summary.json and their figures."""
    out = ensure_dir(out_dir)
    robust = robust or []
    written: list[Path] = []
    poly = []
    for c in cases:
        tag = f"{c.scenario.name}_{c.kind}"
        poly.append(
            f"# {c.scenario.name}, {c.kind}, GA (closed loop), T_f = {c.ga.duration:.6g} s\n"
            f"{c.ga.polynomial_text()}\n"
        )
        b = c.ga.binding
        for f in rollout_figures(
            c.ga_rollout, str(out), prefix=f"{tag}_", binding=b.to_dict() if b else None
        ):
            written.append(Path(f))
        p = out / f"{tag}_ga_convergence.png"
        convergence_figure(c.ga.history, p, title=f"GA convergence: {c.scenario.name} {c.kind}")
        written.append(p)
        p = out / f"{tag}_open_vs_closed.png"
        comparison_figure(
            {
                f"open loop: inverse dynamics at T_f = {c.exact.duration:.4f} s": c.open_plan_torque,
                "closed loop executing it": c.open_plan_closed_rollout,
            },
            p,
            title=f"{c.scenario.name} {c.kind}: the open-loop optimum executed by the controller",
        )
        written.append(p)
    for r in robust:
        tag = f"{r.scenario.name}_{r.kind}_"
        written += [Path(f) for f in robust_figures(r.scenario, r.result, out, tag)]
    md = markdown_table(cases)
    if robust:
        md += "\n" + _markdown(robust_rows(robust))
    written.append(write_text_atomic(out / "polynomials.txt", "\n".join(poly)))
    written.append(write_text_atomic(out / "summary.md", md))
    doc = {**meta, "cases": [c.summary() for c in cases]}
    if robust:
        doc["robust"] = [r.summary() for r in robust]
    written.append(write_json_atomic(out / "summary.json", doc))
    return written
