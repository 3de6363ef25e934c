"""Robust planning of the closed-loop-verified kinds (topp, spline): a shape learned from the
hardest plants, stretched in time until it holds on all N training plants.

1. **Nominal.** The kind's own plan on the scenario's plant (reported as the nominal T_f).
2. **Shape.** The hardest plants of an independent *shaping* draw (seed stream ``SHAPING`` of
   the [uncertainty] set, ``pool`` plants, default N) are the ones with the smallest margins
   when executing the nominal plan; the kind plans again on the nominal plant plus the
   ``shaping`` hardest (default ``SHAPING_PLANTS``): topp learns its torque margins along s
   from the worst of them (:func:`~dualarm.plan.kinds.topp.topp_kind.topp_plan`), the
   spline's CMA-ES scores each candidate by its worst plant, and both end with the closed-loop
   time-stretch bisection over those plants (:mod:`dualarm.plan.kinds.verify`).
3. **Stretch.** The shape's time stretch is the one decision left: the robust search of
   :func:`~dualarm.plan.robust.scenario_approach.robust_plan` (screening, bisection on the active
   plants, every training plant checked at the answer, constraint generation) finds the shortest
   stretched duration feasible on all N training plants, checks monotonicity there (every plant just
   above the answer, the hardest up to the upper bound, the binding one just below) and
   validates the answer on M fresh plants.

**The certificate.** The shape depends only on the nominal plant and the shaping plants, which
are drawn independently of the N training plants. Given the shape, the decision is the scalar
duration T of its time stretch, and feasibility is monotone in T (checked, as for the
polynomials); the answer T* is the largest of the training plants' own minima. The scalar
scenario bound therefore holds as for cubic and quintic: P(V(T*) > ε) <= (1 - ε)^N, so
ε = 1 - (1 - confidence)^(1/N). Had the shape been learned on the training plants themselves,
the answer would be a function of the K shaping plants and the binding one, and only a
compression bound, C(N, K + 1) (1 - ε)^(N - K - 1) <= 1 - confidence, would hold: ε about 0.14
instead of 0.023 for N = 300, K = 8 at 99.9 %. The nominal plant is a deterministic extra
constraint (the stretch never goes below the shape's own minimum on it), which the bound
allows. Units: s.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan.kinds.kind_options import kind_options, option_names
from dualarm.plan.kinds.planner import Planner
from dualarm.plan.kinds.verify import StretchProblem
from dualarm.plan.result import PlanResult, verified_result
from dualarm.plan.robust.failures import diagnose
from dualarm.plan.robust.plants import SHAPING, PlantSet, require_uncertainty
from dualarm.plan.robust.scenario_approach import EPSILON_FORMULA, bisection_solve, robust_plan
from dualarm.plan.search.duration_search import bisect
from dualarm.scenario import Scenario
from dualarm.sim import ClosedLoop

SHAPING_PLANTS = 8
"""How many of the shaping pool's hardest plants the shape is learned on (with the nominal)."""


@dataclass(frozen=True)
class RobustOptions:
    """The options a robust plan of topp or spline adds to the kind's own: ``shaping``, how
    many of the hardest shaping plants the shape is learned on (0: the nominal plant alone),
    and ``pool``, how many shaping plants are drawn and screened (None: N)."""

    shaping: int = SHAPING_PLANTS
    pool: int | None = None

    def checked(self, kind: str, samples: int) -> tuple[int, int]:
        """(shaping plants, pool size), ``samples`` (N) for the pool when None; DualArmError
        unless shaping >= 0 and pool >= 1."""
        pool = samples if self.pool is None else self.pool
        for name, v, least in (("shaping", self.shaping, 0), ("pool", pool, 1)):
            if v < least:
                raise DualArmError(f"the robust {kind} option {name} must be an integer >= {least}")
        return int(self.shaping), int(pool)


SHAPE_FORMULA = (
    EPSILON_FORMULA + "; the decision is the time stretch of a shape learned on the nominal plant "
    "and on plants drawn independently of the N (the shaping stream), so it holds given the shape"
)


def hardest_plants(margins: np.ndarray, count: int) -> list[int]:
    """The indices of the ``count`` smallest entries of ``margins`` (P,), smallest first
    (ties in index order)."""
    order = np.argsort(np.asarray(margins, dtype=float), kind="stable")
    return [int(i) for i in order[: max(0, int(count))]]


