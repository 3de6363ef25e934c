"""The shared timing helper: round-robin paired timing of variants, medians of paired ratios.

The machine is assumed shared and noisy. Variants that are compared are timed round-robin
(A B A B ...) so that each sees the same background load, and a ratio is the median over rounds
of the ratio of that round's two samples (:func:`paired_ratio`). Before a call at another numba
thread count than the previous call the helper sleeps :data:`SETTLE_S`.
"""

from __future__ import annotations

import math
import os
import statistics
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

SETTLE_S = 0.02  # pause before a call at another thread count (see measure_interleaved)

Variant = tuple[int | None, Callable[[], object]]  # (numba threads or None = as is, callable)


@contextmanager
def numba_threads(n: int | None) -> Iterator[None]:
    """Run the block with ``n`` numba threads (None: leave the count as it is)."""
    import numba

    if n is None:
        yield
        return
    old = numba.get_num_threads()
    numba.set_num_threads(n)
    try:
        yield
    finally:
        numba.set_num_threads(old)


class _Timer:
    """Times one call at a thread count; sleeps first when the thread count changes."""

    def __init__(self) -> None:
        self.last_threads: int | None = None

    def __call__(self, threads: int | None, fn: Callable[[], object]) -> tuple[float, float]:
        """(wall, process CPU time) of one call of ``fn`` [s]."""
        if threads is not None and threads != self.last_threads:
            # after a parallel call the OpenMP workers spin for a few ms: let them sleep, or
            # the next (1-thread) call competes with them and its CPU time counts the spin
            time.sleep(SETTLE_S)
            self.last_threads = threads
        with numba_threads(threads):
            c, t = time.process_time(), time.perf_counter()
            fn()
            return time.perf_counter() - t, time.process_time() - c


def _summary(threads: int | None, wall: list[float], cpu: list[float]) -> dict[str, Any]:
    """The statistics of one variant's samples (see :func:`measure_interleaved`)."""
    return {
        "threads": threads,
        "median_s": statistics.median(wall),
        "min_s": min(wall),
        "max_s": max(wall),
        "cpu_median_s": statistics.median(cpu),
        "cores_busy": statistics.median(c / w for c, w in zip(cpu, wall, strict=True)),
        "n": len(wall),
        "samples_s": wall,
    }


def measure_interleaved(
    variants: list[Variant],
    repeats: int,
    *,
    warmup: int = 1,
    budget_s: float = math.inf,
    min_repeats: int = 3,
) -> list[dict[str, Any]]:
    """Time each variant ``repeats`` times, round-robin (A B A B ...) so that every variant sees
    the same background load, after ``warmup`` calls of each. Stops early once ``budget_s``
    seconds are spent and at least ``min_repeats`` rounds are done. Before a call at another
    thread count than the previous one it sleeps ``SETTLE_S``.

    Per variant: median, min and max wall time [s], the median process CPU time [s] (all threads;
    idle OpenMP workers that spin count too) and ``cores_busy`` = median CPU / wall, the raw
    ``samples_s`` (paired across variants: round i of each) and ``n``.
    """
    once = _Timer()
    for threads, fn in variants:
        for _ in range(warmup):
            once(threads, fn)
    wall: list[list[float]] = [[] for _ in variants]
    cpu: list[list[float]] = [[] for _ in variants]
    start = time.perf_counter()
    for r in range(repeats):
        for i, (threads, fn) in enumerate(variants):
            w, c = once(threads, fn)
            wall[i].append(w)
            cpu[i].append(c)
        if r + 1 >= min(min_repeats, repeats) and time.perf_counter() - start > budget_s:
            break
    return [_summary(threads, w, c) for (threads, _), w, c in zip(variants, wall, cpu, strict=True)]


def measure(fn: Callable[[], object], repeats: int, **kw: Any) -> dict[str, Any]:
    """:func:`measure_interleaved` of one callable at the current thread count."""
    return measure_interleaved([(None, fn)], repeats, **kw)[0]


def paired_ratio(num: dict[str, Any], den: dict[str, Any]) -> float:
    """Median over rounds of num / den wall time (both from one :func:`measure_interleaved`)."""
    return statistics.median(a / b for a, b in zip(num["samples_s"], den["samples_s"], strict=True))


def load_average_1min() -> float | None:
    """1-minute load average (other processes competing for the cores show up here)."""
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else None
