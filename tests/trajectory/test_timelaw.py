"""Time laws along the straight path and exact time stretches (dualarm.trajectory.timelaw).

References: the chain rule (a stretch by λ divides the j-th derivative by λ^j), scipy's BSpline
evaluated directly, and closed-form profiles (constant acceleration, the quintic's
s(u) = 10u³ - 15u⁴ + 6u⁵). Tolerances are rounding of double precision on values of order 1
(1e-12), or state the interpolation error they allow.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import BSpline

from dualarm.errors import SimulationError
from dualarm.trajectory import polynomial_trajectory
from dualarm.trajectory.timelaw import (
    SPLINE_DEGREE,
    along_path,
    hermite_time_law,
    path_phase,
    spline_control_points,
    spline_knots,
    spline_time_law,
    time_scaled,
)

Z0 = np.array([0.54, 1.4, 0.0])
ZF = np.array([1.3, 1.85, np.pi / 6])


def test_time_scaled_is_the_chain_rule():
    """z_λ(t) = z(t/λ): ż_λ = ż/λ, z̈_λ = z̈/λ², for a piecewise reference with t0 != 0."""
    rng = np.random.default_rng(1)
    breaks = np.array([0.3, 0.5, 1.1, 1.4])
    base = along_path("test", Z0, ZF, breaks, rng.normal(size=(3, 6)))
    lam = 1.37
    st = time_scaled(base, lam * base.duration)
    assert st.t0 == base.t0 and st.duration == pytest.approx(lam * base.duration, rel=1e-15)
    t = base.t0 + rng.uniform(0, base.duration, 50)
    z, zd, zdd = base.evaluate(t)
    zs, zds, zdds = st.evaluate(base.t0 + lam * (t - base.t0))
    np.testing.assert_allclose(zs, z, atol=1e-12)
    np.testing.assert_allclose(zds, zd / lam, atol=1e-12)
    np.testing.assert_allclose(zdds, zdd / lam**2, atol=1e-11)
    with pytest.raises(SimulationError):
        time_scaled(base, -1.0)


def test_along_path_follows_the_straight_line():
    breaks, coefs = np.array([0.0, 2.0]), np.array([[0.0, 0.0, 0.75, -0.25]])  # s(t) cubic
    tr = along_path("test", Z0, ZF, breaks, coefs)
    t = np.linspace(0, 2, 9)
    s = 0.75 * t**2 - 0.25 * t**3
    np.testing.assert_allclose(tr(t), Z0 + s[:, None] * (ZF - Z0), atol=1e-13)


def test_hermite_time_law_interpolates_and_is_c2():
    """Through (s, ṡ, s̈) of a constant-acceleration profile ṡ² = 2 a s it reproduces s(t) =
    a t²/2 (the default segment durations are exact there); s, ṡ, s̈ are continuous."""
    a = 2.0
    s = np.linspace(0.0, 1.0, 41)
    sd = np.sqrt(2 * a * s)
    breaks, coefs = hermite_time_law(s, sd, np.full_like(s, a))
    np.testing.assert_allclose(breaks, np.sqrt(2 * s / a), atol=1e-12)
    tr = along_path("test", np.zeros(3), np.ones(3), breaks, coefs)
    t = np.linspace(0, breaks[-1], 1001)
    np.testing.assert_allclose(tr(t)[:, 0], a * t**2 / 2, atol=1e-12)
    # continuity at the inner breaks, from both sides
    left, right = breaks[1:-1] - 1e-9, breaks[1:-1] + 1e-9
    for dl, dr in zip(tr.evaluate(left), tr.evaluate(right), strict=True):
        np.testing.assert_allclose(dl, dr, atol=1e-6)
    with pytest.raises(SimulationError):
        hermite_time_law(s, np.zeros_like(s), np.zeros_like(s))


def test_spline_time_law_matches_scipy_and_rests_at_both_ends():
    free = np.array([0.05, 0.2, 0.1, 0.5, 0.6, 0.8, 0.9, 0.97])  # unsorted on purpose
    T = 1.7
    breaks, coefs = spline_time_law(free, T)
    tr = along_path("spline", np.zeros(3), np.ones(3), breaks, coefs)
    ref = BSpline(spline_knots(len(free)), spline_control_points(free), SPLINE_DEGREE)
    u = np.linspace(0, 1, 501)
    z, zd, zdd = tr.evaluate(u * T)
    np.testing.assert_allclose(z[:, 0], ref(u), atol=1e-12)
    np.testing.assert_allclose(zd[:, 0], ref.derivative()(u) / T, atol=1e-10)
    np.testing.assert_allclose(zdd[:, 0], ref.derivative(2)(u) / T**2, atol=1e-8)
    assert z[0, 0] == pytest.approx(0.0, abs=1e-14) and z[-1, 0] == pytest.approx(1.0, abs=1e-12)
    for d in (zd, zdd):
        assert abs(d[0, 0]) < 1e-10 and abs(d[-1, 0]) < 1e-9
    assert np.all(np.diff(z[:, 0]) >= -1e-14)  # sorted control points: monotone
    assert len(coefs) == len(free) + 1  # one piece per knot interval


def test_path_phase_of_the_quintic():
    """The quintic's time law is s(u) = 10u³ - 15u⁴ + 6u⁵ (eq. 16-17, rest to rest)."""
    T = 1.6
    tr = polynomial_trajectory("quintic", Z0, ZF, T)
    s, sd = path_phase(tr, Z0, ZF, n=201)
    u = np.linspace(0, 1, 201)
    np.testing.assert_allclose(s, 10 * u**3 - 15 * u**4 + 6 * u**5, atol=1e-12)
    np.testing.assert_allclose(sd, (30 * u**2 - 60 * u**3 + 30 * u**4) / T, atol=1e-11)