def plan_robust_verified(
    sc: Scenario,
    kind: str,
    method: str,
    loop: str,
    seed: int,
    *,
    planner: Planner,
    robust_options: tuple[tuple[str, Any], ...] = (),
    bounds: tuple[float, float],
    tol: float = 1e-6,
    callback: Callable[[Any], None] | None = None,
    closed_loop: ClosedLoop | None = None,
    plants: PlantSet | None = None,
    options: Mapping[str, Any] | None = None,
) -> PlanResult:
    """The registry's robust planner of topp and spline (see the module docstring).

    ``planner``: the kind's own planner; ``robust_options``: its options for a robust plan
    (the registry binds both, :data:`~dualarm.plan.kinds.registry.KINDS`). ``plants``: the N
    training plants (default the scenario's training stream); ``options``: the kind's own (passed to
    its planner; ``robust_options`` where not given) plus ``shaping`` (how many of the hardest
    shaping plants, default ``SHAPING_PLANTS``; 0: the nominal plant alone) and ``pool`` (how many
    shaping plants are drawn and screened, default N).
    """
    spec = require_uncertainty(sc)
    opts = {**dict(robust_options), **dict(options or {})}
    ro = kind_options(
        RobustOptions, {k: opts.pop(k) for k in option_names(RobustOptions) if k in opts},
        f"robust {kind}",
    )  # fmt: skip
    count, pool_size = ro.checked(kind, len(plants) if plants else spec.samples)
    t0 = time.perf_counter()
    cl = closed_loop if closed_loop is not None else ClosedLoop(sc)

    def plan_on(on: list[ClosedLoop] | None) -> PlanResult:
        return planner(
            sc,
            kind,
            method,
            loop,
            seed,
            bounds=bounds,
            tol=tol,
            callback=callback,
            closed_loop=cl,
            plants=on,
            options=opts,
        )

    nominal = plan_on(None)
    pool = PlantSet(sc, pool_size, stream=SHAPING)
    screen = pool.evaluate([nominal.reference])
    chosen = hardest_plants(screen.worst[0], min(count, len(pool)))
    loops = [cl, *(pool.closed_loops[i] for i in chosen)]
    try:
        shaped = plan_on(loops)
    except InfeasibleError as exc:
        raise _shape_failure(
            sc, kind, nominal, cl, chosen, len(pool), bounds, plants, exc
        ) from None
    problem = StretchProblem(shaped.reference, [cl], kind)
    floor = bisect(problem, bounds, tol).duration  # the shape's own minimum on the nominal plant
    shape_wall = time.perf_counter() - t0
    search, summary = robust_plan(
        problem, bisection_solve(tol), (floor, bounds[1]), tol=tol, plants=plants
    )
    T = search.duration
    summary = dataclasses.replace(
        summary,
        nominal_duration=nominal.duration,
        epsilon_formula=SHAPE_FORMULA,
        search_wall_time=shape_wall + summary.search_wall_time,
    )
    details = {
        **shaped.details,
        "shape_duration": shaped.duration,
        "shape_nominal_duration": floor,
        "robust_stretch": T / shaped.reference.duration,
        "shaping": {
            "stream": "shaping",
            "pool": len(pool),
            "plants": chosen,
            "nominal_margins": [float(screen.worst[0][i]) for i in chosen],
        },
    }
    if "bound_duration" in details:  # the answer's ratio, not the shape's
        details["ratio_to_bound"] = T / details["bound_duration"]
    rollouts = nominal.evaluations + shaped.evaluations + pool.rollouts + problem.evaluations
    res = verified_result(
        sc.name,
        kind,
        method,
        nominal.seed,
        search.evaluation,
        problem.trajectory(T),
        rollouts + summary.rollouts,
        time.perf_counter() - t0,
        notes=shaped.notes + search.notes,
        details=details,
        history=shaped.history,
        loop_scenario=cl.scenario,
    )
    return dataclasses.replace(res, robust=summary)


def _shape_failure(
    sc: Scenario,
    kind: str,
    nominal: PlanResult,
    cl: ClosedLoop,
    chosen: list[int],
    pool: int,
    bounds: tuple[float, float],
    plants: PlantSet | None,
    exc: InfeasibleError,
) -> InfeasibleError:
    """The error of a shape that could not be planned: the kind's reason, the shaping plants it
    was planned on, and the training plants that fail with the nominal plan stretched to the
    longest duration (how many, where, whether any duration helps)."""
    training = plants if plants is not None else PlantSet(sc)
    stretched = StretchProblem(nominal.reference, [cl], kind).trajectory(bounds[1])
    fails = diagnose(training, stretched, bounds[1])
    shown = ", ".join(map(str, chosen))
    return InfeasibleError(
        f"robust {kind} ({len(training)} plants): no shape on the nominal plant and the "
        f"{len(chosen)} hardest of {pool} shaping plants ({shown}): {exc}; with the nominal "
        f"{kind} stretched: {fails.describe()}",
        details={
            "robust_failure": {
                **fails.to_dict(),
                "drawn": fails.drawn(training.values),
                "stage": "shape",
                "reason": str(exc),
                "shaping_plants": chosen,
                "reference": f"the nominal {kind} plan stretched to the longest duration",
            }
        },
    )
