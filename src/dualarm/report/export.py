"""Atomic output files: text, strict JSON, CSV, figures, and the rollout table.

Every writer goes through :func:`atomic_path`: the data is written to a hidden temporary file
in the target's directory and renamed over the target only when writing succeeded, so an
interrupted or failing run never leaves a partial file (and never destroys an older good one).
A path that cannot be written raises :class:`dualarm.errors.OutputError` with a one-line
message naming the path and the reason.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import uuid
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from dualarm.errors import OutputError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from dualarm.sim.simulate import Rollout

PathLike = str | os.PathLike[str]

__all__ = [
    "atomic_path",
    "check_writable",
    "ensure_dir",
    "jsonable",
    "rollout_columns",
    "rollout_csv",
    "rollout_table",
    "save_figure_atomic",
    "write_csv_atomic",
    "write_json_atomic",
    "write_text_atomic",
]


def _reason(exc: BaseException) -> str:
    """One-line reason of an OSError (or any exception)."""
    if isinstance(exc, OSError) and exc.strerror:
        text = exc.strerror
    else:
        text = str(exc) or type(exc).__name__
    return " ".join(text.split())


def _dir_problem(p: Path) -> str | None:
    """Create directory ``p`` if needed; the reason it cannot be used, or None."""
    if p.exists() and not p.is_dir():
        return f"{p} exists and is not a directory"
    try:
        p.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        return f"a parent of {p} exists and is not a directory"
    except NotADirectoryError:
        return f"a parent of {p} is not a directory"
    except OSError as exc:
        return f"cannot create directory {p}: {_reason(exc)}"
    if not os.access(p, os.W_OK | os.X_OK):
        return f"directory {p} is not writable: permission denied"
    return None


def ensure_dir(path: PathLike) -> Path:
    """Create directory ``path`` (and its parents) if needed; returns it as a Path.

    Raises
    ------
    OutputError : ``path`` (or a parent) exists and is not a directory, or cannot be created
        or written (permission denied, read-only file system, ...).
    """
    p = Path(path)
    problem = _dir_problem(p)
    if problem is not None:
        raise OutputError(f"cannot use output directory {p}: {problem}")
    return p


def check_writable(path: PathLike, *, directory: bool = False) -> Path:
    """Check, before any work, that ``path`` can be written later: a file whose directory
    takes a new file (probed by creating and removing an empty hidden one, which catches
    /proc, read-only mounts and permissions alike), or with ``directory`` a directory (created
    when missing) that does.

    Raises
    ------
    OutputError naming the path and the reason.
    """
    target = Path(path)
    if directory:
        folder = ensure_dir(target)
        what = f"cannot use output directory {target}"
    else:
        if target.is_dir():
            raise OutputError(f"cannot write {target}: it is a directory")
        folder = target.parent
        problem = _dir_problem(folder)
        if problem is not None:
            raise OutputError(f"cannot write {target}: {problem}")
        what = f"cannot write {target}"
    probe = folder / f".dualarm-probe.{os.getpid()}.{uuid.uuid4().hex[:8]}"
    try:
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    except OSError as exc:
        raise OutputError(f"{what}: {_reason(exc)}") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        probe.unlink()
    return target


@contextlib.contextmanager
def atomic_path(path: PathLike, suffix: str = ".tmp") -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it to ``path`` when the block succeeds.

    The parent directory is created when missing. The temporary file (created empty, with the
    usual umask permissions) is removed on any exception, KeyboardInterrupt included, and the
    exception propagates; an OSError while writing or renaming becomes OutputError.

    Parameters
    ----------
    path : the target file
    suffix : ending of the temporary name (a writer that picks the format from the file name,
        e.g. Pillow, needs the target's real suffix here)
    """
    target = Path(path)
    if target.is_dir():
        raise OutputError(f"cannot write {target}: it is a directory")
    parent = target.parent
    problem = _dir_problem(parent)
    if problem is not None:
        raise OutputError(f"cannot write {target}: {problem}")
    tmp = parent / f".{target.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}{suffix}"
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    except OSError as exc:
        raise OutputError(f"cannot write {target}: {_reason(exc)}") from None
    os.close(fd)
    try:
        try:
            yield tmp
            os.replace(tmp, target)
        except OSError as exc:
            raise OutputError(f"cannot write {target}: {_reason(exc)}") from None
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def write_text_atomic(path: PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def jsonable(obj: Any) -> Any:
    """``obj`` as plain JSON data: numpy scalars and arrays become Python numbers and lists,
    NaN and ±inf become None, tuples become lists, dataclasses become dicts, paths strings.

    Raises
    ------
    TypeError : an object with no JSON form.
    """
    if obj is None or isinstance(obj, bool | str):
        return obj
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "biuf":
            return jsonable(obj.tolist())
        return [jsonable(v) for v in obj.tolist()]
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if isinstance(obj, list | tuple | set | frozenset):
        return [jsonable(v) for v in obj]
    if isinstance(obj, complex | np.complexfloating):
        raise TypeError(f"complex value {obj!r} has no JSON form")
    raise TypeError(f"object of type {type(obj).__name__} has no JSON form")


def write_json_atomic(path: PathLike, obj: Any) -> Path:
    """Write ``obj`` as strict JSON (indent 2, NaN/inf as null, see :func:`jsonable`)."""
    text = json.dumps(jsonable(obj), indent=2, allow_nan=False, ensure_ascii=False)
    return write_text_atomic(path, text + "\n")


def write_csv_atomic(
    path: PathLike, header: Sequence[str], rows: np.ndarray, fmt: str = "%.10g"
) -> Path:
    """Write a numeric table as CSV: one header line, then one line per row of ``rows`` (N, M).

    Non-finite values are written as ``nan``/``inf``/``-inf``.
    """
    header = [str(h) for h in header]
    for h in header:
        if not h or any(c in h for c in ',"\n\r'):
            raise ValueError(f"bad CSV column name {h!r}")
    data = np.asarray(rows, dtype=float)
    if data.ndim == 1 and len(header) == 1:
        data = data[:, None]
    if data.ndim != 2 or data.shape[1] != len(header):
        raise ValueError(f"rows of shape {data.shape} do not match {len(header)} columns")
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as fh:
        fh.write(",".join(header) + "\n")
        if len(data):
            np.savetxt(fh, data, fmt=fmt, delimiter=",")
    return Path(path)


def save_figure_atomic(fig: Figure, path: PathLike, dpi: int = 120) -> Path:
    """Save a matplotlib figure atomically; the format comes from the suffix of ``path``."""
    fmt = Path(path).suffix.lstrip(".").lower() or "png"
    supported = fig.canvas.get_supported_filetypes()
    if fmt not in supported:
        raise OutputError(
            f"cannot write {path}: unknown figure format {fmt!r} "
            f"(use one of {', '.join(sorted(supported))})"
        )
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi)
    return Path(path)


