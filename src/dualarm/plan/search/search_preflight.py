"""Checks made before a search starts, so that a bad setting is one line naming it (exit 2)
instead of a search that runs for minutes or lands far from the optimum unannounced.

- the seed is an integer >= 0 (numpy's generators take no negative seed);
- a search that simulates (closed loop, or a sampled open loop) may not need more than
  :data:`MAX_ROLLOUT_STEPS` steps of dt for its longest candidate, the upper duration bound;
- the GA warns (in ``notes`` and on the command line's stderr) when the upper bound is more
  than :data:`WIDE_BOUNDS_RATIO` times the open-loop optimum: its population spreads over the
  whole interval, and with the paper's budget it ends measurably above the optimum.

Units: s.
"""

from __future__ import annotations

import numbers

from dualarm.errors import DualArmError
from dualarm.plan.path.path_checks import is_rest_to_rest
from dualarm.plan.search.duration_problem import DurationProblem

MAX_ROLLOUT_STEPS = 1_000_000
"""Most simulation steps one candidate may take (1000 s at dt = 1 ms, about 2.5 s of work)."""

WIDE_BOUNDS_RATIO = 10.0
"""Upper bound / open-loop optimum above which the GA warns that the interval is too wide."""


def check_seed(seed: object) -> int:
    """``seed`` as an int; DualArmError (bad input) unless it is an integer >= 0."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or int(seed) < 0:
        raise DualArmError(f"seed must be an integer >= 0, got {seed!r}")
    return int(seed)


def open_loop_estimate(problem: DurationProblem) -> float | None:
    """The exact open-loop optimum of a rest-to-rest task [s] (a few ms), or None when there is
    none to compare with (not rest-to-rest, or no duration is feasible in the open loop)."""
    if not is_rest_to_rest(problem.scenario):
        return None
    try:
        return float(problem.profile.required_duration()[0])
    except DualArmError:
        return None


def check_bounds(problem: DurationProblem, lo: float, hi: float, method: str) -> list[str]:
    """Refuse bounds whose longest candidate is too long to simulate; return the warnings.

    Raises DualArmError naming ``optimizer.duration_bounds``.
    """
    if method == "exact":  # closed form: nothing simulated, nothing spread over the bounds
        return []
    simulates = problem.loop == "closed" or not is_rest_to_rest(problem.scenario)
    dt = problem.closed_loop.dt
    if simulates and hi / dt > MAX_ROLLOUT_STEPS:
        estimate = open_loop_estimate(problem)
        about = f" (the open-loop optimum is {estimate:.4g} s)" if estimate else ""
        raise DualArmError(
            f"optimizer.duration_bounds: the upper bound {hi:g} s needs {hi / dt:.3g} steps of "
            f"dt = {dt:g} s per simulated candidate, more than {MAX_ROLLOUT_STEPS:.0e}: lower "
            f"it{about}"
        )
    estimate = open_loop_estimate(problem) if method == "ga" else None
    if estimate and hi > WIDE_BOUNDS_RATIO * estimate:
        return [
            f"warning: optimizer.duration_bounds [{lo:g}, {hi:g}] s is wide: the upper bound "
            f"is {hi / estimate:.3g} times the open-loop optimum {estimate:.4g} s, the GA's "
            "population spreads over the whole interval and may end well above the optimum; "
            f"narrow it (e.g. to [{lo:g}, {WIDE_BOUNDS_RATIO / 2 * estimate:.3g}] s) or use "
            "the bisect method"
        ]
    return []
