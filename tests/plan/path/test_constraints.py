"""The straight-path planners' limits, one module each (dualarm.plan.path.constraints)."""

from __future__ import annotations

import numpy as np

from dualarm.plan.path.constraints import (
    X_CAP,
    GraspLimits,
    grasp_block,
    torque_block,
    velocity_x_max,
)
from dualarm.plan.path.path_rows import _build_rows


def test_the_velocity_bound_on_sd_squared():
    rng = np.random.default_rng(2)
    V = rng.normal(size=(50, 6))
    V[3] = 0.0  # no joint moves: the cap
    V[7, :5] = 0.0
    vmax = rng.uniform(1.0, 3.0, 6)
    x = velocity_x_max(V, vmax)
    assert x[3] == X_CAP and x.shape == (50,)
    with np.errstate(divide="ignore"):
        sd = np.min(vmax / np.abs(V), axis=1)
    assert np.array_equal(x, np.minimum(sd**2, X_CAP))
    # toppra's form, ṡ capped at 1e8 then squared, is the same bound capped at 1e16, to the bit
    assert np.array_equal(velocity_x_max(V, vmax, 1e16), np.minimum(sd, 1e8) ** 2)


def test_the_rows_are_the_blocks_stacked():
    rng = np.random.default_rng(4)
    n, k = 5, 3
    tau_lin, tau_c = rng.normal(size=(n, 6, k)), rng.normal(size=(n, 6))
    con_lin, con_c = rng.normal(size=(n, 2, 3, k)), rng.normal(size=(n, 2, 3))
    up, lo = np.full((n, 6), 20.0), np.full((n, 6), -30.0)
    grasp = GraspLimits((0.0, 60.0), 0.8, 5.0)
    t = torque_block(tau_lin, tau_c, up, lo)
    g = grasp_block(con_lin, con_c, grasp, 9.81)
    assert t.G.shape == (n, 12, k) and g.G.shape == (n, 12, k) and len(g.grasp) == 12
    assert np.array_equal(t.scale, np.full((n, 12), 30.0))
    rows = _build_rows(tau_lin, tau_c, up, lo, con_lin, con_c, grasp, 9.81)
    scale = np.concatenate([t.scale, g.scale], axis=1)
    assert np.array_equal(rows.scale, scale) and rows.labels == t.labels + g.labels
    assert np.array_equal(rows.G, np.concatenate([t.G, g.G], axis=1) / scale[..., None])
    assert np.array_equal(rows.h, np.concatenate([t.h, g.h], axis=1) / scale)
    assert rows.grasp == g.grasp
