"""The cost of a motion besides its time: energy, copper losses and jerk of a recorded run.

Computed from the samples of a closed-loop run (a :class:`~dualarm.sim.Rollout`, or the
recorded arrays of ``ClosedLoop.run``) over [t0, T_f], the reference's span:

- ``duration`` T_f [s], the reference's duration;
- ``energy`` = ∫ Σ_i max(τ_i q̇_i, 0) dt [J]: the actuators' positive mechanical work (work
  the load does on a joint is not recovered);
- ``losses`` = ∫ Σ_i (τ_i / τmax_i)² dt [s]: the copper-loss proxy (I² R with I ∝ τ),
  normalised by each joint's torque limit;
- ``jerk`` = ∫ Σ_i q⃛_i² dt [rad² s⁻⁵] and ``jerk_peak`` = max_i,t |q⃛_i| [rad s⁻³].

τ is the controller's command in effect (the recorded ``tau``), q̇ the plant's joint velocity.
The recorder holds no q̈, so q⃛ is the second derivative of the recorded q̇ by
``numpy.gradient`` (second-order central differences inside, second-order one-sided at the
ends, on the sample times); integrals are trapezoidal. Both are O(dt²) on a smooth run; a
digital controller's held torque makes q̈ step at each control period and the jerk of those
steps is counted (it is physical). tests/sim/test_measures.py holds the method to analytic
integrals and to ``scipy.integrate.quad`` at dt = 1 ms (relative 1e-4).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

OBJECTIVES = ("energy", "losses", "jerk")
"""The measures a trade-off can minimise (DESIGN §14)."""
UNITS = {
    "duration": "s",
    "energy": "J",
    "losses": "s",
    "jerk": "rad^2 s^-5",
    "jerk_peak": "rad s^-3",
}


@dataclass(frozen=True)
class Measures:
    """Time, energy, losses and jerk of one run (units in :data:`UNITS`)."""

    duration: float
    energy: float
    losses: float
    jerk: float
    jerk_peak: float

    def to_dict(self) -> dict[str, float]:
        return asdict(self)

    def value(self, objective: str) -> float:
        """The measure called ``objective`` (one of :data:`OBJECTIVES` or ``duration``)."""
        return float(getattr(self, objective))


def _trapezoid(y: np.ndarray, t: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if len(t) > 1 else 0.0


def measures_from_arrays(
    t: np.ndarray,
    qd: np.ndarray,
    tau: np.ndarray,
    torque_max: np.ndarray,
    duration: float,
) -> Measures:
    """The measures of samples t (N,) [s], q̇ (N, J) [rad/s] and τ (N, J) [N m] with limits
    ``torque_max`` (J,) [N m]; ``duration`` [s] is the motion's T_f. NaN for fewer than three
    samples or non-finite records (a run that failed)."""
    t = np.asarray(t, dtype=float)
    qd = np.asarray(qd, dtype=float)
    tau = np.asarray(tau, dtype=float)
    if len(t) < 3 or not (np.all(np.isfinite(qd)) and np.all(np.isfinite(tau))):
        nan = float("nan")
        return Measures(float(duration), nan, nan, nan, nan)
    power = np.maximum(tau * qd, 0.0).sum(axis=1)
    ratio2 = ((tau / np.asarray(torque_max, dtype=float)) ** 2).sum(axis=1)
    qdd = np.gradient(qd, t, axis=0, edge_order=2)
    qddd = np.gradient(qdd, t, axis=0, edge_order=2)
    return Measures(
        duration=float(duration),
        energy=_trapezoid(power, t),
        losses=_trapezoid(ratio2, t),
        jerk=_trapezoid((qddd**2).sum(axis=1), t),
        jerk_peak=float(np.max(np.abs(qddd))),
    )
