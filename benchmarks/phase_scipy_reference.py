"""Phase 1, second part: the scipy reference (``simulate_reference``) against the kernel."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from config import Config, error_text

ALL_RTOLS = (1e-8, 1e-10)  # a full run's tolerances; a quick run skips some


def reference_runs(
    cfg: Config, sc: Any, tr: Any, t_end: float, kernel_1: float, kernel_1_rec: float, sim: float
) -> dict[str, Any]:
    """``simulate_reference`` once per tolerance: wall time, speed-up over the kernel's one-core
    medians (``kernel_1`` record off, ``kernel_1_rec`` record on, ``sim`` = ``simulate()``) and
    the largest pose difference; ``available`` False when :mod:`dualarm.sim.scipy_twin` is
    missing."""
    try:
        from dualarm.sim.scipy_twin import simulate_reference
    except ImportError as exc:
        return {
            "available": False,
            "note": f"reference unavailable ({error_text(exc)})",
            "runs": [],
        }
    from dualarm.sim.simulate import simulate

    z_kernel = simulate(sc, tr, t_end=t_end).z
    runs = []
    for rtol in cfg.reference_rtols:
        t = time.perf_counter()
        ref = simulate_reference(sc, tr, t_end=t_end, rtol=rtol)
        wall = time.perf_counter() - t
        n = min(len(ref.z), len(z_kernel))
        runs.append(
            {
                "rtol": rtol,
                "atol": 1e-12,
                "wall_s": wall,
                "speedup_vs_one_core_record_false": wall / kernel_1,
                "speedup_vs_one_core_record_true": wall / kernel_1_rec,
                "speedup_vs_simulate": wall / sim,
                "max_abs_z_diff": float(np.max(np.abs(ref.z[:n] - z_kernel[:n]))),
            }
        )
    skipped = [r for r in ALL_RTOLS if r not in cfg.reference_rtols]
    note = f"skipped rtol {', '.join(f'{r:g}' for r in skipped)} (quick)" if skipped else ""
    return {"available": True, "note": note, "runs": runs}
