"""The NLP's per-point functions as compiled C, cached on disk by their content.

The free-path NLP evaluates three small SX functions (a constraint point's row, its Jacobian
and the Hessian block of λᵀ row, :func:`dualarm.plan.kinds.free.ocp_model.local_functions`)
at every constraint point in every IPOPT iteration. CasADi's SX virtual machine interprets
them; the same functions generated as C and compiled (``gcc -O1``) evaluate about 10 x faster
(on ``paper``, N = 100: the Hessian blocks of 199 points 27 -> 1.9 ms) with the same
operations in the same order, so the same results to the last bit (no fused multiply-add:
the default x86-64 target has none, and ``-ffp-contract=off`` keeps it so on others).

The shared library is cached under a name that hashes the generated C source (which holds the
model's numbers), the CasADi version and the compiler flags: a changed model, interval count
or margin is another file, an unchanged one loads from disk (compiling the Hessian takes a
few seconds, once). Roots: ``DUALARM_CASADI_CACHE`` when set, else the package's
``__pycache__``, else the user's cache directory (``$XDG_CACHE_HOME/dualarm``). Without a
writable root, a C compiler (``CC``, default ``cc``) or with ``DUALARM_OCP_COMPILE=0`` the
SX functions are used as they are (the same answers, slower).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

PACKAGE_DIR = Path(__file__).resolve().parent
FLAGS = ("-O1", "-fPIC", "-shared", "-ffp-contract=off")
PREFIX = "dualarm-ocp-"
_loaded: dict[str, ca.Function] = {}
"""Compiled functions already loaded in this process, by content key."""


def enabled() -> bool:
    """Whether compiling is allowed and a C compiler is on the PATH."""
    if os.environ.get("DUALARM_OCP_COMPILE", "1").strip() in ("0", "no", "false", "off"):
        return False
    return shutil.which(os.environ.get("CC", "cc")) is not None


def cache_roots() -> list[Path]:
    """Cache roots in order of preference (see the module docstring)."""
    explicit = os.environ.get("DUALARM_CASADI_CACHE", "")
    if explicit:
        return [Path(explicit)]
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return [PACKAGE_DIR / "__pycache__", Path(base) / "dualarm"]


def _source(f: ca.Function) -> str:
    """The C source of ``f`` (CasADi's code generator, one function, no main)."""
    gen = ca.CodeGenerator(f.name(), {"with_header": False})
    gen.add(f)
    with tempfile.TemporaryDirectory() as tmp:
        path = gen.generate(tmp + os.sep)
        return Path(path).read_text()


def _build(source: str, target: Path) -> bool:
    """Compile ``source`` into the shared library ``target`` (atomically); False on failure."""
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
            c_file, so_file = Path(tmp) / "f.c", Path(tmp) / "f.so"
            c_file.write_text(source)
            cc = os.environ.get("CC", "cc")
            run = subprocess.run(
                [cc, *FLAGS, str(c_file), "-o", str(so_file), "-lm"],
                capture_output=True,
                check=False,
            )
            if run.returncode != 0:
                return False
            os.replace(so_file, target)
    except OSError:
        return False
    return True


def compiled(f: ca.Function) -> ca.Function:
    """``f`` as a compiled external function (loaded from the cache, built on a miss), or
    ``f`` itself where compiling is not possible (see the module docstring)."""
    if not enabled():
        return f
    source = _source(f)
    version = ca.__version__  # type: ignore[attr-defined]  # not in casadi's stubs
    text = "\0".join((source, version, " ".join(FLAGS)))
    key = hashlib.sha256(text.encode()).hexdigest()[:20]
    if key in _loaded:
        return _loaded[key]
    name = f"{PREFIX}{f.name()}-{key}.so"
    for root in cache_roots():
        target = root / name
        if not target.exists() and not _build(source, target):
            continue
        try:
            out = ca.external(f.name(), str(target))
        except RuntimeError:
            continue
        _loaded[key] = out
        return out
    return f
