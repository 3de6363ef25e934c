"""The registry of trajectory kinds: every place that accepts ``--trajectory`` reads it here.

One :class:`Kind` per trajectory kind (docs/architecture.md, "How to add a trajectory kind"):
its methods and default method, how it plans (``optimize``) and how it builds a reference for a
given duration (``simulate -T``, ``animate -T``). The registry holds each kind's planner
itself (every solver it needs, CasADi's for the free kind included, is a dependency).

| kind | methods (default first) | what (its planner, in this package) |
|---|---|---|
| cubic, quintic | ga, bisect, exact | the paper's polynomials (eq. 14-17), ``cubic_quintic`` |
| topp | lp | time-optimal along the path, smoothed and made trackable, ``topp/`` |
| spline | cmaes | a B-spline time law s(t) searched by CMA-ES on the closed loop, ``spline`` |
| free | ocp | the path itself free: optimal control, ``free/`` |

A reference *for a given duration* T is the kind's shape time-scaled to T: the polynomial of
duration T for cubic/quintic; for topp, spline and free the optimised (closed-loop-verified)
reference stretched in time to T (exact for a piecewise polynomial: the spline's time law
s(t/T) keeps its optimised control points), so ``simulate -t topp -T T`` first plans.

Every planner is a :class:`~dualarm.plan.kinds.planner.Planner`: it returns a
:class:`~dualarm.plan.result.PlanResult` and takes exactly
``(scenario, kind, method, loop, seed, *, bounds, tol, callback, closed_loop, plants, options)``
(a misspelt keyword is a TypeError); ``plants`` (closed loops of plant variants sharing the
controller's model) is used by the closed-loop-verified kinds topp, spline and free, and
``options`` is the kind's options dataclass as a mapping (:mod:`dualarm.plan.kinds.kind_options`).
The names of kinds, methods and loops are the string enums of :mod:`dualarm.names`;
the registry's keys, and what it hands out, are their plain text.

A kind with a ``robust`` planner (same arguments, ``plants`` a
:class:`~dualarm.plan.robust.plants.PlantSet` of training plants or None) answers
``optimize(..., robust=True)``: the shortest T_f feasible on all N plants sampled from the
scenario's [uncertainty] set, with its certificate and validation (``PlanResult.robust``).
``robust_options`` are the kind's own settings for it: topp's ṡ² spline gets 320 knot
intervals on 2001 grid points, fine enough to learn the short torque kick of an initial grasp
error near s = 0 (with 40 intervals the margin it learns there spans the first interval, 2.5 %
of the path, and the robust topp on ``uncertain`` comes out 1.6 x slower); the spline learns
from 3 shaping plants (each costs a rollout per CMA-ES candidate).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Any

from dualarm.errors import DualArmError
from dualarm.names import KindName, Loop, Method
from dualarm.plan.kinds.cubic_quintic import plan_polynomial, plan_polynomial_robust
from dualarm.plan.kinds.free.free_kind import plan_free
from dualarm.plan.kinds.planner import Planner
from dualarm.plan.kinds.robust_kinds import plan_robust_verified
from dualarm.plan.kinds.spline import plan_spline
from dualarm.plan.kinds.topp.topp_kind import plan_topp

__all__ = [
    "KINDS",
    "METHOD_LABELS",
    "Kind",
    "KindName",
    "Loop",
    "Method",
    "Planner",
    "get_kind",
    "kind_names",
]


@dataclass(frozen=True)
class Kind:
    """One trajectory kind: ``methods`` (the first is the default), ``loops`` it plans in (the
    first is the default where the method does not decide), the ``planner``,
    ``robust``, the robust planner (None: the kind has none), and
    ``robust_options``, the kind's options a robust plan uses unless the caller sets them."""

    name: KindName
    methods: tuple[Method, ...]
    summary: str
    planner: Planner
    loops: tuple[Loop, ...] = (Loop.CLOSED,)
    seeded: bool = False
    polynomial: bool = False
    robust: Planner | None = None
    robust_options: tuple[tuple[str, Any], ...] = ()

    @property
    def default_method(self) -> str:
        return str(self.methods[0])

    def check_method(self, method: str | None) -> str:
        """``method`` (None: the default) when this kind has it; DualArmError naming both."""
        m = self.default_method if method is None else str(method)
        if m not in self.methods:
            raise DualArmError(
                f"method {m!r} is not one of the {self.name} kind's methods "
                f"({', '.join(self.methods)})"
            )
        return m

    def load_robust_planner(self) -> Planner:
        """The robust planner; DualArmError (bad input) when this kind has none."""
        if self.robust is None:
            have = ", ".join(k for k, v in KINDS.items() if v.robust is not None)
            raise DualArmError(f"the {self.name} kind has no robust planner (robust kinds: {have})")
        return self.robust


_POLY = plan_polynomial
_POLY_ROBUST = plan_polynomial_robust
_POLY_METHODS = (Method.GA, Method.BISECT, Method.EXACT)
_BOTH_LOOPS = (Loop.CLOSED, Loop.OPEN)
_TOPP_ROBUST = (("intervals", 320), ("grid", 2001))
_SPLINE_ROBUST = (("shaping", 3),)
_KINDS = (
    Kind(
        KindName.CUBIC, _POLY_METHODS, "the paper's cubic (eq. 14-15)", _POLY,
        loops=_BOTH_LOOPS, seeded=True, polynomial=True, robust=_POLY_ROBUST,
    ),
    Kind(
        KindName.QUINTIC, _POLY_METHODS, "the paper's quintic (eq. 16-17)", _POLY,
        loops=_BOTH_LOOPS, seeded=True, polynomial=True, robust=_POLY_ROBUST,
    ),
    Kind(
        KindName.TOPP, (Method.LP,), "time-optimal along the straight path, smoothed, margins "
        "learned from the closed loop", plan_topp,
        robust=partial(plan_robust_verified, planner=plan_topp, robust_options=_TOPP_ROBUST),
        robust_options=_TOPP_ROBUST,
    ),
    Kind(
        KindName.SPLINE, (Method.CMAES,), "B-spline time law along the straight path, CMA-ES on "
        "the closed loop", plan_spline, seeded=True,
        robust=partial(plan_robust_verified, planner=plan_spline, robust_options=_SPLINE_ROBUST),
        robust_options=_SPLINE_ROBUST,
    ),
    Kind(
        KindName.FREE, (Method.OCP,), "free path: minimum-time optimal control, made executable "
        "on the closed loop", plan_free,
    ),
)  # fmt: skip
KINDS: dict[str, Kind] = {str(k.name): k for k in _KINDS}
"""Every trajectory kind, by name."""


METHOD_LABELS = {"ga": "GA", "bisect": "bisection", "exact": "exact", "lp": "LP", "cmaes": "CMA-ES"}
"""How reports name the methods."""


def kind_names() -> tuple[str, ...]:
    return tuple(KINDS)


def get_kind(name: str) -> Kind:
    """The kind called ``name``; DualArmError (bad input) naming the known ones."""
    try:
        return KINDS[name]
    except (KeyError, TypeError):
        raise DualArmError(
            f"trajectory kind must be one of {', '.join(KINDS)}, got {name!r}"
        ) from None
