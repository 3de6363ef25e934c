"""The ``free`` kind's planner in the registry: the free-path optimal control made executable.

The open-loop minimum-time solution over a free object path comes from
``dualarm.plan.kinds.free.ocp.free_path_trajectory(closed_loop, torque_max, **options)`` (CasADi +
IPOPT; its own module). This adapter turns it into a closed-loop-verified plan with the shared
machinery of :func:`dualarm.plan.kinds.verify.make_executable`: plan at the nominal torque limits
(that duration is the OCP's optimum, ``details["free_path_ocp_optimum"]``: discretised and
backed off, about 1 % above the true free-path optimum, so not a lower bound; the key
``free_path_bound`` holds the same number, kept for compatibility),
simulate on every plant, shrink the limits by the feedback the closed loop adds, re-plan, and
bisect a final time stretch on the closed loop. With ``load_distribution = "optimal"`` the OCP
plans λ per constraint point only to prove that a distribution exists; the closed loop's
controller computes its own (minimax) one. Units: s, N m.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dualarm.errors import DualArmError
from dualarm.plan.kinds.kind_options import kind_options
from dualarm.plan.kinds.verify import check_within_bounds, make_executable
from dualarm.plan.result import PlanResult, verified_result
from dualarm.scenario import Scenario
from dualarm.sim import ClosedLoop
from dualarm.trajectory.polynomial import Trajectory

FREE_PATH_MODULE = "dualarm.plan.kinds.free.ocp"
PROBLEM_OPTIONS = ("intervals", "subpoints", "sin_margin")
"""Options that shape the OCP itself (:class:`~dualarm.plan.kinds.free.ocp.FreePathProblem`)."""


@dataclass(frozen=True)
class FreeOptions:
    """The ``free`` kind's options, each None for the OCP's own default: ``intervals``,
    ``subpoints``, ``sin_margin`` build its problem (:data:`PROBLEM_OPTIONS`), ``smooth``,
    ``check_points``, ``backoffs`` go to every solve
    (:func:`~dualarm.plan.kinds.free.ocp.free_path_trajectory`)."""

    intervals: int | None = None
    subpoints: int | None = None
    sin_margin: float | None = None
    smooth: bool | None = None
    check_points: int | None = None
    backoffs: int | None = None

    def given(self) -> dict[str, Any]:
        """The options set (not None), by name."""
        return {k: v for k, v in vars(self).items() if v is not None}


SETTLE = 2e-4
"""The margin learning's re-plans stop once a plan's duration is within this (relative) of the
previous plan's (:func:`~dualarm.plan.kinds.verify.make_executable`): on ``paper`` plans 3-5
differ by < 4e-5 and the closed-loop stretch of any of them gives the answer to 5e-5 s."""


def _free_path_module() -> Any:
    try:
        return importlib.import_module(FREE_PATH_MODULE)
    except ModuleNotFoundError as exc:
        if exc.name != FREE_PATH_MODULE:
            raise
        raise DualArmError(
            f"the free-path planner is not available (module {FREE_PATH_MODULE} is missing)"
        ) from None


def _info_dict(info: Any) -> dict[str, Any]:
    """The OCP's own report as plain data (a ``to_dict()`` or a mapping), else empty."""
    if hasattr(info, "to_dict"):
        return dict(info.to_dict())
    if isinstance(info, Mapping):
        return dict(info)
    return {}


def plan_free(
    scenario: Scenario,
    kind: str,
    method: str,
    loop: str,
    seed: int,
    *,
    bounds: tuple[float, float],
    tol: float = 1e-6,
    callback: Callable[[Any], None] | None = None,
    closed_loop: ClosedLoop | None = None,
    plants: Sequence[ClosedLoop] | None = None,
    options: Mapping[str, Any] | None = None,
) -> PlanResult:
    """The registry's planner of the ``free`` kind (no seed, ``tol`` or progress ``callback``
    to use); ``options`` (:class:`FreeOptions`) go to the OCP: ``intervals``, ``subpoints``,
    ``sin_margin`` build its problem (once), the others (``smooth``, ``check_points``,
    ``backoffs``) each solve. Every re-plan at reduced limits starts IPOPT
    from the previous solution, and at its factor on the limits (the fine re-check's back-off:
    the overshoot between constraint points hardly changes with the limits)."""
    opts = kind_options(FreeOptions, options, kind).given()
    free_path = _free_path_module()
    t0 = time.perf_counter()
    cl = closed_loop if closed_loop is not None else ClosedLoop(scenario)
    built = {k: opts.pop(k) for k in PROBLEM_OPTIONS if k in opts}
    problem = free_path.FreePathProblem(cl, **built)
    infos: list[Any] = []

    def plan(torque_max: np.ndarray) -> Trajectory:
        warm: Any = infos[-1] if infos else None  # the last solve's info, or None
        scale = {"start_scale": warm.torque_scale} if hasattr(warm, "torque_scale") else {}
        tr, info = free_path.free_path_trajectory(
            cl, torque_max, problem=problem, warm_start=warm, **scale, **opts
        )
        infos.append(info)
        return tr

    ex = make_executable(plan, plants if plants is not None else cl, kind=kind, settle=SETTLE)
    check_within_bounds("free-path", ex.evaluation.duration, bounds)
    details = {
        **ex.to_dict(),
        "free_path_ocp_optimum": ex.open_duration,
        "free_path_bound": ex.open_duration,  # the old name, kept for compatibility
        "ocp": _info_dict(infos[-1]),
    }
    return verified_result(
        scenario.name,
        kind,
        method,
        None,
        ex.evaluation,
        ex.trajectory,
        ex.evaluations,
        time.perf_counter() - t0,
        notes=ex.notes,
        details=details,
        loop_scenario=cl.scenario,
    )
