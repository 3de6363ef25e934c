"""Outputs of the paper's study (``dualarm reproduce``): the tables, summary JSON, polynomials,
figures, from the computed :class:`~dualarm.study.paper.StudyCase` list (the paper's cubic and
quintic), :class:`~dualarm.study.fastest.FastCase` list (the fastest kinds: a second table,
the phase plane and the torques of the fastest verified motion) and
:class:`~dualarm.study.robust_rows.RobustCase` list (the robust rows: a table, the torque envelope
and the margin histograms); the drawing itself is
``report/``'s. Every file is written atomically."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rich.table import Table

from dualarm.model.system import DualArmSystem
from dualarm.plan.kinds.registry import METHOD_LABELS
from dualarm.report.animation import animate
from dualarm.report.export import ensure_dir, jsonable, write_json_atomic, write_text_atomic
from dualarm.report.figures import comparison_figure, convergence_figure, rollout_figures
from dualarm.report.page_sections import add_gifs
from dualarm.report.phase import phase_plane_figure, torque_limits_figure
from dualarm.sim import Binding
from dualarm.study.distribution_rows import (
    DistributionCase,
    distribution_figures,
    distribution_rows,
)
from dualarm.study.fastest import FastCase
from dualarm.study.paper import StudyCase, paper_duration
from dualarm.study.robust_rows import RobustCase, robust_figures, robust_rows
from dualarm.study.study_page import study_page


def study_rows(cases: list[StudyCase]) -> list[dict[str, str]]:
    """The table as plain strings, one dict per case (also written to summary.md)."""
    rows = []
    for c in cases:
        b = c.bisect.binding
        rows.append(
            {
                "scenario": c.scenario.name,
                "trajectory": c.kind,
                "paper T_f [s]": _paper_tf(c),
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
                "binding (closed)": _binding_text(b),
            }
        )
    return rows


def _binding_text(b: Binding | None) -> str:
    """A table cell for the binding constraint: short for a torque, described otherwise."""
    if b is None:
        return "-"
    if b.kind == "torque":
        return f"τ arm {b.arm} joint {b.joint} at {b.time:.3f} s"
    return b.describe()


def _paper_tf(case: StudyCase) -> str:
    tf = paper_duration(case.scenario, case.kind)
    return "-" if tf is None else f"{tf:.5f}"


def fast_rows(cases: list[FastCase]) -> list[dict[str, str]]:
    """The second table (the fastest kinds) as plain strings, one dict per scenario and kind."""
    rows = []
    for c in cases:
        Tb = float(c.bound["duration"])
        free = c.free_path_ocp_optimum
        for kind, r in c.results.items():
            b = r.binding
            rows.append(
                {
                    "scenario": c.scenario.name,
                    "trajectory": kind,
                    "method": r.method,
                    "T_f closed loop [s]": f"{r.duration:.5f}",
                    "x straight-path bound": f"{r.duration / Tb:.4f}",
                    "x quintic": f"{r.duration / c.quintic.duration:.4f}",
                    "quintic (closed) [s]": f"{c.quintic.duration:.5f}",
                    "straight-path bound [s]": f"{Tb:.5f}",
                    "free-path OCP optimum [s]": "-" if free is None else f"{free:.5f}",
                    "wall [s]": f"{r.wall_time:.2f}",
                    "binding (closed)": _binding_text(b),
                }
            )
    return rows


def _table(rows: list[dict[str, str]], title: str) -> Table:
    table = Table(title=title, show_lines=False)
    for col in rows[0]:
        key = col in ("scenario", "trajectory")  # kept whole; the numbers wrap on a narrow console
        table.add_column(col, justify="left" if key else "right", no_wrap=key)
    for r in rows:
        table.add_row(*r.values())
    return table


def study_table(cases: list[StudyCase]) -> Table:
    return _table(study_rows(cases), "Minimum motion time T_f (eq. 18) under eq. 19")


def fast_table(cases: list[FastCase]) -> Table:
    return _table(
        fast_rows(cases),
        "The fastest motion the controller executes within every limit (closed-loop verified)",
    )


def distribution_table(cases: list[DistributionCase]) -> Table:
    """The load-distribution rows (``reproduce``'s fourth table)."""
    return _table(
        distribution_rows(cases),
        "Load distribution: the paper's E⁺ split (min_norm) against the optimal internal wrench",
    )


def robust_table(cases: list[RobustCase]) -> Table:
    """The robust rows (``reproduce``'s robust table)."""
    return _table(robust_rows(cases), "Robust minimum time: feasible on all N sampled plants")


def _markdown(rows: list[dict[str, str]]) -> str:
    cols = list(rows[0])
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    lines += ["| " + " | ".join(r[c] for c in cols) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def markdown_table(cases: list[StudyCase]) -> str:
    return _markdown(study_rows(cases))


def _fast_figures(c: FastCase, out: Path) -> list[Path]:
    """The phase plane, the torques of the fastest verified motion and its GIF, the CMA-ES
    convergence."""
    name = c.scenario.name
    paths = [
        Path(
            phase_plane_figure(
                c.phase,
                out / f"{name}_phase_plane.png",
                title=f"{name}: phase plane along the straight path (closed-loop optima)",
            )
        )
    ]
    k = c.fastest
    r = c.results[k]
    paths.append(
        Path(
            torque_limits_figure(
                c.rollouts[k],
                out / f"{name}_fastest_torques.png",
                title=f"{name}: the fastest verified motion ({k}, $T_f$ = {r.duration:.4g} s), "
                "controller torques vs limits",
                binding=r.binding.to_dict() if r.binding else None,
            )
        )
    )
    paths.append(
        Path(animate(DualArmSystem(c.scenario), c.rollouts[k], out / f"{name}_fastest.gif"))
    )
    for kind, res in c.results.items():
        if res.history:
            p = out / f"{name}_{kind}_{res.method}_convergence.png"
            label = METHOD_LABELS.get(res.method, res.method)
            convergence_figure(res.history, p, title=f"{label} convergence: {name} {kind}")
            paths.append(p)
    return paths


def _gif_caption(c: FastCase) -> str:
    r = c.results[c.fastest]
    return (
        f"{c.scenario.name}: the fastest verified motion, {c.fastest}, {r.method}, "
        f"T_f = {r.duration:.5g} s (both arms carrying the object)"
    )


def write_study(
    cases: list[StudyCase],
    out_dir: str | Path,
    meta: dict[str, Any],
    fast: list[FastCase] | None = None,
    robust: list[RobustCase] | None = None,
    distribution: list[DistributionCase] | None = None,
) -> list[Path]:
    """summary.json, summary.md, polynomials.txt, the figures of every case and the HTML page
    (index.html and plotly.min.js beside it, DESIGN §15) into out_dir (the fastest kinds'
    second table, JSON entry ``fastest`` and figures when ``fast``; the robust cases' table,
    JSON entry ``robust`` and figures when ``robust``; the load distribution's table, JSON
    entry ``load_distribution`` and figures when ``distribution``)."""
    out = ensure_dir(out_dir)
    fast = fast or []
    robust = robust or []
    distribution = distribution or []
    written: list[Path] = []
    poly = []
    for c in cases:
        written += _case_figures(c, out)
        poly.append(
            f"# {c.scenario.name}, {c.kind}, GA (closed loop), T_f = {c.ga.duration:.6g} s\n"
            f"{c.ga.polynomial_text()}\n"
        )
    for f in fast:
        written += _fast_figures(f, out)
    charts: list[Any] = []
    for r in robust:
        tag = f"{r.scenario.name}_{r.kind}_"
        written += [Path(f) for f in robust_figures(r.scenario, r.result, out, tag, charts)]
    for d in distribution:
        written += distribution_figures(d, out)
    md = []
    if cases:
        md.append(markdown_table(cases))
        written.append(write_text_atomic(out / "polynomials.txt", "\n".join(poly)))
    if fast:
        md.append("## The fastest kinds, closed-loop verified\n\n" + _markdown(fast_rows(fast)))
    if robust:
        md.append("## Robust minimum time\n\n" + _markdown(robust_rows(robust)))
    if distribution:
        md.append(
            "## Load distribution: min_norm against optimal\n\n"
            + _markdown(distribution_rows(distribution))
        )
    written.append(write_text_atomic(out / "summary.md", "\n".join(md)))
    doc: dict[str, Any] = {**meta, "cases": [c.summary() for c in cases]}
    if fast:
        doc["fastest"] = [f.summary() for f in fast]
    if robust:
        doc["robust"] = [r.summary() for r in robust]
    if distribution:
        doc["load_distribution"] = [d.summary() for d in distribution]
    written.append(write_json_atomic(out / "summary.json", doc))
    page = study_page(jsonable(doc), cases, fast, charts, distribution)
    add_gifs(page, out, {f"{f.scenario.name}_fastest.gif": _gif_caption(f) for f in fast})
    written += page.write(out)
    return written


def _case_figures(c: StudyCase, out: Path) -> list[Path]:
    """The GA optimum's rollout figures, its convergence and the open-vs-closed comparison."""
    tag = f"{c.scenario.name}_{c.kind}"
    b = c.ga.binding
    written = [
        Path(f)
        for f in rollout_figures(
            c.ga_rollout, str(out), prefix=f"{tag}_", binding=b.to_dict() if b else None
        )
    ]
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
    return written
