"""The paper's study (``dualarm reproduce``): for each scenario and polynomial kind, the GA with
the paper's settings and bisection, both with the controller in the loop, and the exact
open-loop optimum; plus the closed-loop torque reached when the open-loop optimum is executed.

Computation only: :mod:`dualarm.study.outputs` renders the table and writes the files.
Units: s, N m.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dualarm.plan.optimize import optimize
from dualarm.plan.path.toppra_bound import TimeOptimalBound, closed_loop_check, time_optimal_bound
from dualarm.plan.result import PlanResult
from dualarm.plan.search.ga import GenerationStats
from dualarm.report.figures import TorqueSeries
from dualarm.scenario import Scenario, load_scenario
from dualarm.sim import ClosedLoop, Rollout, simulate

PAPER_TF = {"cubic": 4.05724, "quintic": 2.5771}
"""T_f printed in the paper [s] (its robot parameters are unpublished, so ours differ)."""

MODEL_SECTIONS = ("gravity", "arms", "object", "task", "controller")
"""What makes a scenario the paper's robot and task (the plant may differ, as in realistic)."""


def paper_duration(sc: Scenario, kind: str) -> float | None:
    """The paper's printed T_f [s] when ``sc`` models the paper's robot, object, task and
    controller (the built-in ``paper``'s values; its plant may differ), else None: beside any
    other robot the paper's number compares nothing."""
    paper = load_scenario("paper")
    if all(getattr(sc, k) == getattr(paper, k) for k in MODEL_SECTIONS):
        return PAPER_TF.get(kind)
    return None


@dataclass(frozen=True, eq=False)
class StudyCase:
    """One scenario and kind: the three optima and the open-vs-closed comparison."""

    scenario: Scenario
    kind: str
    ga: PlanResult
    bisect: PlanResult
    exact: PlanResult
    ga_rollout: Rollout = field(repr=False)
    open_plan_closed_rollout: Rollout = field(repr=False)
    open_plan_torque: TorqueSeries = field(repr=False)
    """Inverse-dynamics torques of the exact open-loop optimum on the simulation grid."""
    extras: dict[str, Any] = field(default_factory=dict)

    @property
    def open_closed_gap(self) -> float:
        """Relative increase of T_f when the controller is in the loop (closed bisect vs exact)."""
        return self.bisect.duration / self.exact.duration - 1.0

    @property
    def open_plan_peak_torque(self) -> float:
        """Largest |τ| / τ_max of the controller when it executes the open-loop optimum."""
        ro = self.open_plan_closed_rollout
        return float(np.max(np.abs(ro.tau) / ro.limits["torque_max"]))

    def summary(self) -> dict[str, Any]:
        b = self.bisect.binding
        return {
            "scenario": self.scenario.name,
            "trajectory": self.kind,
            "paper_duration": paper_duration(self.scenario, self.kind),
            "ga": self.ga.to_dict(),
            "bisect": self.bisect.to_dict(),
            "exact": self.exact.to_dict(),
            "open_closed_gap": self.open_closed_gap,
            "open_plan_closed_loop_peak_torque_ratio": self.open_plan_peak_torque,
            "open_plan_closed_loop_feasible": self.open_plan_closed_rollout.feasible,
            "binding": b.to_dict() if b else None,
            "ga_optimum_grasp": self.ga_rollout.grasp_summary(),
            **self.extras,
        }


def bound_summary(
    sc: Scenario, closed_loop: ClosedLoop, bound: TimeOptimalBound | None = None
) -> dict[str, Any]:
    """The toppra bound of the scenario's path (the same for every kind) with its closed-loop
    check, as the summary JSON carries it (``bound``: when the caller computed it)."""
    b = bound if bound is not None else time_optimal_bound(sc, closed_loop=closed_loop)
    return {**b.to_dict(), "closed_loop": closed_loop_check(sc, b, closed_loop=closed_loop)}


def run_case(
    sc: Scenario,
    kind: str,
    seed: int,
    callback: Callable[[GenerationStats], None] | None = None,
    *,
    closed_loop: ClosedLoop | None = None,
    bound: dict[str, Any] | None = None,
) -> StudyCase:
    """The three optima of one scenario and kind, and the open loop's plan executed closed.

    ``closed_loop`` and ``bound`` (:func:`bound_summary`) are built once per scenario by the
    caller and shared by its kinds; they are built here when not given.
    """
    cl = closed_loop if closed_loop is not None else ClosedLoop(sc)
    ga = optimize(sc, kind, "ga", "closed", seed, callback=callback, closed_loop=cl)
    bis = optimize(sc, kind, "bisect", "closed", closed_loop=cl)
    ex = optimize(sc, kind, "exact", "open", closed_loop=cl)
    tr = ex.reference
    t = cl.times(tr.t0, tr.breaks[-1])
    _, _, tau = cl.inverse_dynamics(*tr.evaluate(t))
    return StudyCase(
        sc,
        kind,
        ga,
        bis,
        ex,
        simulate(sc, ga.reference, closed_loop=cl),
        simulate(sc, ex.reference, closed_loop=cl),
        open_plan_torque=TorqueSeries(t, tau),
        extras={"bound": bound if bound is not None else bound_summary(sc, cl)},
    )
