"""The planning problem: a batch of durations T_f -> objective (eq. 18) and margins (eq. 19).

``loop = "closed"`` (the paper's method): each candidate reference is simulated on the plant
with the controller in the loop, and the controller's torques and the measured joint motion
are checked at every simulation step. ``loop = "open"`` (what the paper calls previous
studies): the torques are the inverse dynamics of the ideal reference. For rest-to-rest
polynomials the open loop is evaluated in closed form along the fixed path
(:class:`~dualarm.plan.search.path_profile.PathProfile`; docs/architecture.md, "The exact
optimum").
Units: s, rad, rad/s, N m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualarm.errors import DualArmError, UnreachableError
from dualarm.plan.path.path_checks import check_path, is_rest_to_rest
from dualarm.plan.search.path_profile import PathProfile
from dualarm.scenario import Scenario
from dualarm.sim import WORKSPACE, ClosedLoop, Margins, margins_of
from dualarm.trajectory.polynomial import check_polynomial_kind, task_trajectory
from dualarm.trajectory.trajectory import Trajectory

LOOPS = ("closed", "open")


@dataclass(frozen=True, eq=False)
class Evaluation:
    """One candidate duration [s] and its constraint margins."""

    duration: float
    margins: Margins

    @property
    def feasible(self) -> bool:
        return self.margins.feasible

    @property
    def violation(self) -> float:
        return self.margins.violation


class DurationProblem:
    """Maps a batch of durations to objective and margins for one scenario and polynomial kind.

    Parameters
    ----------
    loop : "closed" (controller and plant simulated) or "open" (inverse dynamics of the
        reference)
    closed_loop : the scenario's compiled closed loop, when the caller already built it
    """

    def __init__(
        self,
        scenario: Scenario,
        kind: str,
        loop: str = "closed",
        *,
        closed_loop: ClosedLoop | None = None,
    ) -> None:
        check_polynomial_kind(kind)
        if loop not in LOOPS:
            raise DualArmError(f"loop must be one of {', '.join(LOOPS)}, got {loop!r}")
        self.scenario = scenario
        self.kind = kind
        self.loop = loop
        self.evaluations = 0
        if is_rest_to_rest(scenario):
            check_path(scenario)
        self.closed_loop = closed_loop if closed_loop is not None else ClosedLoop(scenario)
        if self.closed_loop.scenario is not scenario:
            raise DualArmError("closed_loop was built for another scenario")
        self.limits = self.closed_loop.model.limits
        self._profile: PathProfile | None = None

    @property
    def profile(self) -> PathProfile:
        """The closed-form open loop (rest-to-rest tasks only)."""
        if self._profile is None:
            if not is_rest_to_rest(self.scenario):
                raise DualArmError(
                    "the closed-form open loop needs a rest-to-rest task "
                    "(zero boundary velocities and accelerations)"
                )
            self._profile = PathProfile(self.closed_loop, self.kind)
        return self._profile

    def trajectory(self, duration: float) -> Trajectory:
        return task_trajectory(self.scenario, self.kind, duration)

    def evaluate(
        self, durations: np.ndarray | list[float], *, stop_on_violation: bool = False
    ) -> list[Evaluation]:
        """Margins of each candidate duration [s]; the closed loop simulates them as one batch.

        With ``stop_on_violation`` an infeasible candidate's simulation stops at its first
        violation (its margins then cover only that far): enough for a feasibility test.
        """
        T = np.atleast_1d(np.asarray(durations, dtype=float))
        if not np.all(np.isfinite(T)) or np.any(T <= 0):
            raise DualArmError(f"durations must be finite and > 0 s, got {T}")
        self.evaluations += len(T)
        if self.loop == "open":
            if is_rest_to_rest(self.scenario) and self.closed_loop.distribution == "min_norm":
                return [Evaluation(float(d), self.profile.margins(float(d))) for d in T]
            return [Evaluation(float(d), self._open_sampled(float(d))) for d in T]
        trajs = [self.trajectory(float(d)) for d in T]
        bm, _ = self.closed_loop.run(trajs, record=False, stop_on_violation=stop_on_violation)
        out = []
        for b, d in enumerate(T):
            st = int(bm.status[b])
            reason = self.closed_loop.status_text(st)
            m = Margins(bm.margin[b], bm.times[b], bm.value[b], self.limits, st, reason)
            out.append(Evaluation(float(d), m))
        return out

    def _open_sampled(self, duration: float) -> Margins:
        tr = self.trajectory(duration)
        t = self.closed_loop.times(tr.t0, tr.breaks[-1])
        z, zd, zdd = tr.evaluate(t)
        try:
            q, qd, tau = self.closed_loop.planned_inverse_dynamics(z, zd, zdd)
        except UnreachableError as exc:
            nan = np.full((3, 6), np.nan)
            return Margins(np.full((3, 6), -np.inf), nan, nan, self.limits, WORKSPACE, str(exc))
        return margins_of(t, q, qd, tau, self.limits)
