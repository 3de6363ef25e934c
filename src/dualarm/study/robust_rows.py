"""The robust row of ``dualarm reproduce`` and the figures of a robust plan.

:func:`run_robust_case` makes the robust plan of one scenario with an ``[uncertainty]`` section
and one kind (closed loop; N training plants, validated on M fresh ones); :func:`robust_rows`
renders it as a table row; :func:`robust_figures` draws the torque envelope over the training
plants (one recorded rollout per plant) and their margin histograms. Units: s, N m.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dualarm.plan.kinds.registry import get_kind
from dualarm.plan.optimize import optimize
from dualarm.plan.result import PlanResult
from dualarm.plan.robust.montecarlo import monte_carlo
from dualarm.plan.robust.plants import TRAINING
from dualarm.report.page_charts import histogram_chart, plain
from dualarm.report.page_figures import envelope_figure
from dualarm.report.robust_figures import margin_histograms_figure, torque_envelope_figure
from dualarm.scenario import Scenario
from dualarm.sim import CONSTRAINTS, ClosedLoop, simulate
from dualarm.trajectory.trajectory import Trajectory

ROBUST_KINDS = ("quintic", "topp")
"""The kinds of reproduce's robust rows: the paper's best polynomial and the fastest kind per
second of planning (the cubic's robust plan costs about twice the quintic's, the spline's
about four times the topp's for a robust T_f 1.5 % shorter on ``uncertain``)."""


@dataclass(frozen=True, eq=False)
class RobustCase:
    """One scenario and kind planned robustly."""

    scenario: Scenario
    kind: str
    result: PlanResult

    def summary(self) -> dict[str, Any]:
        return {"scenario": self.scenario.name, "trajectory": self.kind, **self.result.to_dict()}


def run_robust_case(
    sc: Scenario, kind: str, *, closed_loop: ClosedLoop | None = None
) -> RobustCase:
    """The robust plan of ``sc`` (which must have an [uncertainty] section) and ``kind``: the
    bisection for cubic and quintic, the kind's own search for the others."""
    method = "bisect" if get_kind(kind).polynomial else None
    res = optimize(sc, kind, method, "closed", robust=True, closed_loop=closed_loop)
    return RobustCase(sc, kind, res)


def robust_rows(cases: list[RobustCase]) -> list[dict[str, str]]:
    """The robust table as plain strings, one dict per case."""
    rows = []
    for c in cases:
        r = c.result.robust
        assert r is not None
        v = r.validation
        nominal = r.nominal_duration
        rows.append(
            {
                "scenario": c.scenario.name,
                "trajectory": c.kind,
                "N": str(r.samples),
                "nominal T_f [s]": f"{nominal:.5f}" if nominal is not None else "-",
                "robust T_f [s]": f"{c.result.duration:.5f}",
                "robust vs nominal": f"{100 * (c.result.duration / nominal - 1):+.2f} %"
                if nominal
                else "-",
                "certified ε": f"{r.epsilon:.4f} (conf. {r.confidence:g})",
                "validation k / M": f"{v['violations']} / {v['samples']}" if v else "-",
                "rate [interval]": (
                    f"{v['rate']:.4f} [{v['interval'][0]:.4f}, {v['interval'][1]:.4f}]"
                    if v
                    else "-"
                ),
                "monotone": "yes" if r.monotone else "NO (see notes)",
                "search wall [s]": f"{r.search_wall_time:.1f}",
            }
        )
    return rows


def robust_figures(
    sc: Scenario, res: PlanResult, out: Path, prefix: str = "", charts: list[Any] | None = None
) -> list[str]:
    """The torque envelope over the training plants against the limits, and the histograms of
    their smallest margins at the robust answer; returns the paths written (``charts``: a list
    that the same two as interactive charts are appended to, for the HTML page)."""
    r = res.robust
    if r is None:
        return []
    mc = monte_carlo(sc, res.reference, r.samples, stream=TRAINING, envelope=True)
    assert mc.envelope is not None
    title = f"{sc.name} {res.trajectory} {res.method}, robust $T_f$ = {res.duration:.5g} s"
    return envelope_figures(
        sc,
        res.reference,
        mc.envelope,
        r.training_margins,
        r.samples,
        out,
        f"{prefix}robust_",
        title,
        plants=f"the {r.samples} training plants",
        charts=charts,
    )


def envelope_figures(
    sc: Scenario,
    reference: Trajectory,
    envelope: dict[str, Any],
    margins_by_kind: Any,
    samples: int,
    out: Path,
    prefix: str,
    title: str,
    plants: str,
    charts: list[Any] | None = None,
) -> list[str]:
    """The controller's torque envelope over sampled plants (``envelope`` of a Monte Carlo)
    against the limits, with the nominal plant's torque, and the histograms of the plants'
    smallest margins; files ``{prefix}torque_envelope.png`` and
    ``{prefix}margin_histograms.png`` in ``out``; returns the paths written. ``charts``: a
    list that the same two are appended to as interactive charts (the HTML page's)."""
    loop = ClosedLoop(sc)
    nominal = simulate(sc, reference, closed_loop=loop)
    n = min(len(envelope["t"]), len(nominal.t))
    kinds = CONSTRAINTS[: margins_by_kind.shape[1]]
    if charts is not None:
        head = plain(title)
        charts += [
            envelope_figure(
                envelope["t"][:n],
                envelope["tau_lo"][:n],
                envelope["tau_hi"][:n],
                loop.model.limits.tau_max,
                f"Robust torque envelope, {head}: controller torque over {plants} vs limits",
                nominal=nominal.tau[:n],
            ),
            histogram_chart(margins_by_kind, kinds, f"Smallest margins, {head}: {plants}"),
        ]
    return [
        torque_envelope_figure(
            envelope["t"][:n],
            envelope["tau_lo"][:n],
            envelope["tau_hi"][:n],
            loop.model.limits.tau_max,
            out / f"{prefix}torque_envelope.png",
            nominal=nominal.tau[:n],
            samples=samples,
            title=f"{title}: controller torque over {plants}",
        ),
        margin_histograms_figure(
            margins_by_kind,
            kinds,
            out / f"{prefix}margin_histograms.png",
            title=f"{title}: smallest margins of {plants}",
        ),
    ]
