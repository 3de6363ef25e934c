"""Sweep specifications (README "Sweeps"): a base scenario, the planning, and axes whose product
is the set of cases.

A spec is a TOML file::

    scenario = "paper"          # built-in name, or a path (relative to the spec's folder)
    [plan]
    trajectories = ["cubic", "quintic"]
    method = "exact"            # ga | bisect | exact
    loop = "open"               # closed | open (default: open for exact, closed otherwise)
    robust = false
    seed = 0                    # the GA's seed (the same for every case)
    tol = 1e-6                  # bisection tolerance [s]
    [[axes]]
    key = "object.mass"
    values = [1.0, 2.5, 5.0]
    [[axes]]
    key = "task.goal"
    index = 0
    linspace = [1.1, 1.4, 4]    # start, stop, count; logspace: the same, geometric spacing
    [run]                       # optional
    chunk_size = 0              # cases per Dask task (0: chosen from the number of workers)
    retries = 3                 # retries of a task that fails (a lost worker is retried too)
    [output]                    # optional
    figures = true

Axis keys and values: :mod:`dualarm.study.sweep.axes` (``arms.torque_max`` sets both arms,
``arms[1].torque_max`` only arm 2). Cases are the product of the axes, the last varying fastest.

A mistake in the spec itself (unknown key, empty axis, a value of the wrong type or length, an
unknown plan option) is a :class:`~dualarm.errors.ScenarioError` naming the spec file and the
key, raised before any work starts; a value of the right type that makes a bad scenario (a mass
<= 0, an unreachable goal) is not: that case becomes a row with status ``invalid``
(:mod:`dualarm.study.sweep.cases`). Units: those of the scenario (SI).
"""

from __future__ import annotations

import dataclasses
import inspect
import itertools
import math
import tomllib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dualarm.errors import ScenarioError
from dualarm.plan.optimize import METHODS, optimize
from dualarm.plan.search.duration_problem import LOOPS
from dualarm.scenario import BUILTIN_SCENARIOS, Scenario, load_scenario
from dualarm.schema import check_keys, check_table, convert_value, field_meta, is_number
from dualarm.study.sweep.axes import Axis, check_overlaps, parse_axis
from dualarm.trajectory import POLYNOMIAL_KINDS

TOP_KEYS = ("scenario", "plan", "axes", "run", "output")
PLAN_KEYS = ("trajectories", "method", "loop", "robust", "seed", "tol")
RUN_KEYS = ("chunk_size", "retries")
OUTPUT_KEYS = ("figures",)


