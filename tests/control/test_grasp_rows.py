"""The grasp limits as rows (dualarm.control.grasp_rows): one definition that the controller's
distribution LP and the path LPs both build from."""

from __future__ import annotations

import math

import numpy as np

from dualarm.control.distribution import _grasp_rows
from dualarm.control.grasp_rows import GRASP_BACKOFF, grasp_rows
from dualarm.grasp_section import GraspParams
from dualarm.plan.path.path_rows import GraspLimits, _build_rows


def test_the_rows_of_each_arm_in_order():
    rows = grasp_rows(5.0, 80.0, 0.6, 2.0)
    assert [(r.arm, r.component, r.side) for r in rows[:6]] == [
        (0, "normal", "min"), (0, "normal", "max"), (0, "friction", "+t"),
        (0, "friction", "-t"), (0, "moment", "+"), (0, "moment", "-"),
    ]  # fmt: skip
    assert [r.arm for r in rows[6:]] == [1] * 6
    w = np.array([10.0, 5.0, 1.5])  # f, t, m inside every limit: each row holds
    assert all(sum(c * w[k] for k, c in r.coef) <= r.bound for r in rows)
    assert [r.side for r in grasp_rows(-math.inf, 80.0, None, math.inf)] == ["max", "max"]


def test_back_off_forces_by_d_and_the_moment_by_a_fraction():
    normal_min, _, friction, _, moment, _ = grasp_rows(5.0, 80.0, 0.6, 2.0)[:6]
    assert normal_min.tightened(0.5, GRASP_BACKOFF) == -5.5
    assert friction.tightened(0.5, GRASP_BACKOFF) == -0.5
    assert moment.tightened(0.5, 0.1) == 2.0 * 0.9 and moment.backoff(0.5, 0.1) == 0.1 * 2.0
    assert normal_min.backoff(0.5, 0.1) == 0.5


def test_the_controller_and_the_path_lps_have_the_same_rows():
    gp = GraspParams(normal_force=(5.0, 80.0), friction=0.6, moment_max=2.0)
    ctrl = _grasp_rows(gp, 0.0, 0.0)
    rng = np.random.default_rng(1)
    n, k = 3, 4
    rows = _build_rows(
        rng.normal(size=(n, 6, k)), rng.normal(size=(n, 6)), np.full((n, 6), 30.0),
        np.full((n, 6), -30.0), rng.normal(size=(n, 2, 3, k)), rng.normal(size=(n, 2, 3)),
        GraspLimits((5.0, 80.0), 0.6, 2.0), 9.81,
    )  # fmt: skip
    assert len(rows.grasp) == len(ctrl) == len(rows.labels) - 12
    for spec, (vec, bound), lab in zip(rows.grasp, ctrl, rows.labels[12:], strict=True):
        assert lab == ("grasp", spec.arm + 1, spec.component, spec.side) and bound == spec.bound
        assert np.count_nonzero(vec[3 * spec.arm : 3 * spec.arm + 3]) == np.count_nonzero(vec)
