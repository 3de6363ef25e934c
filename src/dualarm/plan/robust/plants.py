"""Sampled plants: N variants of one scenario's robot, drawn from its ``[uncertainty]`` section.

A variant is the same scenario with other ``[plant]`` values, so its :class:`ClosedLoop` runs the
nominal controller (its model is the scenario's) on a perturbed plant: what a robust plan must
survive. :class:`PlantSet` holds the variants, their closed loops, and evaluates a batch of
references on every plant. Each plant keeps its drawn noise seed, so every candidate sees the
same plants and the same noise (common random numbers).

:meth:`PlantSet.evaluate` is the one place that runs the plants: one threaded ``ClosedLoop.run``
of every (reference, plant) pair, the plants packed with their own noise seeds
(``run(plants=)``), or, for plants that differ beyond the keys a batch carries (the noise
amplitudes, the control period), one run per plant. Units: s, rad, rad/s, N m.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from dualarm.errors import ScenarioError, SimulationError
from dualarm.model.limits import Limits
from dualarm.plan.robust.lazy_loops import LazyLoops
from dualarm.progress import tell
from dualarm.scenario import Scenario
from dualarm.sim import OK, VIOLATION, Margins, PlantBatch
from dualarm.trajectory.trajectory import Trajectory
from dualarm.uncertainty import SHAPING, TRAINING, VALIDATION, UncertaintyParams

__all__ = ["SHAPING", "TRAINING", "VALIDATION", "PlantMargins", "PlantSet", "plant_variants"]


def require_uncertainty(scenario: Scenario, what: str = "robust planning") -> UncertaintyParams:
    """The scenario's [uncertainty] section; a ScenarioError (exit 2) naming it when absent."""
    if scenario.uncertainty is None:
        raise ScenarioError(
            scenario.source or scenario.name,
            "uncertainty",
            f"missing section: {what} needs an [uncertainty] table (see the README, robust "
            "planning, or the built-in scenario 'uncertain')",
        )
    return scenario.uncertainty


def plant_variants(
    scenario: Scenario,
    count: int | None = None,
    *,
    stream: int = TRAINING,
    start: int = 0,
    seed: int | None = None,
) -> tuple[list[dict[str, Any]], list[Scenario]]:
    """Samples ``start`` ... ``start + count - 1`` of a seed stream of the scenario's
    [uncertainty] set: (the drawn plant values, the variant scenarios).

    ``count`` defaults to ``samples`` (training stream) or ``validation`` (validation stream);
    ``seed`` to the set's own. The same scenario, seed, stream and indices always give the same
    plants. ``[ClosedLoop(s) for s in variants]`` are the plants' closed loops (or use
    :class:`PlantSet`).
    """
    spec = require_uncertainty(scenario)
    if seed is not None:
        spec = dataclasses.replace(spec, seed=int(seed))
    if count is None:
        count = spec.validation if stream == VALIDATION else spec.samples
    if count < 1:
        raise ScenarioError(scenario.source, "uncertainty", f"need >= 1 sample, got {count}")
    nominal = dataclasses.asdict(scenario.plant)
    values = spec.sample_values(nominal, scenario.simulation.dt, count, stream, start)
    variants = [scenario.with_plant(dataclasses.replace(scenario.plant, **v)) for v in values]
    return values, variants