# ---- the rollout table ----------------------------------------------------------------------
def _joint_names(prefix: str) -> list[str]:
    """``prefix_i_j`` for arm i and joint j, the naming of the exported plan (DESIGN.md §10)."""
    return [f"{prefix}_{arm}_{joint}" for arm in (1, 2) for joint in (1, 2, 3)]


def rollout_columns() -> list[str]:
    """Column names of :func:`rollout_table` (units in :func:`rollout_csv`)."""
    return [
        "t",
        "x",
        "y",
        "theta",
        "x_ref",
        "y_ref",
        "theta_ref",
        *_joint_names("q"),
        *_joint_names("dq"),
        *_joint_names("tau"),
        *_joint_names("tau_applied"),
        "fx_1",
        "fy_1",
        "m_1",
        "fx_2",
        "fy_2",
        "m_2",
        "f_1",
        "lambda_1",
        "f_2",
        "lambda_2",
        "V",
    ]


def rollout_table(rollout: Rollout) -> tuple[list[str], np.ndarray]:
    """(header, rows (N, 42)) of a rollout, one row per sample; see :func:`rollout_csv`."""
    c = rollout.contact
    rows = np.column_stack(
        [
            rollout.t,
            rollout.z,
            rollout.z_ref,
            rollout.q,
            rollout.qd,
            rollout.tau,
            rollout.tau_applied,
            rollout.wrench,
            c[:, 0, 0],
            c[:, 0, 1],
            c[:, 1, 0],
            c[:, 1, 1],
            rollout.V,
        ]
    )
    return rollout_columns(), rows


def rollout_csv(rollout: Rollout, path: PathLike) -> Path:
    """Write a rollout as CSV, one row per sample.

    Columns (SI units): t [s]; x, y [m], theta [rad] the object pose; x_ref, y_ref, theta_ref
    its reference; q_1_1..q_2_3 joint angles [rad] (q_<arm>_<joint>, the naming of the
    exported plan); dq_1_1..dq_2_3 joint velocities [rad/s]; tau_1_1..tau_2_3 controller
    output [N m]; tau_applied_1_1..tau_applied_2_3 the torque the actuators applied [N m];
    fx_1, fy_1 [N], m_1 [N m] (and fx_2, fy_2, m_2) each arm's wrench on the object in the
    base frame; f_1, lambda_1 (f_2, lambda_2) [N] the same resolved at the contact: normal (positive pushes into the object) and tangential (along the normal turned
    by +90°); V [J] the Lyapunov function of eq. 13.
    """
    header, rows = rollout_table(rollout)
    return write_csv_atomic(path, header, rows)
