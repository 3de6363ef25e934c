"""The grasp limits along the path: each arm's contact wrench (f_i, t_i, m_i), linear in the
LP's variables, inside the ``[grasp]`` limits (DESIGN §13). The rows themselves are those of
:func:`dualarm.control.grasp_rows.grasp_rows`, the controller's own; force rows are normalised
by the force scale, moment rows by m_max."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualarm.control.grasp_rows import GraspRow, grasp_rows
from dualarm.errors import DualArmError
from dualarm.plan.path.constraints.row_block import Label, RowBlock
from dualarm.scenario import Scenario

__all__ = ["GraspLimits", "grasp_block", "grasp_limits_of"]


@dataclass(frozen=True)
class GraspLimits:
    """Limits on each arm's contact wrench in its contact frame (DESIGN.md §13).

    normal_force : (f_min, f_max) [N] on the normal force f_i (> 0 pushes into the object);
        f_max may be ``inf``
    friction : μ >= 0 with |t_i| <= μ f_i, or None (no friction limit)
    moment_max : m_max >= 0 [N m] with |m_i| <= m_max, or None
    """

    normal_force: tuple[float, float]
    friction: float | None = None
    moment_max: float | None = None

    def __post_init__(self) -> None:
        lo, hi = (float(v) for v in self.normal_force)
        if np.isnan(lo) or np.isnan(hi) or lo > hi or lo == np.inf:
            raise DualArmError(
                f"grasp normal_force must be [min, max] with min <= max, got {self.normal_force}"
            )
        if self.friction is not None and not (np.isfinite(self.friction) and self.friction >= 0):
            raise DualArmError(f"grasp friction must be finite and >= 0, got {self.friction}")
        if self.moment_max is not None and not (
            self.moment_max >= 0 and not np.isnan(self.moment_max)
        ):
            raise DualArmError(f"grasp moment_max must be >= 0, got {self.moment_max}")
        object.__setattr__(self, "normal_force", (lo, hi))


def grasp_limits_of(scenario: Scenario) -> GraspLimits | None:
    """The scenario's ``[grasp]`` limits as :class:`GraspLimits` (None without them)."""
    g = scenario.grasp
    if g is None:
        return None
    lo, hi, _, _ = g.bounds()
    return GraspLimits((lo, hi), g.friction, g.moment_max)


def grasp_block(
    contact_lin: np.ndarray, contact_const: np.ndarray, grasp: GraspLimits, force_scale: float
) -> RowBlock:
    """The grasp rows of the contact wrenches contact_lin v + contact_const ((n, 2, 3, k),
    (n, 2, 3)), arm 1's first; force rows normalised by max(``force_scale``, |f_min|, |f_max|)
    [N], moment rows by max(m_max, 1e-3 of that)."""
    n = contact_lin.shape[0]
    fmin, fmax = grasp.normal_force
    fs = max(force_scale, *(abs(v) for v in (fmin, fmax) if np.isfinite(v)))
    ms = max(grasp.moment_max or 0.0, 1e-3 * fs)
    one = np.ones(n)
    specs: tuple[GraspRow, ...] = grasp_rows(fmin, fmax, grasp.friction, grasp.moment_max)
    Gs, hs, scales = [], [], []
    labels: list[Label] = []
    for row in specs:
        (k0, c0), *rest = row.coef
        g = c0 * contact_lin[:, row.arm, k0]
        w0 = c0 * contact_const[:, row.arm, k0]
        for k, c in rest:
            g = g + c * contact_lin[:, row.arm, k]
            w0 = w0 + c * contact_const[:, row.arm, k]
        Gs.append(g[:, None, :])
        hs.append((row.bound - w0)[:, None])
        scales.append((ms if row.component == "moment" else fs) * one[:, None])
        labels.append(("grasp", row.arm + 1, row.component, row.side))
    k = contact_lin.shape[-1]
    if not specs:
        return RowBlock(np.zeros((n, 0, k)), np.zeros((n, 0)), np.zeros((n, 0)), ())
    return RowBlock(
        np.concatenate(Gs, axis=1),
        np.concatenate(hs, axis=1),
        np.concatenate(scales, axis=1),
        tuple(labels),
        specs,
    )
