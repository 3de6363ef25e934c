"""The joint limits by name (dualarm.model.limits.Limits) and the packed array the kernels read."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from dualarm.model import DualArmSystem, Limits
from dualarm.model.limits import LIMIT_ROWS, as_limits


def test_the_names_are_the_rows_of_the_packed_array(paper):
    system = DualArmSystem(paper)
    lim = system.limits
    old = np.stack([system.joint_min, system.joint_max, system.velocity_max, system.torque_max])
    packed = lim.packed()
    assert packed.shape == (4, 6) and packed.dtype == np.float64 and packed.flags.c_contiguous
    assert np.array_equal(packed, old)  # the kernels' array, bit for bit
    for i, name in enumerate(LIMIT_ROWS):
        assert getattr(lim, name) is not None and np.shares_memory(getattr(lim, name), packed)
        assert np.array_equal(getattr(lim, name), old[i])
    assert lim.packed() is packed


def test_limits_are_frozen_and_round_trip(paper):
    lim = DualArmSystem(paper).limits
    with pytest.raises(dataclasses.FrozenInstanceError):
        lim.tau_max = np.zeros(6)  # type: ignore[misc]
    back = Limits.from_packed(lim.packed())
    assert back.equals(lim) and as_limits(lim) is lim and as_limits(lim.packed()).equals(lim)
    half = lim.rates_scaled(0.5)
    assert np.array_equal(half.q_min, lim.q_min) and np.array_equal(half.q_max, lim.q_max)
    assert np.array_equal(half.qd_max, lim.qd_max * 0.5)
    assert np.array_equal(half.tau_max, lim.tau_max * 0.5)
    with pytest.raises(ValueError, match="6 joints"):
        Limits(np.zeros(5), np.zeros(5), np.zeros(5), np.zeros(5))


def test_code_written_for_the_packed_array_keeps_working(paper):
    """Before the names, ``system.limits`` was the (4, 6) array: indexing, iterating and
    np.asarray read it as they did."""
    lim = DualArmSystem(paper).limits
    assert np.array_equal(lim[3], lim.tau_max) and np.array_equal(lim[2], lim.qd_max)
    assert np.array_equal(lim[:, 0], lim.packed()[:, 0])
    rows = list(lim)
    assert len(rows) == 4 and all(
        np.array_equal(r, p) for r, p in zip(rows, lim.packed(), strict=True)
    )
    assert np.array_equal(np.asarray(lim), lim.packed())
    assert np.array_equal(0.97 * np.asarray(lim)[3], 0.97 * lim.tau_max)
