"""``optimize``: the shortest feasible motion time T_f (eq. 18) under eq. 19, for any trajectory
kind; the kind's planner comes from the registry (:mod:`dualarm.plan.kinds.registry`). With
``robust``, the shortest T_f feasible on every plant sampled from the scenario's [uncertainty] set
(the kind's robust planner; :mod:`dualarm.plan.robust.scenario_approach`). Units: s."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from dualarm.errors import DualArmError
from dualarm.names import KindName, Loop, Method
from dualarm.plan.kinds.cubic_quintic import METHODS, ga_options
from dualarm.plan.kinds.planner import Planner
from dualarm.plan.kinds.registry import Kind, get_kind
from dualarm.plan.noise_note import noise_notes
from dualarm.plan.result import PlanResult
from dualarm.plan.robust.plants import PlantSet, require_uncertainty
from dualarm.plan.search.search_preflight import check_seed
from dualarm.scenario import Scenario, as_scenario
from dualarm.sim import ClosedLoop, Measures, shared_loop, simulate
from dualarm.trajectory.polynomial import task_trajectory
from dualarm.trajectory.timelaw import time_scaled
from dualarm.trajectory.trajectory import Trajectory

__all__ = ["METHODS", "ga_options", "optimize"]


def optimize(
    scenario: Scenario | str,
    trajectory: KindName | str = KindName.QUINTIC,
    method: Method | str | None = None,
    loop: Loop | str | None = None,
    seed: int = 0,
    *,
    bounds: tuple[float, float] | None = None,
    tol: float = 1e-6,
    callback: Callable[[Any], None] | None = None,
    closed_loop: ClosedLoop | None = None,
    plants: PlantSet | Sequence[ClosedLoop] | None = None,
    options: Mapping[str, Any] | None = None,
    robust: bool = False,
) -> PlanResult:
    """Shortest feasible duration of the scenario's task with a ``trajectory`` kind.

    Parameters
    ----------
    trajectory : a kind of :mod:`dualarm.plan.kinds.registry`: cubic, quintic, topp, spline, free
        (a :class:`~dualarm.names.KindName` or its text; likewise ``method`` and
        ``loop``, :class:`~dualarm.names.Method` and ``Loop``; the result carries
        the plain text)
    method : None for the kind's own default; cubic/quintic: "ga" (default; the paper's
        genetic algorithm, MATLAB ga semantics), "bisect" (to ``tol`` seconds) or "exact" (the
        open-loop optimum in closed form); topp: "lp"; spline: "cmaes"; free: "ocp"
    loop : "closed" (controller in the loop; the default, and the only loop of topp, spline
        and free) or "open" (inverse dynamics of the reference; the only loop of exact)
    seed : seeds the GA and the spline's CMA-ES (the plant's noise has its own seed)
    scenario : a :class:`Scenario`, a built-in name or a TOML path
    bounds : search interval [s]; default the scenario's optimizer.duration_bounds
    callback : progress: called with the statistics of each GA / CMA-ES generation, or the
        :class:`BisectRound` of each bisection round
    closed_loop : the scenario's :class:`~dualarm.sim.ClosedLoop` when the caller already
        built it (docs/architecture.md: build it once, pass it down)
    plants : topp, spline and free only: the closed loops of plant variants to verify on (all
        must share the controller's model and the task); default the scenario's own. With
        ``robust``: the training plants (a :class:`~dualarm.plan.robust.plants.PlantSet`); default
        the N drawn from the scenario's [uncertainty] set
    options : the kind's own settings, e.g. ``{"budget": 500}`` for spline (see each kind's
        planner in :mod:`dualarm.plan.kinds.registry`); unknown keys are bad input
    robust : feasible on all N plants sampled from the scenario's [uncertainty] set, certified
        and validated (``PlanResult.robust``); closed loop only, not the exact method

    Raises
    ------
    DualArmError : bad input (exit code 2), checked before any search starts: unknown kind,
        a method or loop the kind does not have, seed, bounds
        (:mod:`dualarm.plan.search.search_preflight`), robust with the open loop, the exact method
        or a kind without a robust planner;
    ScenarioError : ``robust`` on a scenario without [uncertainty] (exit code 2);
    InfeasibleError : no duration in the bounds is feasible (exit code 1 on the CLI)
    """
    sc = as_scenario(scenario)
    seed = check_seed(seed)
    kind = get_kind(trajectory)
    method = kind.check_method(method)
    loop, lo, hi = _checked(
        sc, kind, method, None if loop is None else str(loop), bounds, closed_loop
    )
    if robust:
        planner = _robust_planner(sc, kind, method, loop, plants)
    else:
        planner = kind.planner
        if isinstance(plants, PlantSet):
            plants = plants.closed_loops
    result = planner(
        sc,
        str(kind.name),
        method,
        loop,
        seed,
        bounds=(lo, hi),
        tol=tol,
        callback=callback,
        closed_loop=closed_loop,
        plants=plants,
        options=options,
    )
    return dataclasses.replace(
        result,
        notes=result.notes + noise_notes(sc, result.loop, robust),
        load_distribution=sc.controller.load_distribution,
        measures=answer_measures(sc, result, closed_loop),
    )


def answer_measures(sc: Scenario, result: PlanResult, closed_loop: ClosedLoop | None) -> Measures:
    """Time, energy, losses and jerk of the answer run once on the scenario's closed loop
    (:mod:`dualarm.sim.measures`), whatever loop planned it: the caller's ``closed_loop``, else
    the cached loop (:func:`dualarm.sim.shared_loop`) of the scenario the answer was planned with."""
    cl = closed_loop or shared_loop(result.loop_scenario or sc)
    return simulate(sc, result.reference, closed_loop=cl).measures


def _checked(
    sc: Scenario,
    kind: Kind,
    method: str,
    loop: str | None,
    bounds: tuple[float, float] | None,
    closed_loop: ClosedLoop | None,
) -> tuple[str, float, float]:
    """The loop (the method's or the kind's default when None) and the bounds, checked."""
    if loop is None:
        loop = Loop.OPEN if method == Method.EXACT else kind.loops[0]
    if loop not in kind.loops:
        raise DualArmError(
            f"loop {loop!r} is not one of the {kind.name} kind's loops ({', '.join(kind.loops)})"
        )
    lo, hi = bounds if bounds is not None else sc.optimizer.duration_bounds
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise DualArmError(f"duration bounds must satisfy 0 < lower < upper, got [{lo}, {hi}]")
    if closed_loop is not None and closed_loop.scenario is not sc:
        raise DualArmError("closed_loop was built for another scenario")
    return str(loop), float(lo), float(hi)


def _robust_planner(sc: Scenario, kind: Kind, method: str, loop: str, plants: object) -> Planner:
    """The kind's robust planner, after checking that a robust plan can be made: the closed
    loop, not the exact method, training plants as a PlantSet, an [uncertainty] section."""
    if method == Method.EXACT or loop != Loop.CLOSED:
        raise DualArmError(
            "robust planning runs the closed loop on sampled plants: the exact method and the "
            "open loop use the controller's model only; use --method bisect or ga"
        )
    if plants is not None and not isinstance(plants, PlantSet):
        raise DualArmError("robust planning takes its training plants as a PlantSet")
    planner = kind.load_robust_planner()
    require_uncertainty(sc)
    return planner


def reference_for(
    scenario: Scenario,
    kind: str,
    duration: float,
    *,
    seed: int = 0,
    closed_loop: ClosedLoop | None = None,
) -> Trajectory:
    """The ``kind``'s reference lasting ``duration`` [s] (:mod:`dualarm.plan.kinds.registry`: for
    topp, spline and free the optimised one, stretched in time)."""
    k = get_kind(kind)
    if k.polynomial:
        return task_trajectory(scenario, kind, duration)
    res = optimize(scenario, kind, seed=seed, closed_loop=closed_loop)
    return time_scaled(res.reference, duration)
