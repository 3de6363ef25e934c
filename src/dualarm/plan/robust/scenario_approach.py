"""Robust minimum time (the scenario approach): the shortest T_f feasible on all N sampled plants.

The plants are drawn from the scenario's ``[uncertainty]`` set (:mod:`dualarm.plan.robust.plants`);
the controller stays the nominal one. With one decision variable and feasibility monotone in T_f,
the answer T* = max_i T_i* (the largest of the plants' own minima) has a violation probability
V(T*) = P(a fresh plant is infeasible at T*) with

    P(V(T*) > ε) <= (1 - ε)^N,   so   ε = 1 - β^(1/N),   β = 1 - confidence,

and any T >= T* feasible on all N (a GA's answer) is at least as safe. Monotonicity is
checked, not assumed: every plant at T*(1 + 1e-3), the eight hardest (smallest margins at T*)
at T*(1 + 1e-2) and on a coarse scan up to the upper bound, the binding plant just below T*
(the bisection's bracket); failures are reported in the notes and in ``monotone``.

The search (constraint generation): the plants are screened at the nominal optimum, the
hardest few form the *active* set, the inner search (bisection or the GA, on
:class:`RobustProblem`, which maps durations to the worst margins over the active plants)
finds their T, every other plant is checked there, and the worst violators join the set until
none is left. Its answer is feasible on every plant, by a check on every plant, and equals a
bisection over all N plants at a fraction of the rollouts. Units: s.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan.result import RobustSummary
from dualarm.plan.robust.failures import PlantFailures, failures_of
from dualarm.plan.robust.montecarlo import margin_quantiles, monte_carlo
from dualarm.plan.robust.plants import PlantMargins, PlantSet, require_uncertainty
from dualarm.plan.robust.robust_problem import NominalProblem, RobustProblem
from dualarm.plan.search.duration_problem import Evaluation
from dualarm.plan.search.duration_search import bisect
from dualarm.progress import tell

EPSILON_FORMULA = (
    "epsilon = 1 - (1 - confidence)^(1/N): for a scalar decision (T_f) with feasibility monotone "
    "in T_f, P(violation probability > epsilon) <= (1 - epsilon)^N = 1 - confidence"
)
SCREEN = (1.05,)
"""Screening durations, relative to the nominal optimum, evaluated on every plant (one
candidate per plant: a robust answer usually lies a few per cent above the nominal one)."""
INITIAL_ACTIVE = 4
ADD_PER_ROUND = 4
FINE_LADDER = (1e-3,)
"""Every plant is checked at T*(1 + k) for these k, with the answer, in one batch (two
candidates per plant keep both threads busy at the cost of one)."""
COARSE_SCAN = (0.1, 0.3, 1.0)
"""The hardest plants are checked at T*(1 + 1e-2) and at T* + k (upper - T*) for these k."""
SCAN_PLANTS = 8
"""How many plants (smallest margins at the answer) the coarse scan checks."""


Solve = Callable[
    ["RobustProblem", float, float], tuple[Evaluation, int, tuple[Any, ...], tuple[str, ...]]
]
"""An inner search: (problem, lo, hi) -> (best evaluation, evaluations, history, notes)."""


def bisection_solve(tol: float) -> Solve:
    """The inner search by bisection of the bracket it is given, to ``tol`` seconds (the
    robust search checks monotonicity itself)."""

    def solve(rp: RobustProblem, lo: float, hi: float) -> tuple[Any, ...]:
        res = bisect(rp, (lo, hi), tol, check_monotone=False)
        return res.evaluation, res.evaluations, (), res.notes

    return solve


def certified_epsilon(samples: int, confidence: float) -> float:
    """ε = 1 - (1 - confidence)^(1/N): the violation probability certified at ``confidence``."""
    if samples < 1 or not 0.0 < confidence < 1.0:
        raise DualArmError(f"need samples >= 1 and 0 < confidence < 1, got {samples}, {confidence}")
    return -math.expm1(math.log1p(-confidence) / samples)


@dataclass(frozen=True, eq=False)
class RobustSearch:
    """The robust answer and how the search reached it.

    ``at_answer`` holds every plant's margins at the answer and at the fine ladder
    (candidates in the order of ``checked``); ``binding_plant`` the plant with the smallest
    margin at the answer.
    """

    duration: float
    evaluation: Evaluation
    at_answer: PlantMargins = field(repr=False)
    checked: tuple[float, ...]
    binding_plant: int
    active: tuple[int, ...]
    rounds: int
    evaluations: int
    monotone: bool
    notes: tuple[str, ...]
    history: tuple[Any, ...] = field(default=(), repr=False)


def merge(parts: Sequence[PlantMargins]) -> PlantMargins:
    """One :class:`PlantMargins` of the same candidates on the union of the parts' plants,
    ordered by plant index."""
    plants = np.concatenate([p.plants for p in parts])
    order = np.argsort(plants, kind="stable")

    def cat(name: str) -> np.ndarray:
        return np.concatenate([getattr(p, name) for p in parts], axis=1)[:, order]

    reasons: dict[int, str] = {}
    for p in parts:
        reasons.update(p.reasons)
    return PlantMargins(
        plants[order],
        cat("margin"),
        cat("value"),
        cat("times"),
        cat("status"),
        parts[0].limits,
        reasons,
    )


def _screen(
    rp: RobustProblem, nominal: float | None, bounds: tuple[float, float]
) -> tuple[float, float, list[int], list[str]]:
    """Every plant at the screening durations: the bracket (lo, hi) and the first active set
    (the plants with the smallest margins where the bracket's lower end was screened)."""
    lo, hi = bounds
    Ts = [hi] if nominal is None else sorted({min(max(nominal * k, lo), hi) for k in SCREEN})
    pm = rp.evaluate_plants(Ts)
    rp.evaluations += len(Ts)
    all_ok = pm.feasible.all(axis=1)
    assert isinstance(all_ok, np.ndarray)  # (C,): one per screening duration
    notes = []
    col = 0
    for c, T in enumerate(Ts):
        if not all_ok[c]:
            lo, col = T, c
    above = [T for c, T in enumerate(Ts) if all_ok[c] and T > lo]
    if above:
        hi = min(above)
    if any(all_ok[c] for c, T in enumerate(Ts) if T < lo):
        notes.append(
            "screening: feasibility on all plants is not monotone between "
            + ", ".join(f"{T:.6g}" for T in Ts)
            + " s"
        )
    order = np.argsort(pm.worst[col], kind="stable")
    return lo, hi, [int(i) for i in order[:INITIAL_ACTIVE]], notes


def robust_search(
    rp: RobustProblem,
    solve: Solve,
    bounds: tuple[float, float],
    *,
    nominal: float | None,
    exact_minimum: bool = True,
) -> RobustSearch:
    """The shortest duration feasible on every plant of ``rp.plants`` (see the module doc).

    ``solve`` is the inner search on the active plants (bisection or the GA); ``nominal`` the
    nominal optimum the plants are screened at (None: screened at the upper bound);
    ``exact_minimum`` True when ``solve`` returns the bracket's minimum (bisection): the lower
    end then moves up after each round.

    Raises InfeasibleError when some plant is infeasible at the upper bound.
    """
    n = len(rp.plants)
    lo, hi, active, notes = _screen(rp, nominal, bounds)
    rounds, history = 0, ()
    while True:
        rounds += 1
        tell(f"robust search ({n} plants), round", rounds)
        rp.active = sorted(active)
        try:
            ev, _, history, inner_notes = solve(rp, lo, hi)
        except InfeasibleError as exc:
            fails = _failures_at(rp, bounds[1])
            raise InfeasibleError(
                f"robust ({n} plants): {exc}; {fails.describe()}",
                details={
                    "robust_failure": {**fails.to_dict(), "drawn": fails.drawn(rp.plants.values)}
                },
            ) from None
        notes += [m for m in inner_notes if m not in notes]
        T = ev.duration
        ladder = [T, *(T * (1 + k) for k in FINE_LADDER)]
        in_active = set(active)
        rest = [i for i in range(n) if i not in in_active]
        checks = [rp.evaluate_plants(ladder, active)]
        if rest:
            checks.append(rp.evaluate_plants(ladder, rest))
        rp.evaluations += len(ladder)
        at = merge(checks)
        bad = np.flatnonzero(~at.feasible[0])
        if bad.size == 0:
            break
        bad = bad[np.argsort(at.worst[0, bad], kind="stable")]
        new = [int(at.plants[i]) for i in bad if int(at.plants[i]) not in in_active]
        if not new:  # the inner search's answer is feasible on its own plants by construction
            raise DualArmError(f"an active plant is infeasible at the inner answer {T:.8g} s")
        active = sorted(in_active | set(new[:ADD_PER_ROUND]))
        if exact_minimum:
            lo = T
    # every plant at every duration of the fine ladder above the answer
    monotone = _monotone(
        at, ladder[1:], notes, first=1, most=10, fmt=".8g", where=", above the answer,"
    )
    hardest = at.plants[np.argsort(at.worst[0], kind="stable")[:SCAN_PLANTS]]
    monotone &= _coarse_scan(rp, T, bounds[1], [int(i) for i in hardest], notes)
    binding = int(at.plants[int(np.argmin(at.worst[0]))])
    notes.append(
        f"robust over {n} plants: {rounds} round(s), active plants {rp.active}, "
        f"{rp.plants.rollouts} rollouts on the sampled plants"
    )
    return RobustSearch(
        duration=T,
        evaluation=Evaluation(T, at.combined(0)),
        at_answer=at,
        checked=tuple(ladder),
        binding_plant=binding,
        active=tuple(rp.active),
        rounds=rounds,
        evaluations=rp.evaluations,
        monotone=monotone,
        notes=tuple(notes),
        history=history,
    )


def _failures_at(rp: RobustProblem, T: float) -> PlantFailures:
    """Every plant at the longest duration T [s]: which fail, where, whether time helps."""
    pm = rp.evaluate_plants([T])
    rp.evaluations += 1
    return failures_of(pm, T)


def _monotone(
    pm: PlantMargins,
    durations: list[float],
    notes: list[str],
    *,
    first: int = 0,
    most: int | None = None,
    fmt: str = ".6g",
    where: str = " (coarse scan)",
) -> bool:
    """True when every plant of ``pm`` is feasible at each of ``durations`` (candidates
    ``first``, ``first + 1``, ... of ``pm``); a note naming the infeasible plants (at most
    ``most``) for each duration where some are not."""
    ok = True
    for c, d in enumerate(durations, start=first):
        bad = pm.plants[~pm.feasible[c]]
        if bad.size:
            ok = False
            notes.append(
                f"feasibility is not monotone: at {d:{fmt}} s{where} plant(s) "
                f"{', '.join(str(int(i)) for i in bad[:most])} are infeasible"
            )
    return ok


def _coarse_scan(
    rp: RobustProblem, T: float, upper: float, plants: list[int], notes: list[str]
) -> bool:
    """``plants`` (the hardest) up to the upper bound: True when all are feasible."""
    if upper <= T:
        return True
    scan = [T * (1 + 1e-2), *(T + k * (upper - T) for k in COARSE_SCAN)]
    pm = rp.evaluate_plants(scan, plants)
    rp.evaluations += len(scan)
    return _monotone(pm, scan, notes)


def robust_plan(
    problem: NominalProblem,
    solve: Solve,
    bounds: tuple[float, float],
    *,
    tol: float = 1e-6,
    exact_minimum: bool = True,
    plants: PlantSet | None = None,
) -> tuple[RobustSearch, RobustSummary]:
    """The robust plan of ``problem``'s scenario and kind, its certificate and its validation.

    The nominal optimum (bisection on the scenario's own plant) seeds the screening and is
    reported; the N training plants are ``plants`` or the scenario's training stream; the
    answer is then run on the M fresh plants of the validation stream (``validation`` = 0:
    not validated). Raises ScenarioError when the scenario has no [uncertainty] section.
    """
    spec = require_uncertainty(problem.scenario)
    t0 = time.perf_counter()
    pset = plants if plants is not None else PlantSet(problem.scenario)
    try:
        nominal: float | None = bisect(problem, bounds, tol).duration
    except InfeasibleError:
        nominal = None
    rp = RobustProblem(problem, pset)
    search = robust_search(rp, solve, bounds, nominal=nominal, exact_minimum=exact_minimum)
    search_wall = time.perf_counter() - t0
    eps = certified_epsilon(len(pset), spec.confidence)
    notes = list(search.notes)
    validation = None
    if spec.validation > 0:
        mc = monte_carlo(
            problem.scenario,
            problem.trajectory(search.duration),
            spec.validation,
            kind=rp.kind,
            label="validation on fresh plants",
        )
        validation = mc.validation_dict(eps)
        if mc.rate > eps:
            notes.append(
                f"validation: {mc.violations} of {mc.samples} fresh plants violate a limit "
                f"(rate {mc.rate:.4g}), above the certified epsilon {eps:.4g}"
            )
    at = search.at_answer
    b = list(at.plants).index(search.binding_plant)
    m = at.margins(0, b)
    summary = RobustSummary(
        samples=len(pset),
        confidence=spec.confidence,
        epsilon=eps,
        epsilon_formula=EPSILON_FORMULA,
        seed=spec.seed,
        binding_index=search.binding_plant,
        binding_sample=pset.plant(search.binding_plant),
        binding=m.binding if m.completed else None,
        nominal_duration=nominal,
        monotone=search.monotone,
        checked_durations=search.checked,
        active_plants=search.active,
        rounds=search.rounds,
        candidates=search.evaluations,
        rollouts=pset.rollouts,
        search_wall_time=search_wall,
        validation=validation,
        training_quantiles=margin_quantiles(at.by_kind[0]),
        training_margins=at.by_kind[0],
    )
    return dataclasses.replace(search, notes=tuple(notes)), summary
