"""Pareto dominance and the hypervolume of a two-objective front (both minimised).

Points are rows (duration [s], objective value); NaN rows (infeasible) dominate nothing and
are dominated. The hypervolume is pymoo's (``pymoo.indicators.hv.HV``) after normalising both
axes by the same ideal and reference point, so two fronts compare on one scale.
"""

from __future__ import annotations

import numpy as np


def nondominated(F: np.ndarray) -> np.ndarray:
    """(N,) True where row i of ``F`` (N, 2) is feasible and no other row dominates it (no
    worse in both and better in one)."""
    F = np.asarray(F, dtype=float).reshape(-1, 2)
    ok = np.all(np.isfinite(F), axis=1)
    keep = ok.copy()
    for i in np.flatnonzero(ok):
        other = F[ok]
        worse_eq = np.all(other <= F[i], axis=1) & np.any(other < F[i], axis=1)
        keep[i] = not np.any(worse_eq)
    return keep


def hypervolume(F: np.ndarray, ideal: np.ndarray, reference: np.ndarray) -> float:
    """Hypervolume of the feasible rows of ``F`` (N, 2) dominating ``reference``, in the unit
    square that maps ``ideal`` to 0 and ``reference`` to 1 (0 when none dominates it)."""
    from pymoo.indicators.hv import HV

    F = np.asarray(F, dtype=float).reshape(-1, 2)
    F = F[np.all(np.isfinite(F), axis=1)]
    scale = np.asarray(reference, dtype=float) - np.asarray(ideal, dtype=float)
    G = (F - ideal) / scale
    G = G[np.all(G < 1.0, axis=1)]
    if len(G) == 0:
        return 0.0
    return float(HV(ref_point=np.ones(2))(G))
