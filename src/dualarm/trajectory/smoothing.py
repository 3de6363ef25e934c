"""Fit, don't interpolate: a reference through dense samples written at ordinary precision.

A C² spline through every sample differentiates the rounding of the printed digits twice: a
pose written to 6 decimals carries a rounding error of standard deviation
σ = 1e-6 / sqrt(12) ≈ 2.9e-7 m, and its second difference at a spacing h = 1 ms is an
acceleration noise of about sqrt(6) σ / h² ≈ 0.7 m/s², as large as the motion's own
acceleration. The controller of eq. 12 feeds that acceleration forward, so the torque follows
the noise.

:func:`rounding_noise` estimates that noise from the printed precision (the smallest digit of
each value, :func:`printed_quantum`) and compares it with the motion's acceleration scale
(range / duration²); :func:`smoothing_fit` fits a quintic smoothing spline whose weighted
residual matches the noise (FITPACK's ``UnivariateSpline`` with weights 1/σ and s = N: the
expected sum of the squared weighted residuals of the true motion), instead of passing through
every sample. The fit is C⁴; it is returned as the quintic Hermite spline through its values,
velocities and accelerations at its knots, which is the same piecewise quintic exactly.

Units: t [s], poses [m, m, rad], noise in the poses' units, accelerations [m/s², rad/s²].
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

SMOOTH_ABOVE = 1e-3
"""Auto-smoothing fits when the rounding noise an interpolation would put into the
accelerations exceeds this fraction of the motion's acceleration scale (range / T²) in some
coordinate: below it the noise moves the torque by less than about 0.1 % of the motion's."""
NOISY_ABOVE = 1e-2
"""An interpolation's derivatives "look like noise" above this fraction (1 %): warned."""


def printed_quantum(text: str) -> float:
    """The value of the last printed digit of a number's text: ``"1.400000"`` -> 1e-6,
    ``"2.5e-03"`` -> 1e-4, ``"12"`` -> 1. Its rounding error is uniform in ± half of it."""
    s = text.strip().lstrip("+-").lower()
    mantissa, _, exponent = s.partition("e")
    decimals = len(mantissa.partition(".")[2])
    try:
        exp = int(exponent) if exponent else 0
    except ValueError:
        return math.nan
    return 10.0 ** (exp - decimals)


@dataclass(frozen=True)
class RoundingNoise:
    """What the printed precision of a reference's poses does to an interpolation.

    sigma : (3,) standard deviation of the rounding error of x, y, theta [m, m, rad]
        (the median printed quantum / sqrt(12))
    acceleration : (3,) the acceleration noise an interpolating spline shows, sqrt(6) σ / h²
        with h the median sample spacing [m/s², m/s², rad/s²]
    ratios : (3,) acceleration / (range / T²) per coordinate (0 for one that does not move)
    """

    sigma: tuple[float, float, float]
    acceleration: tuple[float, float, float]
    ratios: tuple[float, float, float]

    @property
    def ratio(self) -> float:
        """The largest of ``ratios``: the noise relative to the motion's acceleration scale."""
        return max(self.ratios)

    @property
    def worst(self) -> int:
        """The coordinate (0 x, 1 y, 2 theta) of the largest ratio."""
        return int(np.argmax(self.ratios))

    @property
    def dense(self) -> bool:
        """True when an interpolation's accelerations carry more than SMOOTH_ABOVE noise."""
        return self.ratio > SMOOTH_ABOVE

    @property
    def noisy(self) -> bool:
        """True when an interpolation's derivatives look like noise (NOISY_ABOVE)."""
        return self.ratio > NOISY_ABOVE


def rounding_noise(t: np.ndarray, z: np.ndarray, sigma: np.ndarray) -> RoundingNoise:
    """The noise an interpolation of poses z (N, 3) at times t (N,) shows, for a rounding
    error of standard deviation ``sigma`` (3,) [m, m, rad]."""
    t = np.asarray(t, dtype=float)
    z = np.asarray(z, dtype=float)
    sig = np.asarray(sigma, dtype=float)
    h = float(np.median(np.diff(t)))
    T = float(t[-1] - t[0])
    acc = math.sqrt(6.0) * sig / h**2
    span = z.max(axis=0) - z.min(axis=0)
    ratios = np.zeros(3)
    moving = span > 0
    ratios[moving] = acc[moving] / (span[moving] / T**2)

    def three(a: np.ndarray) -> tuple[float, float, float]:
        return float(a[0]), float(a[1]), float(a[2])

    return RoundingNoise(three(sig), three(acc), three(ratios))


def sample_sigma(quanta: np.ndarray) -> np.ndarray:
    """(N, 3) the rounding error's standard deviation of each sample from its printed quantum
    (N, 3), capped at its column's median (a value that happens to be round, "1.3" in a file
    of 6 significant digits, is not less precise than its neighbours)."""
    q = np.asarray(quanta, dtype=float)
    median = np.median(q, axis=0)
    return np.minimum(q, median) / math.sqrt(12.0)


def smoothing_fit(
    t: np.ndarray, z: np.ndarray, sigma: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The quintic smoothing spline of poses z (N, 3) at times t (N,), noise ``sigma`` (N, 3)
    or (3,) [m, m, rad]: weights 1/σ, weighted residual sum N (FITPACK's ``s``).

    Returns
    -------
    (knots (K,), z, ż, z̈ (K, 3)) of the fit at the union of the three coordinates' knots; the
    quintic Hermite spline through them is the fit, piece by piece.
    """
    from scipy.interpolate import UnivariateSpline

    t = np.asarray(t, dtype=float)
    z = np.asarray(z, dtype=float)
    sig = np.broadcast_to(np.asarray(sigma, dtype=float), z.shape)
    splines = []
    for k in range(3):
        w = 1.0 / np.maximum(sig[:, k], np.finfo(float).tiny)
        with warnings.catch_warnings():
            # FITPACK warns when it cannot reach s with its knot budget: the fit is then the
            # closest it found, which is what we want
            warnings.simplefilter("ignore")
            splines.append(UnivariateSpline(t, z[:, k], w=w, k=5, s=float(len(t))))
    knots = np.unique(np.concatenate([s.get_knots() for s in splines]))
    values = [
        np.column_stack([s.derivative(d)(knots) if d else s(knots) for s in splines])
        for d in range(3)
    ]
    return knots, values[0], values[1], values[2]
