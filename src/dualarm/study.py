"""The paper's study (``dualarm reproduce``): for each scenario and polynomial kind, the GA with
the paper's settings and bisection, both with the controller in the loop, and the exact
open-loop optimum; plus the closed-loop torque reached when the open-loop optimum is executed.

Computation only: the command line renders the table and ``report/`` writes the files.
Units: s, N m.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dualarm.plan.constraints import rollout_margins
from dualarm.plan.ga import GenerationStats
from dualarm.plan.optimize import optimize
from dualarm.plan.result import PlanResult
from dualarm.scenario import Scenario
from dualarm.sim.simulate import Rollout, simulate

PAPER_TF = {"cubic": 4.05724, "quintic": 2.5771}
"""T_f printed in the paper [s] (its robot parameters are unpublished, so ours differ)."""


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
            "paper_duration": PAPER_TF[self.kind],
            "ga": self.ga.to_dict(),
            "bisect": self.bisect.to_dict(),
            "exact": self.exact.to_dict(),
            "open_closed_gap": self.open_closed_gap,
            "open_plan_closed_loop_peak_torque_ratio": self.open_plan_peak_torque,
            "open_plan_closed_loop_feasible": rollout_margins(
                self.open_plan_closed_rollout
            ).feasible,
            "binding": b.to_dict() if b else None,
            "ga_optimum_grasp": self.ga_rollout.grasp_summary(),
            **self.extras,
        }


def run_case(
    sc: Scenario, kind: str, seed: int, callback: Callable[[GenerationStats], None] | None = None
) -> StudyCase:
    """The three optima of one scenario and kind, and the open loop's plan executed closed."""
    ga = optimize(sc, kind, "ga", "closed", seed, callback=callback)
    bis = optimize(sc, kind, "bisect", "closed")
    ex = optimize(sc, kind, "exact", "open")
    return StudyCase(
        sc,
        kind,
        ga,
        bis,
        ex,
        simulate(sc, ga.reference),
        simulate(sc, ex.reference),
        extras={"bound": time_optimal_bound_cached(sc)},
    )


_BOUNDS: dict[int, tuple[Scenario, dict[str, Any]]] = {}


def time_optimal_bound_cached(sc: Scenario) -> dict[str, Any]:
    """The toppra bound of the scenario's path (same for both kinds), with its closed-loop check,
    computed once per scenario object."""
    from dualarm.plan.bound import closed_loop_check, time_optimal_bound

    hit = _BOUNDS.get(id(sc))
    if hit is None or hit[0] is not sc:
        b = time_optimal_bound(sc)
        hit = (sc, {**b.to_dict(), "closed_loop": closed_loop_check(sc, b)})
        if len(_BOUNDS) > 8:
            _BOUNDS.clear()
        _BOUNDS[id(sc)] = hit
    return hit[1]