@dataclass(frozen=True, eq=False)
class PlantMargins:
    """Margins of C candidate references on P plants (``plants``: their indices in the set).

    margin, value, times (C, P, R, 6) as :class:`~dualarm.sim.Margins` holds them
    per rollout; status (C, P) the kernel's status codes; limits the controller's.
    With an envelope: tau_lo, tau_hi (C, S, 6) the smallest and largest controller torque [N m]
    over the plants at each of S samples (NaN past a candidate's end).
    """

    plants: np.ndarray
    margin: np.ndarray
    value: np.ndarray
    times: np.ndarray
    status: np.ndarray
    limits: Limits
    reasons: dict[int, str]
    tau_lo: np.ndarray | None = None
    tau_hi: np.ndarray | None = None

    @property
    def feasible(self) -> np.ndarray:
        """(C, P) True where the rollout completed inside every limit."""
        return (self.status == OK) & np.all(self.margin >= 0.0, axis=(2, 3))

    @property
    def worst(self) -> np.ndarray:
        """(C, P) the smallest margin of each rollout (-inf where it failed to finish)."""
        w = self.margin.min(axis=(2, 3))
        return np.where(self.status <= VIOLATION, w, -np.inf)

    @property
    def by_kind(self) -> np.ndarray:
        """(C, P, 3) the smallest margin of each constraint kind (eq. 19)."""
        return self.margin.min(axis=3)

    def margins(self, c: int, p: int) -> Margins:
        """The :class:`Margins` of candidate c on the p-th plant of ``plants``."""
        st = int(self.status[c, p])
        return Margins(
            self.margin[c, p],
            self.times[c, p],
            self.value[c, p],
            self.limits,
            st,
            self.reasons.get(st, ""),
        )

    def combined(self, c: int) -> Margins:
        """Candidate c's worst case over the plants: per kind and joint the smallest margin
        (time and value from the plant where it occurs); failed if any plant failed."""
        m = self.margin[c]  # (P, 3, 6)
        k = np.argmin(m, axis=0)
        pick = np.take_along_axis
        margin = pick(m, k[None], axis=0)[0]
        times = pick(self.times[c], k[None], axis=0)[0]
        value = pick(self.value[c], k[None], axis=0)[0]
        st = self.status[c]
        status, reason = OK, ""
        bad = np.flatnonzero(st > VIOLATION)
        if bad.size == 0:
            bad = np.flatnonzero(st == VIOLATION)
        if bad.size:
            p = int(bad[0])
            status = int(st[p])
            reason = f"plant {int(self.plants[p])}: {self.reasons.get(status, '')}".rstrip(": ")
        return Margins(margin, times, value, self.limits, status, reason)


PROGRESS_STEPS = 10
"""Groups of plants a batched evaluation runs in, one progress step each."""