@dataclass(frozen=True)
class PlanSpec:
    """How every case is planned: one :func:`dualarm.plan.optimize` call per trajectory kind."""

    trajectories: tuple[str, ...] = ("cubic", "quintic")
    method: str = "exact"
    loop: str = "open"
    robust: bool = False
    seed: int = 0
    tol: float = 1e-6

    def method_for(self, kind: str) -> str:
        """The method planning ``kind``: ``method`` for cubic and quintic, the kind's own for
        topp (lp), spline (cmaes) and free (ocp)."""
        if kind in POLYNOMIAL_KINDS:
            return self.method
        from dualarm.plan.kinds.registry import get_kind

        return get_kind(kind).default_method

    def loop_for(self, kind: str) -> str:
        """``loop`` for cubic and quintic; topp, spline and free are always closed-loop."""
        return self.loop if kind in POLYNOMIAL_KINDS else "closed"

    def identity(self, kind: str) -> dict[str, Any]:
        """What decides the answer for one kind (part of a row's resume key): the seed only
        for the GA and CMA-ES, the tolerance only for bisection."""
        method = self.method_for(kind)
        return {
            "trajectory": kind,
            "method": method,
            "loop": self.loop_for(kind),
            "robust": self.robust,
            "seed": self.seed if method in ("ga", "cmaes") else None,
            "tol": self.tol if method == "bisect" else None,
        }

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, validated sweep: the base scenario, the planning and the axes."""

    scenario: Scenario
    plan: PlanSpec
    axes: tuple[Axis, ...]
    source: str = ""
    chunk_size: int = 0
    retries: int = 3
    figures: bool = True

    @property
    def n_cases(self) -> int:
        return math.prod(len(a.values) for a in self.axes)

    @property
    def columns(self) -> tuple[str, ...]:
        return tuple(a.column for a in self.axes)

    def assignments(self) -> Iterator[tuple[Any, ...]]:
        """The axis values of each case, in case order (the last axis varies fastest)."""
        return itertools.product(*(a.values for a in self.axes))

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario.name,
            "source": self.source,
            "plan": self.plan.to_dict(),
            "axes": [{"key": a.key, "index": a.index, "values": list(a.values)} for a in self.axes],
            "cases": self.n_cases,
            "chunk_size": self.chunk_size,
            "retries": self.retries,
            "figures": self.figures,
        }


def load_sweep_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep spec file (ScenarioError naming the file and the key)."""
    p = Path(path)
    src = str(p)
    if p.is_dir():
        raise ScenarioError(src, "", "is a directory, not a sweep spec file (TOML)")
    if not p.is_file():
        raise ScenarioError(src, "", "no such sweep spec file")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(src, "", f"cannot read file: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(src, "", f"invalid TOML: {exc}") from None
    return parse_sweep_spec(data, src, p.parent)


def parse_sweep_spec(
    data: dict[str, Any], source: str = "", base_dir: str | Path = "."
) -> SweepSpec:
    """Validate parsed spec data; a scenario path is taken relative to ``base_dir``."""
    check_keys(data, TOP_KEYS, source, "")
    ref = data.get("scenario", "paper")
    if not isinstance(ref, str) or not ref:
        raise ScenarioError(source, "scenario", f"expected a scenario name or path, got {ref!r}")
    if ref not in BUILTIN_SCENARIOS and not Path(ref).is_absolute():
        ref = str(Path(base_dir) / ref)
    base = load_scenario(ref)
    plan = _parse_plan(_table(data, "plan", source), source)
    raw_axes = data.get("axes")
    if not isinstance(raw_axes, list) or not raw_axes:
        raise ScenarioError(source, "axes", "a sweep needs at least one [[axes]] table")
    axes = tuple(parse_axis(a, source, f"axes[{i}]") for i, a in enumerate(raw_axes))
    check_overlaps(axes, source)
    run = _table(data, "run", source)
    check_keys(run, RUN_KEYS, source, "run")
    output = _table(data, "output", source)
    check_keys(output, OUTPUT_KEYS, source, "output")
    return SweepSpec(
        scenario=base,
        plan=plan,
        axes=axes,
        source=source,
        chunk_size=_int(run.get("chunk_size", 0), source, "run.chunk_size"),
        retries=_int(run.get("retries", 3), source, "run.retries"),
        figures=_bool(output.get("figures", True), source, "output.figures"),
    )


def robust_supported() -> bool:
    """True when the installed planner takes ``robust=`` (README "Robust planning")."""
    return "robust" in inspect.signature(optimize).parameters


# ---- pieces (the checks of dualarm.schema) ------------------------------------------------------
_COUNT, _BOOL = field_meta("int", check=">=0"), field_meta("bool")


def _table(data: dict[str, Any], name: str, src: str) -> dict[str, Any]:
    return check_table(data.get(name, {}), src, name, f"[{name}]")


def _int(v: Any, src: str, key: str) -> int:
    """An integer >= 0."""
    return convert_value(v, _COUNT, src, key)


def _bool(v: Any, src: str, key: str) -> bool:
    return convert_value(v, _BOOL, src, key)


def _parse_plan(t: dict[str, Any], src: str) -> PlanSpec:
    check_keys(t, PLAN_KEYS, src, "plan")
    kinds = t.get("trajectories", ["cubic", "quintic"])
    if isinstance(kinds, str):
        kinds = [kinds]
    if not isinstance(kinds, list) or not kinds or not all(isinstance(k, str) for k in kinds):
        raise ScenarioError(src, "plan.trajectories", f"expected a list of kinds, got {kinds!r}")
    from dualarm.plan.kinds.registry import KINDS

    for k in kinds:
        if k not in KINDS:
            raise ScenarioError(
                src, "plan.trajectories", f"must be among {', '.join(KINDS)}, got {k!r}"
            )
    if len(set(kinds)) != len(kinds):
        raise ScenarioError(src, "plan.trajectories", f"a kind appears twice in {kinds}")
    method = t.get("method", "exact")
    if method not in METHODS:
        raise ScenarioError(
            src, "plan.method", f"must be one of {', '.join(METHODS)}, got {method!r}"
        )
    loop = t.get("loop", "open" if method == "exact" else "closed")
    if loop not in LOOPS:
        raise ScenarioError(src, "plan.loop", f"must be one of {', '.join(LOOPS)}, got {loop!r}")
    if method == "exact" and loop != "open":
        raise ScenarioError(
            src, "plan.loop", "the exact method is the open-loop optimum: use loop 'open'"
        )
    robust = _bool(t.get("robust", False), src, "plan.robust")
    if robust and not robust_supported():
        raise ScenarioError(
            src,
            "plan.robust",
            "robust sweeps need robust planning, which this installation of dualarm lacks",
        )
    seed = _int(t.get("seed", 0), src, "plan.seed")
    tol = t.get("tol", 1e-6)
    if not is_number(tol) or not 0 < tol < 1:
        raise ScenarioError(src, "plan.tol", f"expected a number in (0, 1) s, got {tol!r}")
    return PlanSpec(tuple(kinds), method, loop, robust, seed, float(tol))
