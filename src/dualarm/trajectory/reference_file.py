"""A user's own object motion as a reference: a CSV file (or an array) of samples turned into a
C² piecewise polynomial :class:`~dualarm.trajectory.polynomial.Trajectory` the simulator runs.

Columns (one header line of names, then one row per sample, SI units): ``t`` [s], ``x``, ``y``
[m], ``theta`` [rad]; optionally the velocities ``dx``, ``dy`` [m/s], ``dtheta`` [rad/s], and
with them the accelerations ``ddx``, ``ddy`` [m/s²], ``ddtheta`` [rad/s²]. Times are strictly
increasing and counted from the first row (the reference starts at t = 0).

Interpolation, always C² (continuous acceleration, which the controller of eq. 12 feeds
forward):
- poses only: a cubic spline at rest at both ends (zero velocity, "clamped");
- with velocities and accelerations: the quintic Hermite spline through all three
  (``scipy.interpolate.BPoly.from_derivatives``);
- with velocities only: the same, with accelerations from a cubic spline through the
  velocities.

Every mistake is one line naming the file, the line (the header is line 1) and the column.
With a scenario, the first pose must be its task's start within :data:`START_TOLERANCE`: the
robot starts there, so a reference that starts elsewhere would be a step, not a motion.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from dualarm.errors import DualArmError
from dualarm.scenario import Scenario
from dualarm.trajectory.polynomial import Trajectory, from_samples

POSE_COLUMNS = ("t", "x", "y", "theta")
VELOCITY_COLUMNS = ("dx", "dy", "dtheta")
ACCELERATION_COLUMNS = ("ddx", "ddy", "ddtheta")
START_TOLERANCE = 1e-3
"""How far [m, m, rad] the reference's first pose may be from the scenario's task.start."""


def read_reference_csv(path: str | Path) -> tuple[list[str], np.ndarray, list[int]]:
    """(columns, values (N, C), the file's line number of each row) of a reference file,
    validated; DualArmError naming the file, the line and the column otherwise.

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
    t = values[:, 0]
    bad = np.flatnonzero(np.diff(t) <= 0)
    if len(bad):
        line = rows[int(bad[0]) + 1][0]
        raise DualArmError(
            f"{path}: line {line}, column t: times must increase strictly, got "
            f"{t[bad[0] + 1]:g} after {t[bad[0]]:g}"
        )
    return columns, values, [line for line, _ in rows]


def _header(where: str, names: list[str]) -> list[str]:
    """The columns the reference uses, in the canonical order (poses, velocities,
    accelerations); DualArmError for an unknown, repeated or incomplete set of names."""
    known = (*POSE_COLUMNS, *VELOCITY_COLUMNS, *ACCELERATION_COLUMNS)
    for name in names:
        if name not in known:
            raise DualArmError(f"{where}: unknown column {name!r} (known: {', '.join(known)})")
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


def reference_trajectory(
    source: str | Path | np.ndarray,
    scenario: Scenario | None = None,
    *,
    columns: list[str] | None = None,
) -> Trajectory:
    """The C² reference through a file's (or an array's) samples.

    Parameters
    ----------
    source : a CSV path, or an array (N, 4), (N, 7) or (N, 10) with the columns t, x, y, theta
        [, dx, dy, dtheta [, ddx, ddy, ddtheta]] (or those named by ``columns``)
    scenario : when given, the first pose must be its task.start within START_TOLERANCE

    Raises
    ------
    DualArmError (bad input) naming the file, the line and the column.
    """
    if isinstance(source, str | Path):
        cols, values, lines = read_reference_csv(source)
        name, first = str(source), f"line {lines[0]}"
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
    return _from_array(values, cols, "reference")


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
