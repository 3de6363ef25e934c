"""A user's own object motion as a reference: a CSV file (or an array) of samples turned into a
C² piecewise polynomial :class:`~dualarm.trajectory.polynomial.Trajectory` the simulator runs.

Columns (one header line of names, then one row per sample, SI units): ``t`` [s], ``x``, ``y``
[m], ``theta`` [rad]; optionally the velocities ``dx``, ``dy`` [m/s], ``dtheta`` [rad/s], and
with them the accelerations ``ddx``, ``ddy`` [m/s²], ``ddtheta`` [rad/s²]. Times are strictly
increasing and counted from the first row (the reference starts at t = 0).

Interpolation, always C² (continuous acceleration, which the controller of eq. 12 feeds
forward):
- dense samples at ordinary precision (``smooth="auto"``, the default, when rounding to the
  printed digits would put more than 0.1 % noise into the accelerations): a quintic smoothing
  spline of the poses fitted to that precision (:mod:`dualarm.trajectory.smoothing`); any
  derivative columns are then not used;
- poses only: a cubic spline at rest at both ends (zero velocity, "clamped");
- with velocities and accelerations: the quintic Hermite spline through all three
  (``scipy.interpolate.BPoly.from_derivatives``);
- with velocities only: the same, with accelerations from a cubic spline through the
  velocities.

The other columns of an exported plan (``q_i_j``, ``dq_i_j``, ``ddq_i_j``, ``tau_i_j``,
``fint_i_fx|fy|m``: :data:`EXPORTED_COLUMN`) are accepted and not used: the reference is the
object motion, the joint reference and torque follow from it. Any other name is an error.

Every mistake is one line naming the file, the line (the header is line 1) and the column.
With a scenario, the first pose must be its task's start within :data:`START_TOLERANCE`: the
robot starts there, so a reference that starts elsewhere would be a step, not a motion.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dualarm.errors import DualArmError
from dualarm.scenario import Scenario
from dualarm.trajectory.polynomial import from_samples
from dualarm.trajectory.smoothing import (
    RoundingNoise,
    printed_quantum,
    rounding_noise,
    sample_sigma,
    smoothing_fit,
)
from dualarm.trajectory.trajectory import Trajectory

POSE_COLUMNS = ("t", "x", "y", "theta")
VELOCITY_COLUMNS = ("dx", "dy", "dtheta")
ACCELERATION_COLUMNS = ("ddx", "ddy", "ddtheta")
EXPORTED_COLUMN = re.compile(r"(?:q|dq|ddq|tau)_[12]_[123]|fint_[12]_(?:fx|fy|m)")
"""The other columns of an exported plan (DESIGN.md §10, §13: joint reference, feed-forward
torque, internal wrench): accepted and not used, so that an exported plan reads as it is."""
MIN_STEPS = 10
"""Fewest simulation steps (of the scenario's simulation.dt) a reference may span, as a
``--duration`` (``dualarm simulate``)."""
START_TOLERANCE = 1e-3
"""How far [m, m, rad] the reference's first pose may be from the scenario's task.start."""


@dataclass(frozen=True, eq=False)
class ReferenceSamples:
    """A reference file's samples.

    columns : the columns used, canonical order (t, x, y, theta, then any derivatives)
    values : (N, C) their values in SI units
    lines : (N,) the file's line number of each row
    quanta : (N, 3) the value of the last printed digit of x, y, theta [m, m, rad]
    """

    columns: list[str]
    values: np.ndarray
    lines: list[int]
    quanta: np.ndarray


@dataclass(frozen=True)
class ReferenceFit:
    """How samples became a reference.

    method : "interpolated" or "smoothed"
    noise : the rounding noise of the poses (None for an array without a given noise level)
    note : one line for the user (``note: ...`` when smoothed, ``warning: ...`` when an
        interpolation's derivatives look like noise), or None
    """

    method: str
    noise: RoundingNoise | None
    note: str | None


def read_reference_csv(path: str | Path) -> ReferenceSamples:
    """The samples of a reference file, validated; DualArmError naming the file, the line and
    the column otherwise.

    Columns are found by name, in any order (``y,x,theta,t`` is the same motion as
    ``t,x,y,theta``); ``columns`` lists them in the order of ``values``, always
    ``t, x, y, theta`` first, then the velocities and accelerations when given. A UTF-8
    byte-order mark before the header is accepted.
    """
    path = Path(path)
    if path.is_dir():
        raise DualArmError(f"{path}: is a directory, not a reference file")
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            lines = [row for row in csv.reader(fh)]
    except FileNotFoundError:
        raise DualArmError(f"{path}: no such reference file") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise DualArmError(f"{path}: cannot read the reference file: {exc}") from None
    numbered = [(i + 1, row) for i, row in enumerate(lines) if any(c.strip() for c in row)]
    if not numbered:
        raise DualArmError(f"{path}: empty file (expected a header line {','.join(POSE_COLUMNS)})")
    names = [c.strip() for c in numbered[0][1]]
    columns = _header(f"{path}: line 1", names)
    where = [names.index(c) for c in columns]  # position of each used column in a row
    rows = numbered[1:]
    if len(rows) < 2:
        raise DualArmError(f"{path}: needs at least 2 rows of samples, got {len(rows)}")
    values = np.empty((len(rows), len(columns)))
    quanta = np.empty((len(rows), 3))
    for r, (line, row) in enumerate(rows):
        if len(row) != len(names):
            raise DualArmError(f"{path}: line {line}: expected {len(names)} values, got {len(row)}")
        for c, (name, i) in enumerate(zip(columns, where, strict=True)):
            text = row[i]
            try:
                v = float(text)
            except ValueError:
                v = math.nan
                if text.strip().lower() != "nan":
                    raise DualArmError(
                        f"{path}: line {line}, column {name}: {text.strip()!r} is not a number"
                    ) from None
            if not math.isfinite(v):
                raise DualArmError(f"{path}: line {line}, column {name}: must be finite, got {v}")
            values[r, c] = v
            if 1 <= c <= 3:
                quanta[r, c - 1] = printed_quantum(text)
    t = values[:, 0]
    bad = np.flatnonzero(np.diff(t) <= 0)
    if len(bad):
        line = rows[int(bad[0]) + 1][0]
        raise DualArmError(
            f"{path}: line {line}, column t: times must increase strictly, got "
            f"{t[bad[0] + 1]:g} after {t[bad[0]]:g}"
        )
    return ReferenceSamples(columns, values, [line for line, _ in rows], quanta)


def _header(where: str, names: list[str]) -> list[str]:
    """The columns the reference uses, in the canonical order (poses, velocities,
    accelerations); DualArmError for an unknown, repeated or incomplete set of names."""
    known = (*POSE_COLUMNS, *VELOCITY_COLUMNS, *ACCELERATION_COLUMNS)
    for name in names:
        if name not in known and not EXPORTED_COLUMN.fullmatch(name):
            raise DualArmError(
                f"{where}: unknown column {name!r} (known: {', '.join(known)}, and the "
                "q_i_j, dq_i_j, ddq_i_j, tau_i_j, fint_i_fx|fy|m of an exported plan, not used)"
            )
    if len(set(names)) != len(names):
        raise DualArmError(f"{where}: a column appears twice in {','.join(names)}")
    for group, needs in (
        (POSE_COLUMNS, ()),
        (VELOCITY_COLUMNS, ()),
        (ACCELERATION_COLUMNS, VELOCITY_COLUMNS),
    ):
        have = [c for c in group if c in names]
        if group is POSE_COLUMNS and len(have) < len(group):
            missing = ", ".join(c for c in group if c not in names)
            raise DualArmError(f"{where}: missing column(s) {missing}")
        if have and len(have) < len(group):
            missing = ", ".join(c for c in group if c not in names)
            raise DualArmError(
                f"{where}: {', '.join(have)} given without {missing} (give all of "
                f"{', '.join(group)} or none)"
            )
        if have and any(c not in names for c in needs):
            raise DualArmError(f"{where}: accelerations need the velocities {', '.join(needs)} too")
    return [c for c in known if c in names]


def _from_array(values: np.ndarray, columns: list[str], label: str) -> Trajectory:
    col = {name: values[:, i] for i, name in enumerate(columns)}
    t = col["t"] - col["t"][0]
    z = np.column_stack([col[c] for c in POSE_COLUMNS[1:]])
    if "dx" not in col:
        return from_samples(t, z, kind=label)
    zd = np.column_stack([col[c] for c in VELOCITY_COLUMNS])
    if "ddx" in col:
        zdd = np.column_stack([col[c] for c in ACCELERATION_COLUMNS])
    else:
        from scipy.interpolate import CubicSpline

        zdd = CubicSpline(t, zd, axis=0).derivative()(t)
    return quintic_hermite(t, z, zd, zdd, kind=label)


def quintic_hermite(
    t: np.ndarray, z: np.ndarray, zd: np.ndarray, zdd: np.ndarray, kind: str = "reference"
) -> Trajectory:
    """The piecewise quintic through z, ż, z̈ (N, 3) at t (N,): C² by construction."""
    from scipy.interpolate import BPoly, PPoly

    pieces = []
    for k in range(3):
        yi = np.stack([z[:, k], zd[:, k], zdd[:, k]], axis=1)
        pp = PPoly.from_bernstein_basis(BPoly.from_derivatives(t, yi))
        pieces.append(pp.c[::-1].T)  # (P, 6) ascending powers of (t - t_k)
    return Trajectory(kind, np.asarray(t, dtype=float).copy(), np.stack(pieces, axis=1))


Smooth = str | float
"""``"auto"`` (fit when the printed precision calls for it), ``"off"`` (interpolate) or the
standard deviation of the poses' noise [m, rad] to fit to."""


def parse_smooth(text: str | float) -> Smooth:
    """``--smooth``: ``auto``, ``off`` or a noise level > 0 [m, rad]; DualArmError otherwise."""
    if isinstance(text, str) and text.strip().lower() in ("auto", "off"):
        return text.strip().lower()
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise DualArmError(
            f"--smooth must be auto, off or the poses' noise level > 0 [m, rad], got {text!r}"
        )
    return value


def reference_trajectory(
    source: str | Path | np.ndarray,
    scenario: Scenario | None = None,
    *,
    columns: list[str] | None = None,
    smooth: Smooth = "auto",
) -> Trajectory:
    """The C² reference through (or, for dense samples, fitted to) a file's or an array's
    samples; :func:`reference_fit` also says how it was made."""
    return reference_fit(source, scenario, columns=columns, smooth=smooth)[0]


def reference_fit(
    source: str | Path | np.ndarray,
    scenario: Scenario | None = None,
    *,
    columns: list[str] | None = None,
    smooth: Smooth = "auto",
) -> tuple[Trajectory, ReferenceFit]:
    """The C² reference of a file's (or an array's) samples, and how it was made.

    Parameters
    ----------
    source : a CSV path, or an array (N, 4), (N, 7) or (N, 10) with the columns t, x, y, theta
        [, dx, dy, dtheta [, ddx, ddy, ddtheta]] (or those named by ``columns``, any order)
    scenario : when given, the first pose must be its task.start within START_TOLERANCE
    smooth : ``"auto"``: a file's dense samples at ordinary precision are fitted by a quintic
        smoothing spline to their printed precision (:mod:`dualarm.trajectory.smoothing`),
        others interpolated; ``"off"``: always interpolated; a number: fitted to that noise
        level (standard deviation [m, m, rad] of the poses)

    Raises
    ------
    DualArmError (bad input) naming the file, the line and the column.
    """
    smooth = parse_smooth(smooth)
    quanta: np.ndarray | None = None
    if isinstance(source, str | Path):
        samples = read_reference_csv(source)
        cols, values, quanta = samples.columns, samples.values, samples.quanta
        name, first = str(source), f"line {samples.lines[0]}"
    else:
        values = np.asarray(source, dtype=float)
        widths = {4: 1, 7: 2, 10: 3}
        if values.ndim != 2 or (columns is None and values.shape[1] not in widths):
            raise DualArmError(
                f"a reference array must have shape (N, 4), (N, 7) or (N, 10), got {values.shape}"
            )
        groups = (POSE_COLUMNS, VELOCITY_COLUMNS, ACCELERATION_COLUMNS)
        name, first = "the reference array", "row 0"
        if columns is None:
            cols = [c for g in groups[: widths[values.shape[1]]] for c in g]
        else:
            given = [str(c).strip() for c in columns]
            if len(given) != values.shape[1]:
                raise DualArmError(
                    f"{name}: {len(given)} column names for {values.shape[1]} columns"
                )
            cols = _header(f"{name}: columns", given)
            values = values[:, [given.index(c) for c in cols]]
        if len(values) < 2 or not np.all(np.isfinite(values)):
            raise DualArmError(f"{name} needs at least 2 rows of finite numbers")
        if not np.all(np.diff(values[:, 0]) > 0):
            raise DualArmError(f"{name}: times (column t) must increase strictly")
    if scenario is not None:
        check_start(f"{name}: {first}", dict(zip(cols, values[0], strict=True)), scenario)
        dt = scenario.simulation.dt
        span = float(values[-1, 0] - values[0, 0])
        if span < MIN_STEPS * dt:
            raise DualArmError(
                f"{name}: the reference lasts {span:g} s, shorter than {MIN_STEPS} simulation "
                f"steps of simulation.dt = {dt:g} s (as a --duration must be)"
            )
    t = values[:, 0] - values[0, 0]
    z = values[:, 1:4]
    if isinstance(smooth, float):
        sigma = np.full(z.shape, smooth)
    elif quanta is not None:
        sigma = sample_sigma(quanta)
    else:
        sigma = None
    noise = None if sigma is None else rounding_noise(t, z, np.median(sigma, axis=0))
    fit = smooth == "auto" and noise is not None and noise.dense
    if isinstance(smooth, float) or fit:
        assert sigma is not None and noise is not None
        knots, zk, zdk, zddk = smoothing_fit(t, z, sigma)
        reference = quintic_hermite(knots, zk, zdk, zddk, kind="reference")
        return reference, ReferenceFit(
            "smoothed", noise, _smoothed_note(name, t, noise, cols, not isinstance(smooth, float))
        )
    note = None
    if noise is not None and noise.noisy and quanta is not None:
        note = (
            f"warning: {name}: the interpolated accelerations are mostly rounding noise "
            f"({_noise_text(t, noise)}): leave --smooth at auto to fit the samples instead"
        )
    return _from_array(values, cols, "reference"), ReferenceFit("interpolated", noise, note)


def _noise_text(t: np.ndarray, noise: RoundingNoise, printed: bool = True) -> str:
    """'0.71 m/s² in x, 629 % of its range / T², from values printed to 1e-06 at 1000 Hz'"""
    k = noise.worst
    unit = "rad/s²" if k == 2 else "m/s²"
    rate = 1.0 / float(np.median(np.diff(t)))
    source = (
        f"values printed to {math.sqrt(12.0) * noise.sigma[k]:.3g}"
        if printed
        else f"noise {noise.sigma[k]:.3g}"
    )
    return (
        f"{noise.acceleration[k]:.2g} {unit} in {POSE_COLUMNS[k + 1]}, "
        f"{100 * noise.ratios[k]:.3g} % of its range / T², from {source} at {rate:.4g} Hz"
    )


def _smoothed_note(
    name: str, t: np.ndarray, noise: RoundingNoise, cols: list[str], printed: bool
) -> str:
    unused = [c for c in cols if c not in POSE_COLUMNS]
    what = "the poses' printed precision" if printed else "the given noise level"
    return (
        f"note: {name}: fitted a smoothing spline to {what}: an interpolation's "
        f"accelerations would carry {_noise_text(t, noise, printed)}"
        + (f"; the columns {','.join(unused)} are not used" if unused else "")
        + " (--smooth off interpolates)"
    )


def check_start(where: str, first: dict[str, float], scenario: Scenario) -> None:
    """DualArmError when the first pose is not the scenario's task.start (START_TOLERANCE)."""
    start = np.asarray(scenario.task.start, dtype=float)
    source = scenario.source or scenario.name
    for k, col in enumerate(POSE_COLUMNS[1:]):
        if abs(first[col] - start[k]) > START_TOLERANCE:
            raise DualArmError(
                f"{where}, column {col}: the reference starts at {first[col]:.6g}, but the "
                f"robot starts at task.start {col} = {start[k]:.6g} ({source}; tolerance "
                f"{START_TOLERANCE:g}): make them agree"
            )
