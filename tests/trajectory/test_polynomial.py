"""Reference polynomials (eq. 14-17) against the paper's printed coefficients and their own
boundary conditions."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dualarm.errors import SimulationError
from dualarm.trajectory import from_samples, polynomial_trajectory

Z0 = [0.54, 1.4, 0.0]
ZF = [1.3, 1.85, np.pi / 6]


def test_paper_cubic_coefficients():
    # The paper prints 4 decimals (x = 0,54 + 0,1385 t² - 0,0228 t³ ...) for T_f = 4.05724 s.
    c = polynomial_trajectory("cubic", Z0, ZF, 4.05724).coefficients
    printed = [[0.54, 0, 0.1385, -0.0228], [1.4, 0, 0.082, -0.0135], [0, 0, 0.0954, -0.0157]]
    np.testing.assert_array_equal(np.round(c, 4), printed)


def test_paper_quintic_coefficients():
    # T_f = 2.5771 s: x = 0,54 + 0,4440 t³ - 0,2585 t⁴ + 0,0401 t⁵ (4 printed decimals).
    c = polynomial_trajectory("quintic", Z0, ZF, 2.5771).coefficients
    printed = [
        [0.54, 0, 0, 0.4440, -0.2585, 0.0401],
        [1.4, 0, 0, 0.2629, -0.1530, 0.0238],
        [0, 0, 0, 0.3059, -0.1781, 0.0276],
    ]
    np.testing.assert_array_equal(np.round(c, 4), printed)


vec = st.lists(st.floats(-2, 2, allow_nan=False), min_size=3, max_size=3).map(np.array)


@settings(max_examples=60, deadline=None)
@given(z0=vec, zf=vec, v0=vec, vf=vec, a0=vec, af=vec, T=st.floats(0.2, 10.0), t0=st.floats(-2, 2))
def test_boundary_conditions_hold(z0, zf, v0, vf, a0, af, T, t0):
    # Boundary values are met to round-off: 1e-9 relative to the size of the data.
    scale = 1 + max(np.abs(np.concatenate([z0, zf, v0, vf, a0, af])).max(), 1.0) * (1 + T) ** 2
    q = polynomial_trajectory(
        "quintic",
        z0,
        zf,
        T,
        start_velocity=v0,
        goal_velocity=vf,
        start_acceleration=a0,
        goal_acceleration=af,
        t0=t0,
    )
    z, zd, zdd = q.evaluate(np.array([t0, t0 + T]))
    for got, want in ((z, [z0, zf]), (zd, [v0, vf]), (zdd, [a0, af])):
        np.testing.assert_allclose(got, want, atol=1e-9 * scale)
    c = polynomial_trajectory("cubic", z0, zf, T, start_velocity=v0, goal_velocity=vf, t0=t0)
    z, zd, _ = c.evaluate(np.array([t0, t0 + T]))
    np.testing.assert_allclose(z, [z0, zf], atol=1e-9 * scale)
    np.testing.assert_allclose(zd, [v0, vf], atol=1e-9 * scale)


def test_derivatives_match_finite_differences():
    tr = polynomial_trajectory("quintic", Z0, ZF, 2.0, start_velocity=[0.1, 0, 0])
    t = np.linspace(0.1, 1.9, 7)
    h = 1e-6
    _, zd, zdd = tr.evaluate(t)
    # central differences: truncation O(h²) ~ 1e-12, round-off ~ 1e-16/h = 1e-10
    np.testing.assert_allclose(zd, (tr(t + h) - tr(t - h)) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(
        zdd, (tr.evaluate(t + h)[1] - tr.evaluate(t - h)[1]) / (2 * h), atol=1e-7
    )


def test_holds_at_rest_outside_the_motion():
    tr = polynomial_trajectory("cubic", Z0, ZF, 2.0)
    z, zd, zdd = tr.evaluate(np.array([-1.0, 3.0]))
    np.testing.assert_allclose(z, [Z0, ZF], atol=1e-15)
    assert not zd.any() and not zdd.any()


def test_sampled_spline_interpolates():
    t = np.linspace(0, 1, 11)
    z = np.stack([np.sin(t), t**2, np.cos(t)], axis=1)
    tr = from_samples(t, z)
    np.testing.assert_allclose(tr(t), z, atol=1e-14)  # interpolation is exact at the knots
    assert tr.duration == pytest.approx(1.0)


@pytest.mark.parametrize("T", [0.0, -1.0, np.inf, np.nan])
def test_bad_duration(T):
    with pytest.raises(SimulationError, match="duration"):
        polynomial_trajectory("quintic", Z0, ZF, T)


def test_bad_kind_and_vector():
    with pytest.raises(SimulationError, match="kind"):
        polynomial_trajectory("septic", Z0, ZF, 1.0)
    with pytest.raises(SimulationError, match="start"):
        polynomial_trajectory("cubic", [0, 1], ZF, 1.0)
