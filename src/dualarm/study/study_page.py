"""The HTML page of the paper's study (``dualarm reproduce``, DESIGN §15): its three tables
built from the summary dict written as ``summary.json`` (so the numbers are the file's), the
motions of the GA optima and of the fastest verified kinds against their limits, the phase
plane, the convergence of the searches, and the robust torque envelopes (charts made when the
robust figures are drawn, :func:`dualarm.study.robust_rows.robust_figures`).

Computation only in the study's own modules; this module arranges their results. Units: s.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from dualarm.plan.kinds.registry import METHOD_LABELS
from dualarm.report.page import Column, Page
from dualarm.report.page_charts import convergence_chart, phase_chart
from dualarm.report.page_sections import add_motion, motion_label

if TYPE_CHECKING:
    import plotly.graph_objects as go

    from dualarm.study.distribution_rows import DistributionCase
    from dualarm.study.fastest import FastCase
    from dualarm.study.paper import StudyCase

__all__ = ["FAST_COLUMNS", "ROBUST_COLUMNS", "STUDY_COLUMNS", "study_page"]

STUDY_COLUMNS = (
    Column("scenario", "scenario"),
    Column("trajectory", "trajectory"),
    Column("paper T_f [s]", "paper_duration", ".5f"),
    Column("GA T_f [s]", "ga.duration", ".5f"),
    Column("GA evals", "ga.evaluations", "d"),
    Column("GA wall [s]", "ga.wall_time", ".2f"),
    Column("bisect T_f [s]", "bisect.duration", ".6f"),
    Column("exact open T_f [s]", "exact.duration", ".6f"),
    Column("toppra bound [s]", "bound.duration", ".5f"),
    Column("closed vs open", "open_closed_gap", "+.2%"),
    Column(
        "open plan run closed: peak torque / limit",
        "open_plan_closed_loop_peak_torque_ratio",
        ".1%",
    ),
    Column("binding (closed)", "binding", "binding"),
)
"""The paper's table (``cases`` of summary.json; summary.md's first table)."""

FAST_BOUNDS = (
    Column("scenario", "scenario"),
    Column("fastest kind", "fastest"),
    Column("quintic (closed) [s]", "quintic_closed_loop", ".5f"),
    Column("straight-path bound [s]", "straight_path_bound", ".5f"),
    Column("free-path OCP optimum [s]", "free_path_bound", ".5f"),  # same number, old key
)
"""Per scenario of the fastest kinds (``fastest`` of summary.json)."""

FAST_COLUMNS = (
    Column("scenario", "scenario"),
    Column("trajectory", "trajectory"),
    Column("method", "method"),
    Column("T_f closed loop [s]", "duration", ".5f"),
    Column("x straight-path bound", "ratio_to_straight_path_bound", ".4f"),
    Column("x quintic", "ratio_to_quintic", ".4f"),
    Column("wall [s]", "wall_time", ".2f"),
    Column("binding (closed)", "binding", "binding"),
)
"""Per kind of the fastest kinds (``fastest[i].kinds[k]`` of summary.json)."""

ROBUST_COLUMNS = (
    Column("scenario", "scenario"),
    Column("trajectory", "trajectory"),
    Column("N", "robust.samples", "d"),
    Column("nominal T_f [s]", "robust.nominal_duration", ".5f"),
    Column("robust T_f [s]", "duration", ".5f"),
    Column("certified ε", "robust.epsilon", ".4f"),
    Column("confidence", "robust.confidence", "g"),
    Column("validation k", "robust.validation.violations", "d"),
    Column("M", "robust.validation.samples", "d"),
    Column("rate", "robust.validation.rate", ".4f"),
    Column("search wall [s]", "robust.search_wall_time", ".1f"),
)
"""The robust rows (``robust`` of summary.json)."""

DISTRIBUTION_BOUNDS = (
    Column("scenario", "scenario"),
    Column("load distribution", "load_distribution"),
    Column("straight-path bound [s]", "straight_path_bound", ".5f"),
)
"""Per scenario and distribution (``load_distribution[i].distributions[d]`` of summary.json)."""

DISTRIBUTION_COLUMNS = (
    Column("scenario", "scenario"),
    Column("trajectory", "trajectory"),
    Column("load distribution", "load_distribution"),
    Column("method", "method"),
    Column("T_f closed loop [s]", "duration", ".5f"),
    Column("wall [s]", "wall_time", ".2f"),
    Column("binding (closed)", "binding", "binding"),
)
"""Per kind and distribution (``load_distribution[i].distributions[d].kinds[k]``)."""


def study_page(
    doc: Mapping[str, Any],
    cases: Sequence[StudyCase],
    fast: Sequence[FastCase],
    robust_charts: Sequence[go.Figure] = (),
    distribution: Sequence[DistributionCase] = (),
) -> Page:
    """The page of a study whose summary dict is ``doc`` (written as summary.json)."""
    scen = ", ".join(str(s) for s in doc.get("scenarios", []))
    page = Page(
        f"dualarm reproduce: {scen}",
        intro=f"dualarm {doc.get('version', '')}, seed {doc.get('seed', '')}. Every number in "
        "the tables is the one in summary.json beside this page; the PNG figures lie beside "
        "it too. Hover a curve for its time and value.",
    )
    if cases:
        page.heading("Minimum motion time (the paper's table)")
        page.table(
            "Minimum motion time T_f (eq. 18) under eq. 19",
            STUDY_COLUMNS,
            doc["cases"],
            [f"cases.{i}" for i in range(len(cases))],
        )
    if fast:
        page.heading("The fastest kinds, closed-loop verified")
        page.table(
            "Bounds beside the fastest kinds",
            FAST_BOUNDS,
            doc["fastest"],
            [f"fastest.{i}" for i in range(len(fast))],
        )
        rows, keys = [], []
        for i, f in enumerate(doc["fastest"]):
            for k, r in f["kinds"].items():
                rows.append(r)
                keys.append(f"fastest.{i}.kinds.{k}")
        page.table(
            "The fastest motion the controller executes within every limit",
            FAST_COLUMNS,
            rows,
            keys,
        )
    if doc.get("robust"):
        page.heading("Robust minimum time")
        page.table(
            "Robust minimum time: feasible on all N sampled plants",
            ROBUST_COLUMNS,
            doc["robust"],
            [f"robust.{i}" for i in range(len(doc["robust"]))],
        )
    if doc.get("load_distribution"):
        _distribution_tables(page, doc["load_distribution"])
    for f in fast:
        _fast_plots(page, f)
    for c in cases:
        _case_plots(page, c)
    if robust_charts:
        page.heading("Robust torque envelopes")
        for chart in robust_charts:
            page.plot(chart)
    for d in distribution:
        if "optimal" in d.rollouts:
            op = d.results["optimal"].get("topp") or next(iter(d.results["optimal"].values()))
            label = motion_label(d.scenario.name, op.trajectory, op.method, op.duration)
            page.heading(f"{d.scenario.name}: the optimal load distribution")
            add_motion(page, d.rollouts["optimal"], f"optimal internal wrench, {label}", None)
    return page


def _distribution_tables(page: Page, entries: Sequence[Mapping[str, Any]]) -> None:
    """The load-distribution tables: bounds, then each kind under each distribution."""
    page.heading("Load distribution: the paper's E⁺ split against the optimal internal wrench")
    rows, keys, krows, kkeys = [], [], [], []
    for i, e in enumerate(entries):
        for d, v in e["distributions"].items():
            rows.append(v)
            keys.append(f"load_distribution.{i}.distributions.{d}")
            for k, r in v["kinds"].items():
                krows.append(r)
                kkeys.append(f"load_distribution.{i}.distributions.{d}.kinds.{k}")
    page.table("Straight-path bound under each distribution", DISTRIBUTION_BOUNDS, rows, keys)
    page.table(
        "Closed-loop verified T_f under each distribution", DISTRIBUTION_COLUMNS, krows, kkeys
    )


def _fast_plots(page: Page, f: FastCase) -> None:
    name = f.scenario.name
    page.heading(f"{name}: the fastest kinds")
    page.plot(
        phase_chart(
            f.phase,
            f"Phase plane along the straight path, {name}: the kinds' "
            "closed-loop optima vs the time-optimal bound",
        )
    )
    k = f.fastest
    r = f.results[k]
    label = motion_label(name, k, r.method, r.duration)
    add_motion(
        page,
        f.rollouts[k],
        f"the fastest verified motion, {label}",
        r.binding.to_dict() if r.binding else None,
    )
    for kind, res in f.results.items():
        if res.history:
            lab = METHOD_LABELS.get(res.method, res.method)
            page.plot(
                convergence_chart(
                    res.history,
                    f"{lab} convergence: {motion_label(name, kind, res.method, res.duration)}",
                )
            )


def _case_plots(page: Page, c: StudyCase) -> None:
    name = c.scenario.name
    label = motion_label(name, c.kind, "ga", c.ga.duration)
    page.heading(f"{name} {c.kind}: the GA optimum")
    b = c.ga.binding
    add_motion(page, c.ga_rollout, label, b.to_dict() if b else None)
    page.plot(convergence_chart(c.ga.history, f"GA convergence: {label}"))
