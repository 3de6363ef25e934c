"""The measures of a run (sim/measures.py) against analytic integrals and scipy's quad.

Tolerance: relative 1e-4 at dt = 1 ms (the method is O(dt²): second-order differences and the
trapezoid rule) on smooth signals; the closed loop's own run is checked for consistency."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from dualarm.sim.measures import OBJECTIVES, Measures, measures_from_arrays

DT = 1e-3
T = 1.5
W = np.array([2.0, 3.0, 1.0])  # rad/s
A = np.array([0.4, 0.2, 0.1])  # rad


def _signals(t):
    qd = A * W * np.cos(np.outer(t, W))  # q = A sin(w t)
    tau = 5.0 * np.sin(np.outer(t, W) + 0.3) + 2.0
    return qd, tau


def test_jerk_matches_the_analytic_integral():
    t = np.linspace(0.0, T, int(round(T / DT)) + 1)
    qd, tau = _signals(t)
    m = measures_from_arrays(t, qd, tau, np.full(3, 10.0), T)
    # q''' = -A w^3 cos(w t): ∫ A² w⁶ cos² = A² w⁶ (T/2 + sin(2 w T)/(4 w))
    exact = np.sum(A**2 * W**6 * (T / 2 + np.sin(2 * W * T) / (4 * W)))
    assert m.jerk == pytest.approx(exact, rel=1e-4)
    assert m.jerk_peak == pytest.approx(np.max(A * W**3), rel=1e-4)


def test_energy_and_losses_match_quad():
    t = np.linspace(0.0, T, int(round(T / DT)) + 1)
    qd, tau = _signals(t)
    tmax = np.array([10.0, 8.0, 6.0])
    m = measures_from_arrays(t, qd, tau, tmax, T)

    def power(s):
        a, b = _signals(np.array([s]))
        return float(np.maximum(a * b, 0.0).sum())

    def loss(s):
        _, b = _signals(np.array([s]))
        return float(((b / tmax) ** 2).sum())

    e, _ = quad(power, 0.0, T, limit=400, epsabs=1e-12)
    ell, _ = quad(loss, 0.0, T, limit=400, epsabs=1e-12)
    assert m.energy == pytest.approx(e, rel=1e-4)
    assert m.losses == pytest.approx(ell, rel=1e-4)
    assert m.duration == T and set(OBJECTIVES) <= set(m.to_dict())


def test_a_failed_run_has_no_measures():
    t = np.linspace(0, 1, 11)
    qd = np.full((11, 6), np.nan)
    m = measures_from_arrays(t, qd, qd, np.ones(6), 1.0)
    assert isinstance(m, Measures) and np.isnan(m.energy) and np.isnan(m.jerk)


def test_closed_loop_run_measures(paper):
    from dualarm.sim import simulate
    from dualarm.trajectory.polynomial import task_trajectory

    ro = simulate(paper, task_trajectory(paper, "quintic", 2.0))
    m = ro.measures
    assert m.duration == pytest.approx(2.0)
    assert m.energy > 0 and m.losses > 0 and m.jerk > 0 and m.jerk_peak > 0
    # slower: less jerk (open loop it scales as T^-5)
    slow = simulate(paper, task_trajectory(paper, "quintic", 3.0)).measures
    assert slow.jerk < m.jerk