class PlantSet:
    """Plant variants of one scenario and their closed loops (built once, reused by every
    evaluation).

    Parameters
    ----------
    count, stream, start, seed : which samples of the [uncertainty] set (see
        :func:`plant_variants`)
    """

    def __init__(
        self,
        scenario: Scenario,
        count: int | None = None,
        *,
        stream: int = TRAINING,
        start: int = 0,
        seed: int | None = None,
    ) -> None:
        self.scenario = scenario
        self.stream = stream
        self.start = start
        self.values, self.scenarios = plant_variants(
            scenario, count, stream=stream, start=start, seed=seed
        )
        # the first plant's loop runs the batches; the others are built when first asked for
        # (a fallback, a shaping plant): packing the batch checks every plant's start as its
        # own loop would, so a bad plant raises here, with the same error, as it always did
        self.closed_loops = LazyLoops(self.scenarios)
        first = self.closed_loops[0]
        self.limits = first.model.limits
        self.rollouts = 0
        self._plant_batch: PlantBatch | Literal[False]
        try:
            self._plant_batch = first.plant_batch(self.scenarios, check_start=True)
        except SimulationError:  # plants beyond a batch's keys: one loop each, built now
            self._plant_batch = False
            self.closed_loops.build_all()

    def __len__(self) -> int:
        return len(self.scenarios)

    def plant(self, i: int) -> dict[str, Any]:
        """Every [plant] value of plant i (the drawn ones and the nominal rest)."""
        return _plain(dataclasses.asdict(self.scenarios[i].plant))

    def evaluate(
        self,
        trajectories: Sequence[Trajectory],
        *,
        plants: Sequence[int] | None = None,
        stop_on_violation: bool = False,
        envelope: bool = False,
        label: str = "plants",
    ) -> PlantMargins:
        """Margins of every reference on every plant (all, or the indices ``plants``).

        One threaded batch of the references per plant; with ``stop_on_violation`` an
        infeasible rollout stops at its first violation (its margins cover only that far);
        with ``envelope`` the torques are recorded and their range over the plants kept. Each
        plant done (every plant at once when they run as one batch) is told to
        :mod:`dualarm.progress` under ``label``.
        """
        trajs = list(trajectories)
        if not trajs:
            raise SimulationError("no trajectory to evaluate")
        idx = np.arange(len(self)) if plants is None else np.asarray(plants, dtype=int)
        C, P = len(trajs), len(idx)
        batch = self._batch()
        if batch is None:
            return self._evaluate_each(trajs, idx, stop_on_violation, envelope, label)
        # threaded batches of every (reference, plant) pair, reference-major, in up to
        # PROGRESS_STEPS groups of plants (each told to dualarm.progress when done)
        loop = self.closed_loops[0]
        step = max(1, -(-P // PROGRESS_STEPS))
        parts: list[tuple[Any, Any]] = []
        for a in range(0, P, step):
            sub = idx[a : a + step]
            parts.append(
                loop.run(
                    [tr for tr in trajs for _ in range(len(sub))],
                    record=envelope,
                    stop_on_violation=stop_on_violation,
                    plants=batch.take(np.tile(sub, C)),
                )
            )
            tell(label, min(a + step, P), P)

        def joined(field: str) -> np.ndarray:
            arrays = [getattr(bm, field) for bm, _ in parts]
            return np.concatenate([x.reshape(C, -1, *x.shape[1:]) for x in arrays], axis=1)

        status = joined("status")
        reasons = {int(st): loop.status_text(int(st)) for st in np.unique(status)}
        lo = hi = None
        if envelope:
            tau = np.concatenate(
                [rec["tau"].reshape(C, -1, *rec["tau"].shape[1:]) for _, rec in parts], axis=1
            )
            lo, hi = np.fmin.reduce(tau, axis=1), np.fmax.reduce(tau, axis=1)
        self.rollouts += C * P
        return PlantMargins(
            idx,
            joined("margin"),
            joined("value"),
            joined("times"),
            status,
            self.limits,
            reasons,
            lo,
            hi,
        )

    def _batch(self) -> PlantBatch | None:
        """Every plant packed for one batch on the first plant's loop, or None when the plants
        differ beyond the keys a batch carries (each then runs alone)."""
        return self._plant_batch or None

    def _evaluate_each(
        self,
        trajs: list[Trajectory],
        idx: np.ndarray,
        stop_on_violation: bool,
        envelope: bool,
        label: str = "plants",
    ) -> PlantMargins:
        """:meth:`evaluate` by one ``ClosedLoop.run`` per plant."""
        C, P = len(trajs), len(idx)
        R = self.closed_loops[0].margin_rows  # 4 with grasp limits (CONSTRAINTS order)
        margin = np.empty((C, P, R, 6))
        value = np.empty((C, P, R, 6))
        times = np.empty((C, P, R, 6))
        status = np.empty((C, P), dtype=np.int64)
        reasons: dict[int, str] = {}
        lo = hi = None
        for p, i in enumerate(idx):
            loop = self.closed_loops[int(i)]
            bm, rec = loop.run(trajs, record=envelope, stop_on_violation=stop_on_violation)
            margin[:, p], value[:, p], times[:, p] = bm.margin, bm.value, bm.times
            status[:, p] = bm.status
            for st in np.unique(bm.status):
                reasons.setdefault(int(st), loop.status_text(int(st)))
            if rec is not None:
                tau = rec["tau"]
                lo = tau.copy() if lo is None else np.fmin(lo, tau)
                hi = tau.copy() if hi is None else np.fmax(hi, tau)
            tell(label, p + 1, P)
        self.rollouts += C * P
        return PlantMargins(idx, margin, value, times, status, self.limits, reasons, lo, hi)


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    return value
