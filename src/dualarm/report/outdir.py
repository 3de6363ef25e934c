"""An output directory that one run owns: two runs into one ``--out`` never mix.

- A directory that is not empty and holds no run of ours (no :data:`MANIFEST`, and no
  ``summary.json`` of an earlier dualarm study) is refused: its files are someone else's.
- While a run works, it holds :data:`LOCK` (created exclusively, with its process id); a
  second run into the same directory is refused, unless the lock's process is gone (a killed
  run), whose lock is taken over. The lock is removed when the run ends, however it ends.
- When the run has written its files, :meth:`OutputDir.finish` writes the manifest (the
  files of this run) and removes the files an earlier run of ours left that this one did not
  write again, so the directory holds exactly one run.
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Iterator, Sequence
from pathlib import Path

from dualarm.errors import OutputError
from dualarm.report.export import PathLike, ensure_dir, write_json_atomic

MANIFEST = ".dualarm-run.json"
LOCK = ".dualarm.lock"


class OutputDir:
    """A claimed output directory (see the module docstring); ``path`` is the directory."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def finish(self, files: Sequence[PathLike], meta: dict[str, object]) -> Path:
        """Record this run's ``files`` (inside the directory) and drop an earlier run's rest."""
        names = sorted({Path(f).name for f in files})
        old = _manifest_files(self.path)
        manifest = write_json_atomic(self.path / MANIFEST, {**meta, "files": names})
        for name in set(old) - set(names) - {MANIFEST, LOCK}:
            stale = self.path / name
            if stale.parent == self.path and stale.is_file():
                with contextlib.suppress(OSError):
                    stale.unlink()
        return manifest


def _manifest_files(path: Path) -> list[str]:
    try:
        data = json.loads((path / MANIFEST).read_text(encoding="utf-8"))
        return [str(f) for f in data.get("files", []) if "/" not in str(f)]
    except (OSError, ValueError, AttributeError):
        return []


def _is_ours(path: Path) -> bool:
    if (path / MANIFEST).is_file():
        return True
    try:  # a study written before manifests existed
        data = json.loads((path / "summary.json").read_text(encoding="utf-8"))
        return isinstance(data, dict) and "cases" in data and "version" in data
    except (OSError, ValueError):
        return False


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _take_lock(lock: Path) -> None:
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            try:
                pid = int(lock.read_text().strip() or "0")
            except (OSError, ValueError):
                pid = 0
            if pid and pid != os.getpid() and _alive(pid):
                raise OutputError(
                    f"cannot use output directory {lock.parent}: another dualarm run "
                    f"(process {pid}) is writing into it; wait for it or choose another --out"
                ) from None
            with contextlib.suppress(OSError):
                lock.unlink()  # the run that held it is gone
            continue
        except OSError as exc:
            raise OutputError(f"cannot lock output directory {lock.parent}: {exc}") from None
        with os.fdopen(fd, "w") as fh:
            fh.write(str(os.getpid()))
        return
    raise OutputError(f"cannot lock output directory {lock.parent}: {lock} keeps reappearing")


@contextlib.contextmanager
def claim_output_dir(path: PathLike) -> Iterator[OutputDir]:
    """Create (if needed), check and lock ``path`` for one run; the lock goes when the block
    ends. Raises OutputError (one line) for a foreign or busy directory."""
    p = ensure_dir(path)
    if any(e.name != LOCK for e in p.iterdir()) and not _is_ours(p):
        raise OutputError(
            f"cannot use output directory {p}: it is not empty and holds no dualarm study "
            f"(no {MANIFEST}); choose a new or empty directory"
        )
    lock = p / LOCK
    _take_lock(lock)
    try:
        yield OutputDir(p)
    finally:
        with contextlib.suppress(OSError):
            lock.unlink()
