"""Monte Carlo of one motion over the scenario's uncertainty set: violation rate and margins.

:func:`monte_carlo` runs a given reference on M plants of a seed stream (by default the
validation stream, independent of the N plants a robust plan is made on) and returns the
violation count k, the rate k / M with its Clopper-Pearson interval at the set's confidence,
the distribution of each constraint kind's margin (eq. 19) and the worst samples with their
plant values. It is both ``dualarm robustness`` and the validation of ``optimize --robust``.
Units: s, N m; margins as in :mod:`dualarm.sim`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dualarm.plan.robust.plants import PlantSet, require_uncertainty
from dualarm.scenario import Scenario
from dualarm.sim import CONSTRAINTS, Binding
from dualarm.trajectory.trajectory import Trajectory
from dualarm.uncertainty import VALIDATION

QUANTILES = (0.0, 0.001, 0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0)
WORST_SAMPLES = 5


def clopper_pearson(k: int, n: int, confidence: float) -> tuple[float, float]:
    """The exact two-sided binomial interval of a rate k / n at ``confidence``
    (Clopper-Pearson: beta quantiles; lower 0 when k = 0, upper 1 when k = n)."""
    from scipy.stats import beta

    if n < 1 or not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n and n >= 1, got k={k}, n={n}")
    alpha = 1.0 - confidence
    lo = 0.0 if k == 0 else float(beta.ppf(alpha / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1 - alpha / 2, k + 1, n - k))
    return lo, hi


def margin_quantiles(by_kind: np.ndarray) -> dict[str, dict[str, float]]:
    """Per constraint kind, the quantiles QUANTILES of (M, R) margins (keys '0.05' ...)."""
    return {
        kind: {f"{q:g}": float(np.quantile(by_kind[:, i], q)) for q in QUANTILES}
        for i, kind in enumerate(CONSTRAINTS[: by_kind.shape[1]])
    }


@dataclass(frozen=True, eq=False)
class MonteCarloResult:
    """One motion on M sampled plants.

    by_kind (M, 3) each sample's smallest margin per constraint kind (CONSTRAINTS order);
    worst (M,) its smallest margin (-inf: the run could not finish); feasible (M,);
    values the drawn plant values of each sample; bindings the binding constraint of each
    sample (None where the run did not finish); envelope, when recorded: t (S,) [s],
    tau_lo, tau_hi (S, 6) the torque range over the samples [N m].
    """

    scenario: str
    trajectory: str
    duration: float
    stream: int
    seed: int
    confidence: float
    values: list[dict[str, Any]] = field(repr=False)
    by_kind: np.ndarray = field(repr=False)
    worst: np.ndarray = field(repr=False)
    feasible: np.ndarray = field(repr=False)
    bindings: list[Binding | None] = field(repr=False)
    reasons: list[str] = field(repr=False)
    envelope: dict[str, np.ndarray] | None = field(default=None, repr=False)

    @property
    def samples(self) -> int:
        return len(self.worst)

    @property
    def violations(self) -> int:
        return int(np.sum(~self.feasible))

    @property
    def rate(self) -> float:
        return self.violations / self.samples

    @property
    def interval(self) -> tuple[float, float]:
        return clopper_pearson(self.violations, self.samples, self.confidence)

    def quantiles(self) -> dict[str, dict[str, float]]:
        """Per constraint kind, the margin's quantiles over the samples (keys '0.05' ...)."""
        return margin_quantiles(self.by_kind)

    def worst_samples(self, count: int = WORST_SAMPLES) -> list[dict[str, Any]]:
        """The ``count`` samples with the smallest margins: index, margin, binding, values."""
        out = []
        for i in np.argsort(self.worst, kind="stable")[:count]:
            b = self.bindings[i]
            out.append(
                {
                    "index": int(i),
                    "margin": float(self.worst[i]),
                    "feasible": bool(self.feasible[i]),
                    "binding": b.to_dict() if b else None,
                    "reason": self.reasons[i],
                    "plant": self.values[i],
                }
            )
        return out

    def validation_dict(self, epsilon: float | None = None) -> dict[str, Any]:
        """The ``validation`` object of a robust plan's JSON (plus the confidence, the stream and,
        given ε, whether the rate is above it and whether the interval is consistent with it)."""
        lo, hi = self.interval
        d: dict[str, Any] = {
            "samples": self.samples,
            "violations": self.violations,
            "rate": self.rate,
            "interval": [lo, hi],
            "confidence": self.confidence,
            "stream": "validation" if self.stream == VALIDATION else f"stream {self.stream}",
        }
        if epsilon is not None:
            d["above_epsilon"] = self.rate > epsilon
            d["consistent_with_epsilon"] = lo <= epsilon
        return d

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``dualarm robustness``."""
        return {
            "scenario": self.scenario,
            "trajectory": self.trajectory,
            "duration": self.duration,
            "seed": self.seed,
            **self.validation_dict(),
            "margins": self.quantiles(),
            "worst_samples": self.worst_samples(),
        }


def monte_carlo(
    scenario: Scenario,
    trajectory: Trajectory,
    samples: int | None = None,
    *,
    kind: str = "",
    stream: int = VALIDATION,
    envelope: bool = False,
    plants: PlantSet | None = None,
    label: str = "Monte Carlo",
) -> MonteCarloResult:
    """Run ``trajectory`` on ``samples`` plants (default the set's ``validation`` count) of a
    seed stream of the scenario's [uncertainty] set (default the validation stream).

    ``plants`` reuses a PlantSet already built; ``envelope`` records the torque range over the
    samples (every rollout recorded, one at a time); each plant run is told to
    :mod:`dualarm.progress` under ``label``. Raises ScenarioError (exit 2) when the
    scenario has no [uncertainty] section.
    """
    spec = require_uncertainty(scenario, "a Monte Carlo over the plant")
    pset = plants if plants is not None else PlantSet(scenario, samples, stream=stream)
    pm = pset.evaluate([trajectory], envelope=envelope, label=label)
    bindings: list[Binding | None] = []
    reasons = []
    for p in range(len(pset)):
        m = pm.margins(0, p)
        bindings.append(m.binding if m.completed else None)
        reasons.append(m.reason)
    env = None
    if envelope and pm.tau_lo is not None and pm.tau_hi is not None:
        loop = pset.closed_loops[0]
        t = loop.times(trajectory.t0, trajectory.breaks[-1])
        env = {"t": t, "tau_lo": pm.tau_lo[0, : len(t)], "tau_hi": pm.tau_hi[0, : len(t)]}
    return MonteCarloResult(
        scenario=scenario.name,
        trajectory=kind,
        duration=float(trajectory.breaks[-1] - trajectory.t0),
        stream=pset.stream,
        seed=spec.seed,
        confidence=spec.confidence,
        values=pset.values,
        by_kind=pm.by_kind[0],
        worst=pm.worst[0],
        feasible=pm.feasible[0],
        bindings=bindings,
        reasons=reasons,
        envelope=env,
    )
