"""The cases of a sweep: each one a resolved, validated scenario, and its planning.

:func:`resolve_cases` turns a :class:`~dualarm.study.sweep.spec.SweepSpec` into cases before
any work starts: the axis values are written into the base scenario's data and the result goes
through the scenario's own validation (:func:`dualarm.scenario.parse_scenario`), so a bad value
gives the same one-line error as a bad file; then the straight path is checked for reach (as
the planner does first). A case that fails either is *invalid*: its rows carry the reason and
it is never planned. :func:`run_case` plans one case, one :func:`dualarm.plan.optimize` call per
trajectory kind with one :class:`~dualarm.sim.ClosedLoop` built for the case. Every row has a
resume key: a hash of the case's resolved scenario (its frozen canonical text,
:func:`~dualarm.study.sweep.scenario_key.scenario_key_text`) and of the planning. Units: s.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass, field
from typing import Any

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan.optimize import optimize
from dualarm.plan.path.path_checks import check_path, is_rest_to_rest
from dualarm.plan.result import PlanResult
from dualarm.progress import tell
from dualarm.scenario import Scenario, parse_scenario
from dualarm.sim import ClosedLoop
from dualarm.study.sweep.scenario_key import scenario_key_text
from dualarm.study.sweep.spec import PlanSpec, SweepSpec

STATUSES = ("ok", "infeasible", "invalid", "error")
KEY_LENGTH = 20  # hex digits of the sha256 used as a row's resume key


@dataclass(frozen=True)
class Case:
    """One point of the sweep: its number, its axis values, and its scenario (None when the
    values do not make a valid scenario; ``reason`` says why, as do unreachable cases)."""

    index: int
    params: tuple[tuple[str, Any], ...]
    scenario: Scenario | None
    reason: str = ""
    keys: tuple[str, ...] = ()

    @property
    def valid(self) -> bool:
        return not self.reason


@dataclass(frozen=True)
class Row:
    """One case and trajectory kind: the answer or why there is none (README "Sweeps")."""

    key: str
    case: int
    trajectory: str
    method: str
    loop: str
    status: str
    reason: str = ""
    duration: float | None = None
    feasible: bool = False
    binding_kind: str | None = None
    binding_arm: int | None = None
    binding_joint: int | None = None
    binding_time: float | None = None
    binding_value: float | None = None
    binding_limit: float | None = None
    margins: dict[str, float] = field(default_factory=dict)
    evaluations: int = 0
    wall_time: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "margins"}
        for kind in ("joint_angle", "joint_velocity", "torque"):
            d[f"margin_{kind}"] = self.margins.get(kind)
        return d


def row_key(scenario_text: str, plan: PlanSpec, kind: str) -> str:
    """The resume key of one row: a hash of the resolved scenario and the planning."""
    doc = json.dumps({"scenario": scenario_text, **plan.identity(kind)}, sort_keys=True)
    return hashlib.sha256(doc.encode()).hexdigest()[:KEY_LENGTH]


def resolve_case(spec: SweepSpec, index: int, values: tuple[Any, ...]) -> Case:
    """Case ``index`` with axis ``values``: its scenario built and checked (never raises for a
    bad value: the case is then invalid)."""
    params = tuple((a.column, v) for a, v in zip(spec.axes, values, strict=True))
    data = spec.scenario.to_dict()
    for axis, v in zip(spec.axes, values, strict=True):
        axis.apply(data, v)
    try:
        sc = parse_scenario(data, spec.scenario.source)
    except DualArmError as exc:
        text = json.dumps({"base": scenario_key_text(spec.scenario), "params": params}, default=str)
        keys = tuple(row_key(text, spec.plan, k) for k in spec.plan.trajectories)
        return Case(index, params, None, one_line(exc), keys)
    keys = tuple(row_key(scenario_key_text(sc), spec.plan, k) for k in spec.plan.trajectories)
    try:
        _check_reach(sc)
    except InfeasibleError:
        pass  # the planner says so for every kind: left to run_case, as optimize would
    except DualArmError as exc:
        return Case(index, params, sc, one_line(exc), keys)
    return Case(index, params, sc, "", keys)


def resolve_cases(spec: SweepSpec) -> list[Case]:
    """Every case of the spec, in case order."""
    assignments = list(spec.assignments())
    cases = []
    for i, vals in enumerate(assignments):
        cases.append(resolve_case(spec, i, vals))
        tell("checking the cases", i + 1, len(assignments))
    return cases


def _check_reach(sc: Scenario) -> None:
    """The planner's first check (DurationProblem): the start, and for a rest-to-rest task the
    whole straight path, within reach (UnreachableError otherwise)."""
    if is_rest_to_rest(sc):
        check_path(sc)
    else:
        ClosedLoop(sc)


def invalid_rows(case: Case, plan: PlanSpec) -> list[Row]:
    """The rows of an invalid case: status ``invalid`` and the reason, for every kind."""
    return [
        Row(
            key,
            case.index,
            kind,
            plan.method_for(kind),
            plan.loop_for(kind),
            "invalid",
            case.reason,
        )
        for kind, key in zip(plan.trajectories, case.keys, strict=True)
    ]


def run_case(case: Case, plan: PlanSpec) -> list[Row]:
    """Plan one case: one row per kind, whatever happens (never raises for a planning
    failure: the row's status says what went wrong)."""
    if not case.valid or case.scenario is None:
        return invalid_rows(case, plan)
    sc = case.scenario
    try:
        closed_loop = ClosedLoop(sc)
    except Exception as exc:
        status = "invalid" if isinstance(exc, DualArmError) else "error"
        return [
            _failed(case, plan, kind, key, status, exc, 0.0)
            for kind, key in zip(plan.trajectories, case.keys, strict=True)
        ]
    rows = []
    for kind, key in zip(plan.trajectories, case.keys, strict=True):
        t0 = time.perf_counter()
        try:
            res = plan_one(sc, plan, kind, closed_loop)
        except InfeasibleError as exc:
            rows.append(_failed(case, plan, kind, key, "infeasible", exc, t0))
        except DualArmError as exc:
            rows.append(_failed(case, plan, kind, key, "invalid", exc, t0))
        except Exception as exc:
            rows.append(_failed(case, plan, kind, key, "error", exc, t0))
        else:
            rows.append(_row(case, key, res, time.perf_counter() - t0))
    return rows


def plan_one(sc: Scenario, plan: PlanSpec, kind: str, closed_loop: ClosedLoop) -> PlanResult:
    """The one :func:`~dualarm.plan.optimize` call of a case and kind."""
    extra: dict[str, Any] = {"robust": True} if plan.robust else {}
    return optimize(
        sc,
        kind,
        plan.method_for(kind),
        plan.loop_for(kind),
        plan.seed,
        tol=plan.tol,
        closed_loop=closed_loop,
        **extra,
    )


def _row(case: Case, key: str, res: PlanResult, wall: float) -> Row:
    b = res.binding
    return Row(
        key=key,
        case=case.index,
        trajectory=res.trajectory,
        method=res.method,
        loop=res.loop,
        status="ok",
        duration=float(res.duration),
        feasible=bool(res.feasible),
        binding_kind=b.kind if b else None,
        binding_arm=b.arm if b else None,
        binding_joint=b.joint if b else None,
        binding_time=float(b.time) if b else None,
        binding_value=float(b.value) if b else None,
        binding_limit=float(b.limit) if b else None,
        margins={k: float(v) for k, v in res.margins.items()},
        evaluations=int(res.evaluations),
        wall_time=wall,
    )


def _failed(
    case: Case, plan: PlanSpec, kind: str, key: str, status: str, exc: BaseException, t0: float
) -> Row:
    text = one_line(exc)
    if status == "error":
        text = f"{type(exc).__name__}: {text}"
    wall = time.perf_counter() - t0 if t0 else 0.0
    return Row(
        key,
        case.index,
        kind,
        plan.method_for(kind),
        plan.loop_for(kind),
        status,
        text,
        wall_time=wall,
    )


def one_line(exc: BaseException) -> str:
    """An exception's message folded onto one line (as the CLI prints errors)."""
    return " ".join(str(exc).split()) or type(exc).__name__
