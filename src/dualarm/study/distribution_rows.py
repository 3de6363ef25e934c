"""The load-distribution rows of ``dualarm reproduce`` (DESIGN §13): each scenario under the
paper's minimum-norm split and under the optimal internal wrench, side by side.

:func:`run_distribution_case` plans, for one scenario, the straight-path bound, the quintic
(closed-loop bisection) and topp under ``load_distribution = "optimal"``, beside the same
answers under ``"min_norm"`` (taken from the rest of the study where it computed them);
:func:`distribution_rows` renders them as table rows; :func:`distribution_figures` draws the
joint torques of the optimal topp motion under both distributions and the contact wrenches the
optimal one asks of each grasp. Units: s, N, N m.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dualarm.plan.optimize import optimize
from dualarm.plan.path.toppra_bound import time_optimal_bound
from dualarm.plan.result import PlanResult
from dualarm.report.distribution_figures import distribution_torques_figure
from dualarm.report.figures import rollout_figures
from dualarm.scenario import Scenario
from dualarm.sim import ClosedLoop, Rollout, simulate

DISTRIBUTION_KINDS = ("quintic", "topp")
"""The kinds of the load-distribution rows: the paper's best polynomial and the fastest kind
per second of planning."""


def with_distribution(sc: Scenario, distribution: str) -> Scenario:
    """The scenario with ``[controller] load_distribution`` set."""
    return sc.replace(controller=dataclasses.replace(sc.controller, load_distribution=distribution))


@dataclass(frozen=True, eq=False)
class DistributionCase:
    """One scenario under both distributions: per distribution the bound [s] and the verified
    results per kind; the optimal topp motion run under each distribution (the figures)."""

    scenario: Scenario
    bounds: dict[str, float]
    results: dict[str, dict[str, PlanResult]]
    rollouts: dict[str, Rollout] = field(repr=False)

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {"scenario": self.scenario.name, "distributions": {}}
        for d, kinds in self.results.items():
            out["distributions"][d] = {
                "scenario": self.scenario.name,
                "load_distribution": d,
                "straight_path_bound": self.bounds[d],
                "kinds": {k: r.to_dict() for k, r in kinds.items()},
            }
        return out


def run_distribution_case(
    sc: Scenario,
    kinds: tuple[str, ...] = DISTRIBUTION_KINDS,
    *,
    min_norm: dict[str, PlanResult] | None = None,
    min_norm_bound: float | None = None,
) -> DistributionCase:
    """Plan ``kinds`` (of DISTRIBUTION_KINDS) on ``sc`` under both distributions. ``min_norm``
    and ``min_norm_bound``: the scenario's answers already computed with its own distribution
    when that is ``min_norm`` (the study's); the missing ones are planned here."""
    kinds = tuple(k for k in DISTRIBUTION_KINDS if k in kinds)
    results: dict[str, dict[str, PlanResult]] = {}
    bounds: dict[str, float] = {}
    loops: dict[str, ClosedLoop] = {}
    for d in ("min_norm", "optimal"):
        s = with_distribution(sc, d)
        loops[d] = loop = ClosedLoop(s)
        given = (min_norm or {}) if d == "min_norm" else {}
        if d == "min_norm" and min_norm_bound is not None:
            bounds[d] = float(min_norm_bound)
        else:
            bounds[d] = time_optimal_bound(s, closed_loop=loop).duration
        results[d] = {}
        for k in kinds:
            if k in given:
                results[d][k] = given[k]
            else:
                method = "bisect" if k == "quintic" else None
                results[d][k] = optimize(s, k, method, closed_loop=loop)
    rollouts: dict[str, Rollout] = {}
    best = results["optimal"].get("topp") or next(iter(results["optimal"].values()), None)
    if best is not None:
        for d, loop in loops.items():
            rollouts[d] = simulate(loop.scenario, best.reference, closed_loop=loop)
    return DistributionCase(sc, bounds, results, rollouts)


def distribution_rows(cases: list[DistributionCase]) -> list[dict[str, str]]:
    """The table as plain strings: one row per scenario and kind, both distributions."""
    rows = []
    for c in cases:
        for k in c.results["optimal"]:
            mn, op = c.results["min_norm"][k], c.results["optimal"][k]
            rows.append(
                {
                    "scenario": c.scenario.name,
                    "trajectory": k,
                    "min_norm T_f [s]": f"{mn.duration:.5f}",
                    "optimal T_f [s]": f"{op.duration:.5f}",
                    "change": f"{100 * (op.duration / mn.duration - 1):+.1f} %",
                    "bound min_norm [s]": f"{c.bounds['min_norm']:.5f}",
                    "bound optimal [s]": f"{c.bounds['optimal']:.5f}",
                    "optimal: peak |F_int| [N]": _peak(c, "optimal"),
                    "wall optimal [s]": f"{op.wall_time:.2f}",
                }
            )
    return rows


def _peak(c: DistributionCase, d: str) -> str:
    r = c.rollouts.get(d)
    if r is None or r.internal_wrench is None:
        return "-"
    F = r.internal_wrench
    return f"{float(abs(F[:, [0, 1, 3, 4]]).max()):.1f}"


def distribution_figures(c: DistributionCase, out: Path) -> list[Path]:
    """``{scenario}_distribution_torques.png`` (the optimal topp motion's torque ratios under
    both distributions) and ``{scenario}_optimal_contact_forces.png`` (its contact wrenches)."""
    if not c.rollouts:
        return []
    name = c.scenario.name
    op = c.results["optimal"].get("topp") or next(iter(c.results["optimal"].values()))
    title = f"{name}, {op.trajectory} ({op.method}), $T_f$ = {op.duration:.4g} s"
    paths = [
        Path(
            distribution_torques_figure(
                c.rollouts, out / f"{name}_distribution_torques.png", title=title
            )
        )
    ]
    r = c.rollouts["optimal"]
    paths += [
        Path(p) for p in rollout_figures(r, out, f"{name}_optimal_", names=["contact_forces"])
    ]
    return paths
