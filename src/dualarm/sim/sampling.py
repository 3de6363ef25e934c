"""The sample grid of a closed-loop run: samples at t0 + k dt [s], the last one at the end time
(a shorter last step when the span is not a multiple of dt), as the kernels step; and how a
batch is ordered over the threads."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from dualarm.trajectory.trajectory import Trajectory


def end_times(
    trajectories: Sequence[Trajectory], t_end: Sequence[float] | float | None
) -> np.ndarray:
    """(B,) end time [s] of each rollout: ``t_end`` (one for all, or one each), else each
    reference's own end."""
    if t_end is None:
        return np.array([tr.breaks[-1] for tr in trajectories], dtype=float)
    return np.broadcast_to(np.asarray(t_end, dtype=float), (len(trajectories),)).copy()


def sample_times(t0: float, t_end: float, dt: float) -> np.ndarray:
    """(N,) sample times t0 + k dt [s], the last one at ``t_end`` (a shorter last step when the
    span is not a multiple of dt, up to a 1e-9 dt rounding allowance), as the kernel steps."""
    t = t0 + dt * np.arange(sample_count(t_end - t0, dt), dtype=float)
    t[-1] = min(t[-1], t_end)
    return t


def balanced_order(work: np.ndarray, n_threads: int) -> np.ndarray:
    """A permutation of the batch so that equal contiguous chunks (one per thread, as the
    parallel loop splits them) carry similar work: longest first, dealt round-robin."""
    by_size = np.argsort(-np.asarray(work), kind="stable")
    n = max(1, int(n_threads))
    return np.concatenate([by_size[i::n] for i in range(n)])


def sample_count(span: float, dt: float) -> int:
    """Samples of a run of ``span`` seconds at step ``dt`` (as ``sample_times`` makes them),
    counted without making them."""
    n_full = int(np.floor(span / dt + 1e-9))
    return n_full + 1 + (1 if span - n_full * dt > 1e-12 * max(1.0, span) else 0)
