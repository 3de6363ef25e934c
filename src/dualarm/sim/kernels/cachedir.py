"""Where numba caches the compiled kernels: a directory keyed on a hash of every kernel source.

numba's ``cache=True`` checks only the source of the function it compiles: the rollout kernel
inlines helpers from the sibling modules, so an edit of a helper alone would load stale machine
code. Every kernel of this package is therefore decorated while ``numba.config.CACHE_DIR`` points
at ``<root>/dualarm-kernels-<hash16>``, the hash over all ``.py`` files of the package: any edit
gives a fresh directory, an unchanged tree loads from the old one. ``<root>`` is an explicit
``NUMBA_CACHE_DIR`` when the user set one, else the package's ``__pycache__``, else the user's
cache directory; with none writable the kernels compile without caching. The global setting is
restored once the package is imported (other numba users see their own). Directories of other
hashes untouched for STALE_S are removed (each edit of a kernel source leaves one, ~5 MB).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
PREFIX = "dualarm-kernels-"
STALE_S = 7 * 86400.0
"""Age [s] after which another hash's cache directory is removed."""


def source_hash(package_dir: Path = PACKAGE_DIR) -> str:
    """16 hex digits of SHA-256 over the names and contents of the package's ``.py`` files."""
    h = hashlib.sha256()
    for path in sorted(Path(package_dir).glob("*.py")):
        h.update(path.name.encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:16]


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return False
    return True


def candidate_roots(environ: dict[str, str] | None = None) -> list[Path]:
    """Cache roots in order of preference (see the module docstring)."""
    env = os.environ if environ is None else environ
    explicit = env.get("NUMBA_CACHE_DIR", "")
    if explicit:
        return [Path(explicit)]
    base = env.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return [PACKAGE_DIR / "__pycache__", Path(base) / "dualarm"]


def cache_directory(
    digest: str | None = None, environ: dict[str, str] | None = None
) -> Path | None:
    """The directory the kernels cache into (created), or None when no root is writable."""
    name = PREFIX + (source_hash() if digest is None else digest)
    for root in candidate_roots(environ):
        if _writable(root / name):
            return root / name
    return None


def prune(current: Path, stale_s: float = STALE_S) -> list[Path]:
    """Remove the sibling cache directories of other hashes not modified for ``stale_s``
    seconds; returns those removed."""
    gone = []
    now = time.time()
    for d in current.parent.glob(PREFIX + "*"):
        try:
            old = d != current and d.is_dir() and now - d.stat().st_mtime > stale_s
        except OSError:
            continue
        if old:
            shutil.rmtree(d, ignore_errors=True)
            gone.append(d)
    return gone


CACHE_DIR = cache_directory()
if CACHE_DIR is not None:
    prune(CACHE_DIR)
CACHE = CACHE_DIR is not None
"""The ``cache=`` flag of every kernel's ``njit``."""


@contextlib.contextmanager
def kernel_cache() -> Iterator[Path | None]:
    """Point numba's cache at :data:`CACHE_DIR` while the kernel modules are decorated."""
    from numba.core import config

    old = config.CACHE_DIR
    if CACHE_DIR is not None:
        config.CACHE_DIR = str(CACHE_DIR)
    try:
        yield CACHE_DIR
    finally:
        config.CACHE_DIR = old
