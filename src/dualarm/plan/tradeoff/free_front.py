"""The free kind's trade-off front: the fixed-duration OCP with the objective as its cost.

T* is the free kind's own closed-loop answer (the minimum-time OCP made executable by
:func:`dualarm.plan.kinds.verify.make_executable`, with the same built NLP). At each duration
T >= T* the OCP with T fixed minimises the objective on the controller's model
(:class:`dualarm.plan.kinds.free.ocp_fixed.FixedDurationOCP`) under the torque limits the
closed loop taught at T* (the feedback it adds taken off); its answer is run on the closed
loop and, while a torque margin of eq. 19 is negative, re-solved with those limits shrunk by
the measured excess (``REPLANS`` times at most). The naive alternative, the time-optimal
motion stretched to T, is always a candidate, so the saving is never negative; the front's
answer is the feasible candidate with the smaller measure on the closed loop
(:mod:`dualarm.sim.measures`). Each duration's OCP starts from the previous one's answer
(stretched), the first from the stretched time-optimal motion. Units: s, N m.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np

from dualarm.errors import UnreachableError
from dualarm.plan.kinds.free.ocp import free_path_trajectory
from dualarm.plan.kinds.free.ocp_fixed import FixedDurationOCP
from dualarm.plan.kinds.free.ocp_problem import FreePathProblem
from dualarm.plan.kinds.verify import SAFETY, make_executable
from dualarm.plan.tradeoff.fixed_duration import FixedDuration, Scored
from dualarm.plan.tradeoff.front_data import Front, FrontPoint, sweep_durations
from dualarm.plan.tradeoff.pareto import nondominated
from dualarm.progress import tell
from dualarm.scenario import Scenario
from dualarm.sim import ClosedLoop
from dualarm.trajectory.timelaw import time_scaled
from dualarm.trajectory.trajectory import Trajectory

INTERVALS = 40
"""N of the front's OCP (the free kind's own default is 100)."""
REPLANS = 3
"""Re-solves at one duration after a closed-loop torque violation."""
TORQUE_ROW = 2
"""The torque row of :class:`~dualarm.sim.Margins` (``CONSTRAINTS``)."""


def _shrunk(limits: np.ndarray, tmax: np.ndarray, run: Scored) -> np.ndarray | None:
    """The limits of the next re-solve after the closed-loop ``run`` of a plan made under
    ``limits``: each joint's peak beyond its planned limit taken off (as make_executable does);
    None when the violation is not (only) a torque one."""
    m = run.margin
    if m is None or np.any(np.delete(m, TORQUE_ROW, axis=0) < 0):
        return None
    peak = (1.0 - m[TORQUE_ROW]) * tmax
    return np.minimum(limits, tmax - (peak - limits) - SAFETY * tmax)


def _ocp_candidate(
    ocp: FixedDurationOCP,
    fixed: FixedDuration,
    T: float,
    limits: np.ndarray,
    x0: np.ndarray,
) -> tuple[Scored | None, np.ndarray | None]:
    """The OCP's motion of duration T, re-solved under shrunk limits until the closed loop
    runs it within eq. 19: (its run, its decision vector), or (the last infeasible run, None)
    when none is feasible (or (None, None) when IPOPT found nothing)."""
    tmax = fixed.loop.model.limits.tau_max
    last: Scored | None = None
    for _ in range(REPLANS + 1):
        sol, _ = ocp.solve(T, limits, x0)
        if not sol.success and not sol.status.startswith("Solved_To_Acceptable"):
            return last, None
        try:
            last = fixed.run([sol.trajectory("free")])[0]
        except UnreachableError:  # between the constraint points a wrist left its reach
            return last, None
        if last.feasible:
            return last, sol.x
        new = _shrunk(limits, tmax, last)
        if new is None:
            break
        limits, x0 = new, sol.x
    return last, None


def free_front(
    scenario: Scenario,
    objective: str,
    *,
    durations: Sequence[float] | None,
    span: tuple[float, float, int] | None,
    seed: int,
    closed_loop: ClosedLoop,
    callback: Callable[[FrontPoint], None] | None = None,
    intervals: int = INTERVALS,
) -> Front:
    """The free kind's front of ``objective`` against the duration (module docstring)."""
    t0 = time.perf_counter()
    loop = closed_loop
    problem = FreePathProblem(loop, intervals)
    infos: list = []

    def plan(torque_max: np.ndarray) -> Trajectory:
        tr, info = free_path_trajectory(
            loop, torque_max, problem=problem, warm_start=infos[-1] if infos else None
        )
        infos.append(info)
        return tr

    ex = make_executable(plan, loop, kind="free")
    T_star = ex.evaluation.duration
    learned = np.asarray(ex.history[-1]["torque_limits"], dtype=float)
    ocp = FixedDurationOCP(problem, objective)
    Ts = sweep_durations(T_star, durations, span)
    points: list[FrontPoint] = []
    x_prev: np.ndarray | None = None
    for k, T in enumerate(Ts):
        tell(f"free {objective} front: duration", k + 1, len(Ts))
        fixed = FixedDuration(scenario, loop, objective, float(T))
        naive_tr = time_scaled(ex.trajectory, float(T))
        naive = fixed.run([naive_tr])[0]
        x0 = ocp.initial_guess(naive_tr, float(T)) if x_prev is None else x_prev.copy()
        x0[0] = float(T)
        cand, x_ok = _ocp_candidate(ocp, fixed, float(T), learned.copy(), x0)
        if x_ok is not None:
            x_prev = x_ok
        J0 = naive.measures.value(objective)
        best, method = (naive, "stretched") if naive.feasible else (None, "stretched")
        if cand is not None and cand.feasible:
            J = cand.measures.value(objective)
            if best is None or J < best.measures.value(objective):
                best, method = cand, "ocp"
        if best is not None:
            J = best.measures.value(objective)
            saving = max(0.0, (J0 - J) / J0) if naive.feasible and J0 > 0 else float("nan")
        else:
            J, saving = float("nan"), float("nan")
        p = FrontPoint(
            duration=float(T),
            objective=objective,
            value=J,
            measures=best.measures if best else None,
            naive=naive.measures,
            feasible=best is not None,
            saving_vs_stretched=saving,
            method=method,
            min_margin=best.min_margin if best else naive.min_margin,
            rollouts=fixed.rollouts,
        )
        points.append(p)
        if callback is not None:
            callback(p)
    dom = ~nondominated(np.array([[p.duration, p.value] for p in points]))
    import dataclasses

    points = [dataclasses.replace(p, dominated=bool(d)) for p, d in zip(points, dom, strict=True)]
    spent = sum(p.rollouts for p in points)
    return Front(
        scenario.name, "free", objective, T_star, tuple(points), int(ex.evaluations),
        int(ex.evaluations) + spent, time.perf_counter() - t0, int(seed),
        extra={"intervals": int(intervals), "free_path_bound": ex.open_duration},
    )  # fmt: skip
