"""What a benchmark run measures: the sizes and repeat counts of a full or a ``--quick`` run."""

from __future__ import annotations

import dataclasses


@dataclasses.dataclass(frozen=True)
class Config:
    """Sizes and repeat counts of one run (recorded as the report's ``config`` section)."""

    quick: bool
    repeats: int  # repeats of rollout and batch timings
    rollout_duration: float  # the quintic of the single-rollout phase [s]
    rollout_horizon: float  # simulated span of that phase [s] (the duration, or less when quick)
    single_repeats: int  # single rollouts are cheap: more samples
    batch_sizes: tuple[int, ...]
    horizons: tuple[float, ...]  # quintic durations of the batch phase [s]
    spread_batch: int  # a GA-like batch: durations spread over the scenario's bounds
    reference_rtols: tuple[float, ...]
    ga_repeats: int
    bisect_repeats: int
    exact_repeats: int
    bound_repeats: int
    kind_repeats: int  # timed topp calls (spline and free: one timed call each)
    cell_budget_s: float  # stop repeating a batch cell after this many seconds (>= 3 samples)
    scenarios: tuple[str, ...] = ("paper", "realistic")
    kinds: tuple[str, ...] = ("cubic", "quintic")

    @classmethod
    def make(cls, quick: bool, repeats: int | None) -> Config:
        """The configuration of a full run, or of a quick one; ``repeats`` None: the default."""
        n = repeats if repeats is not None else (1 if quick else 5)
        if n < 1:
            raise SystemExit("--repeats must be >= 1")
        if quick:
            return cls(
                quick=True,
                repeats=n,
                rollout_duration=2.0,
                rollout_horizon=0.25,
                single_repeats=max(3, 2 * n),
                batch_sizes=(1, 4),
                horizons=(0.5,),
                spread_batch=4,
                reference_rtols=(1e-8,),
                ga_repeats=n,
                bisect_repeats=n,
                exact_repeats=n,
                bound_repeats=n,
                kind_repeats=n,
                cell_budget_s=1.0,
            )
        return cls(
            quick=False,
            repeats=n,
            rollout_duration=2.0,
            rollout_horizon=2.0,
            single_repeats=4 * n,
            batch_sizes=(1, 30, 300),
            horizons=(1.0, 2.0, 4.0),
            spread_batch=30,
            reference_rtols=(1e-8, 1e-10),
            ga_repeats=min(n, 3),
            bisect_repeats=min(n, 3),
            exact_repeats=n,
            bound_repeats=min(n, 3),
            kind_repeats=min(n, 3),
            cell_budget_s=4.0,
        )


def error_text(exc: BaseException) -> str:
    """One line naming an exception, as the report records it."""
    return f"{type(exc).__name__}: {exc}"
