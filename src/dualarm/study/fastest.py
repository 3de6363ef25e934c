"""The fastest kinds in the study (``dualarm reproduce``): for each scenario, each of topp, spline
and free planned and verified on the closed loop, beside the quintic (closed-loop bisection), the
straight-path bound (toppra) and the free-path OCP optimum (the free OCP's own optimum, open
loop: discretised, about 1 % above the true free-path optimum, so not a bound);
and the data of the phase-plane and torque figures.

Computation only: :mod:`dualarm.study.outputs` renders the tables and writes the files.
Units: s.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dualarm.plan.optimize import optimize
from dualarm.plan.path.toppra_bound import TimeOptimalBound
from dualarm.plan.result import PlanResult
from dualarm.scenario import Scenario, as_array
from dualarm.sim import ClosedLoop, Rollout, simulate
from dualarm.trajectory.timelaw import path_phase

FAST_KINDS = ("topp", "spline", "free")
"""The closed-loop-verified kinds of the second table, in this order."""
FREE_OCP_ACCURACY = (
    "open loop, discretised: about 1 % above the true free-path optimum, not a lower bound"
)
"""What the free OCP's optimum is: an independent OCP finds verified motions 0.7-0.9 % faster."""
STRAIGHT_PATH_KINDS = ("cubic", "quintic", "topp", "spline")
"""Kinds along the straight path: the phase plane ṡ(s) shows them."""


@dataclass(frozen=True, eq=False)
class FastCase:
    """One scenario's fastest kinds: their verified results and rollouts, the quintic, the
    bound (``bound_summary``), and the phase-plane curves (label -> (s, ṡ))."""

    scenario: Scenario
    bound: dict[str, Any]
    quintic: PlanResult
    results: dict[str, PlanResult]
    rollouts: dict[str, Rollout] = field(repr=False)
    phase: dict[str, tuple[np.ndarray, np.ndarray]] = field(repr=False)

    @property
    def fastest(self) -> str:
        """The kind with the shortest verified duration."""
        return min(self.results, key=lambda k: self.results[k].duration)

    @property
    def free_path_ocp_optimum(self) -> float | None:
        """The free OCP's own optimum [s] (open loop, discretised: about 1 % above the true
        free-path optimum, not a bound), when free ran."""
        res = self.results.get("free")
        return None if res is None else float(res.details["free_path_bound"])

    @property
    def free_path_bound(self) -> float | None:
        """The old name of :attr:`free_path_ocp_optimum`, kept for compatibility."""
        return self.free_path_ocp_optimum

    def summary(self) -> dict[str, Any]:
        Tb = float(self.bound["duration"])
        return {
            "scenario": self.scenario.name,
            "straight_path_bound": Tb,
            "free_path_ocp_optimum": self.free_path_ocp_optimum,
            "free_path_bound": self.free_path_ocp_optimum,  # the old name, kept for compatibility
            "quintic_closed_loop": self.quintic.duration,
            "fastest": self.fastest,
            "kinds": {
                k: {
                    **r.to_dict(),
                    "ratio_to_straight_path_bound": r.duration / Tb,
                    "ratio_to_quintic": r.duration / self.quintic.duration,
                    "grasp": self.rollouts[k].grasp_summary(),
                }
                for k, r in self.results.items()
            },
        }


def run_fast_case(
    sc: Scenario,
    kinds: Sequence[str],
    seed: int,
    *,
    closed_loop: ClosedLoop,
    bound: TimeOptimalBound,
    bound_summary: dict[str, Any],
    polynomials: Mapping[str, PlanResult] | None = None,
    progress: Callable[[str], None] | None = None,
) -> FastCase:
    """Plan every kind of ``kinds`` (of FAST_KINDS) with its default method on the closed loop.

    ``polynomials``: closed-loop optima of cubic/quintic already computed (kind -> result),
    drawn in the phase plane; the quintic's bisection is computed when missing.
    """
    cl = closed_loop
    polys = dict(polynomials or {})
    if "quintic" not in polys:
        polys["quintic"] = optimize(sc, "quintic", "bisect", closed_loop=cl)
    results: dict[str, PlanResult] = {}
    for kind in kinds:
        if progress is not None:
            progress(kind)
        results[kind] = optimize(sc, kind, seed=seed, closed_loop=cl)
    rollouts = {k: simulate(sc, r.reference, closed_loop=cl) for k, r in results.items()}
    start, goal = as_array(sc.task.start), as_array(sc.task.goal)
    phase: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for k, r in {**polys, **results}.items():
        if k in STRAIGHT_PATH_KINDS:
            phase[f"{k}, $T_f$ = {r.duration:.4g} s"] = path_phase(r.reference, start, goal)
    phase[f"bound (toppra, open loop), {bound.duration:.4g} s"] = (bound.s_grid, bound.sd)
    return FastCase(sc, bound_summary, polys["quintic"], results, rollouts, phase)
