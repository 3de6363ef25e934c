"""The reference of a result written by ``dualarm optimize --json`` (DESIGN.md §6), rebuilt.

The JSON carries the reference only for the paper's polynomials: ``coefficients`` (per
coordinate, in powers of t - t0) and ``duration`` are the whole cubic or quintic. The other
kinds (topp, spline, free) write ``"coefficients": null`` and describe themselves under
``details`` (the ṡ² spline, the learned plans, the stretch), which is not their reference:
their plan is re-checked from the exported CSV (``optimize --export``), which is.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from dualarm.errors import DualArmError
from dualarm.trajectory.trajectory import Trajectory


def result_trajectory(path: str | Path) -> tuple[Trajectory, str]:
    """(the reference, its kind) of an ``optimize --json`` result; DualArmError (exit 2)
    naming the file and the key when the file is not one, or carries no reference."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8-sig"))
    except FileNotFoundError:
        raise DualArmError(f"{path}: no such result file") from None
    except IsADirectoryError:
        raise DualArmError(f"{path}: is a directory, not a result file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DualArmError(f"{path}: cannot read the result file: {exc}") from None
    except json.JSONDecodeError as exc:
        raise DualArmError(f"{path}: not JSON (line {exc.lineno}: {exc.msg})") from None
    if not isinstance(data, dict) or "trajectory" not in data or "duration" not in data:
        raise DualArmError(
            f"{path}: not a result of dualarm optimize --json (no trajectory and duration)"
        )
    kind = str(data["trajectory"])
    coefficients = data.get("coefficients")
    if coefficients is None:
        raise DualArmError(
            f"{path}: a {kind} result carries no reference (coefficients: null; its details "
            "describe the search, not the motion): export the plan with optimize --export "
            "FILE.csv and give --plan FILE.csv"
        )
    duration = data["duration"]
    if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
        raise DualArmError(f"{path}: duration must be a number > 0 s, got {duration!r}")
    try:
        rows = [coefficients[c] for c in ("x", "y", "theta")]
        coefs = np.array(rows, dtype=float)
    except (KeyError, TypeError, ValueError):
        raise DualArmError(
            f"{path}: coefficients must hold x, y and theta, each a list of numbers"
        ) from None
    if coefs.ndim != 2 or not np.all(np.isfinite(coefs)):
        raise DualArmError(f"{path}: coefficients must be finite lists of one length")
    return Trajectory(kind, np.array([0.0, float(duration)]), coefs[None]), kind
