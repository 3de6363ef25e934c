"""Parts of the HTML page that several commands share (:mod:`dualarm.report.page`): the columns
of a plan's summary, the plots of one motion, the GIFs of a folder, and the pages of
``optimize --plots`` and ``robustness --plots``.

Every page is written beside a ``summary.json`` whose numbers its tables show (DESIGN §15).
Nothing here simulates: rollouts, histories and charts come from the caller. Units: s, N m.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dualarm.report.export import PathLike, ensure_dir, write_json_atomic
from dualarm.report.page import Column, Page
from dualarm.report.page_charts import convergence_chart, sweep_charts
from dualarm.report.page_figures import joint_figures, object_figure

if TYPE_CHECKING:
    import plotly.graph_objects as go

    from dualarm.sim import Rollout

__all__ = [
    "PLAN_COLUMNS",
    "add_gifs",
    "add_motion",
    "monte_carlo_page",
    "motion_label",
    "plan_page",
    "rollout_page",
    "sweep_page",
    "write_page",
]

PLAN_COLUMNS = (
    Column("scenario", "scenario"),
    Column("trajectory", "trajectory"),
    Column("method", "method"),
    Column("loop", "loop"),
    Column("T_f [s]", "duration", ".6f"),
    Column("feasible", "feasible"),
    Column("evaluations", "evaluations", "d"),
    Column("wall [s]", "wall_time", ".2f"),
    Column("binding", "binding", "binding"),
)
"""A plan's row (the JSON of ``optimize --json``, ``PlanResult.to_dict()``)."""

ROBUST_COLUMNS = (
    Column("N plants", "robust.samples", "d"),
    Column("nominal T_f [s]", "robust.nominal_duration", ".5f"),
    Column("certified ε", "robust.epsilon", ".4f"),
    Column("confidence", "robust.confidence", "g"),
    Column("validation violations", "robust.validation.violations", "d"),
    Column("of M", "robust.validation.samples", "d"),
    Column("rate", "robust.validation.rate", ".4f"),
)
"""What a robust plan adds (``robust`` of its JSON)."""

MONTE_CARLO_COLUMNS = (
    Column("scenario", "scenario"),
    Column("trajectory", "trajectory"),
    Column("T_f [s]", "duration", ".6g"),
    Column("seed", "seed", "d"),
    Column("samples", "samples", "d"),
    Column("violations", "violations", "d"),
    Column("rate", "rate", ".4f"),
    Column("interval low", "interval.0", ".4f"),
    Column("interval high", "interval.1", ".4f"),
    Column("confidence", "confidence", "g"),
)
"""The JSON of ``dualarm robustness`` (``MonteCarloResult.to_dict()``)."""


def motion_label(scenario: str, kind: str, method: str, duration: float) -> str:
    """What every plot of a motion names: scenario, kind, method and T_f."""
    return f"{scenario}, {kind}, {method}, T_f = {duration:.5g} s"


def add_motion(
    page: Page, rollout: Rollout, label: str, binding: Mapping[str, Any] | None = None
) -> None:
    """The joint torques, velocities and angles against their limits and the object's pose
    desired vs actual of one recorded motion."""
    figs = joint_figures(rollout, label, binding)
    for fig in (figs[2], figs[1], figs[0], object_figure(rollout, label)):
        page.plot(fig)


def add_gifs(page: Page, out_dir: PathLike, captions: Mapping[str, str] | None = None) -> None:
    """Every GIF in ``out_dir`` (the animations), shown as it is; ``captions``: file name ->
    what it shows (scenario, kind, method, T_f)."""
    gifs = sorted(Path(out_dir).glob("*.gif"))
    if gifs:
        page.heading("Animation")
        for g in gifs:
            what = (captions or {}).get(g.name, "both arms carrying the object")
            page.image(g.name, f"{g.name}: {what}")


def write_page(page: Page, out_dir: PathLike, summary: Mapping[str, Any]) -> list[Path]:
    """``summary.json`` (the numbers of the page's tables) and the page into ``out_dir``."""
    out = ensure_dir(out_dir)
    add_gifs(page, out)
    return [write_json_atomic(out / "summary.json", summary), *page.write(out)]


def plan_page(
    summary: Mapping[str, Any],
    rollout: Rollout,
    history: Sequence[Any] | None,
    charts: Sequence[go.Figure] = (),
    method_label: str = "",
) -> Page:
    """The page of ``optimize --plots``: the plan's table, its motion, the search's
    convergence and ``charts`` (the robust torque envelope and margin histograms)."""
    label = motion_label(
        summary["scenario"], summary["trajectory"], summary["method"], summary["duration"]
    )
    page = Page(f"dualarm optimize: {label}", intro="Numbers as in summary.json beside this page.")
    page.heading("Plan")
    page.table("The plan (closed loop unless the loop says open)", PLAN_COLUMNS, [summary], [""])
    if summary.get("robust"):
        page.table("Robust plan: N training plants", ROBUST_COLUMNS, [summary], [""])
    page.heading("Motion against the limits")
    add_motion(page, rollout, label, summary.get("binding"))
    if history:
        page.heading("Convergence")
        page.plot(
            convergence_chart(history, f"{method_label or summary['method']} convergence: {label}")
        )
    if charts:
        page.heading("Robustness over sampled plants")
        for c in charts:
            page.plot(c)
    return page


ROLLOUT_COLUMNS = (
    Column("scenario", "scenario"),
    Column("trajectory", "trajectory"),
    Column("T_f [s]", "duration", ".6g"),
    Column("feasible", "feasible"),
    Column("status", "status"),
    Column("joint angle margin [rad]", "margins.joint_angle", ".5f"),
    Column("velocity margin", "margins.joint_velocity", ".5f"),
    Column("torque margin", "margins.torque", ".5f"),
    Column("binding", "binding", "binding"),
)
"""A simulated run (the JSON of ``simulate --json``)."""


def rollout_page(summary: Mapping[str, Any], rollout: Rollout) -> Page:
    """The page of ``simulate --plots``: the run's verdict and margins, its motion."""
    label = motion_label(
        summary["scenario"], summary["trajectory"], "given T_f", summary["duration"]
    )
    page = Page(f"dualarm simulate: {label}", intro="Numbers as in summary.json beside this page.")
    page.heading("The run")
    page.table(
        "Verdict and smallest margins of eq. 19 (closed loop)", ROLLOUT_COLUMNS, [summary], [""]
    )
    page.heading("Motion against the limits")
    add_motion(page, rollout, label, summary.get("binding"))
    return page


def monte_carlo_page(summary: Mapping[str, Any], charts: Sequence[go.Figure]) -> Page:
    """The page of ``robustness --plots``: the Monte Carlo's table, the torque envelope over
    the sampled plants and their margin histograms."""
    head = f"{summary['scenario']}, {summary['trajectory']}, T_f = {summary['duration']:.5g} s"
    page = Page(f"dualarm robustness: {head}", intro="Numbers as in summary.json beside this page.")
    page.heading("Monte Carlo over the uncertainty set")
    page.table("Violations of eq. 19 over the sampled plants", MONTE_CARLO_COLUMNS, [summary], [""])
    page.heading("Torque envelope and margins")
    for c in charts:
        page.plot(c)
    return page


def sweep_page(
    summary: Mapping[str, Any], axes: Sequence[str], kinds: Sequence[str], title: str
) -> Page:
    """The page of ``dualarm sweep``: T_f over the axes (heat maps or lines) and the table of
    ``summary["rows"]`` (the rows of results.csv)."""
    rows = summary["rows"]
    page = Page(
        f"dualarm sweep: {title}",
        intro="Numbers as in summary.json (and results.csv) beside this page.",
    )
    page.heading("Minimum time over the axes")
    for fig in sweep_charts(rows, axes, kinds, title):
        page.plot(fig)
    cols = [
        Column("case", "case", "d"),
        *(Column(a, a, "g") for a in axes),
        Column("trajectory", "trajectory"),
        Column("T_f [s]", "duration", ".6f"),
        Column("status", "status"),
        Column("evaluations", "evaluations", "d"),
        Column("wall [s]", "wall_time", ".2f"),
        Column("reason", "reason"),
    ]
    page.heading("Results")
    page.table(
        "One row per case and trajectory", cols, rows, [f"rows.{i}" for i in range(len(rows))]
    )
    return page
