"""The kernels' numba cache is keyed on a hash of every kernel source (sim/kernels/cachedir.py):
an edit of a helper module compiles afresh instead of loading stale machine code, an unchanged
tree loads from the cache, and an explicit NUMBA_CACHE_DIR is respected."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from numba.core import config

import dualarm
from dualarm.sim.kernels import cachedir, rollout_one

PROBE = """
import json
import numpy as np
import dualarm
from dualarm.sim import ClosedLoop
from dualarm.sim.kernels import cachedir, inverse_dynamics_path

loop = ClosedLoop(dualarm.load_scenario("paper"))
z = np.array([loop.z_start])
out = [np.empty((1, 6)) for _ in range(3)]
status = np.zeros(2, dtype=np.int64)
zero = np.zeros((1, 3))
inverse_dynamics_path(loop.geo, loop.dyn_c, z, zero, zero, loop.q_ref, 1e-6, *out, status)
stats = inverse_dynamics_path.stats
print(json.dumps({
    "dir": str(cachedir.CACHE_DIR),
    "hits": sum(stats.cache_hits.values()),
    "misses": sum(stats.cache_misses.values()),
    "tau": out[2][0].tolist(),
}))
"""


def _probe(src: Path, cache_root: Path) -> dict:
    """Import the package copy under ``src`` in a fresh interpreter and run one kernel."""
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(cache_root))
    out = subprocess.run(
        [sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_hash_covers_every_kernel_module(tmp_path):
    pkg = Path(cachedir.__file__).parent
    copy = tmp_path / "kernels"
    shutil.copytree(pkg, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert cachedir.source_hash(copy) == cachedir.source_hash(pkg)
    for module in sorted(copy.glob("*.py")):
        text = module.read_text()
        module.write_text(text + "\n# edited\n")
        assert cachedir.source_hash(copy) != cachedir.source_hash(pkg), module.name
        module.write_text(text)
    assert cachedir.source_hash(copy) == cachedir.source_hash(pkg)


def test_explicit_numba_cache_dir_is_respected(tmp_path):
    d = cachedir.cache_directory("0123456789abcdef", {"NUMBA_CACHE_DIR": str(tmp_path)})
    assert d == tmp_path / "dualarm-kernels-0123456789abcdef" and d.is_dir()
    # this process: the kernels were decorated under the hashed directory, and numba's global
    # setting is back to what it was (other numba users are not redirected)
    assert cachedir.CACHE_DIR is not None
    assert cachedir.CACHE_DIR.name == "dualarm-kernels-" + cachedir.source_hash()
    assert str(rollout_one.stats.cache_path).startswith(str(cachedir.CACHE_DIR))
    assert config.CACHE_DIR == os.environ.get("NUMBA_CACHE_DIR", "")


@pytest.mark.slow
def test_edited_helper_recompiles_and_unchanged_source_loads_from_cache(tmp_path):
    # a copy of the package whose dynamics helper we edit: inverse_dynamics_path inlines it, so
    # with numba's own key (the entry function's file) the edit would load the old machine code
    src = tmp_path / "src"
    shutil.copytree(
        Path(dualarm.__file__).parent, src / "dualarm", ignore=shutil.ignore_patterns("__pycache__")
    )
    cache = tmp_path / "cache"
    first = _probe(src, cache)
    assert first["misses"] == 1 and first["hits"] == 0  # compiled
    again = _probe(src, cache)
    assert again["dir"] == first["dir"]
    assert again["hits"] == 1 and again["misses"] == 0  # loaded, not compiled
    assert again["tau"] == first["tau"]

    helper = src / "dualarm" / "sim" / "kernels" / "dynamics.py"
    text = helper.read_text()
    old = "    g0 = d[12] * cphi[0]\n"
    assert old in text
    helper.write_text(text.replace(old, "    g0 = 2.0 * d[12] * cphi[0]\n"))
    edited = _probe(src, cache)
    assert edited["dir"] != first["dir"]
    assert edited["misses"] == 1 and edited["hits"] == 0
    # the edit is in effect: arm 1's shoulder now carries its first link's gravity term twice
    assert edited["tau"][0] != first["tau"][0]
    assert edited["tau"][3] != first["tau"][3]


def test_stale_cache_directories_of_other_hashes_are_removed(tmp_path):
    current = tmp_path / (cachedir.PREFIX + "a" * 16)
    recent = tmp_path / (cachedir.PREFIX + "b" * 16)
    stale = tmp_path / (cachedir.PREFIX + "c" * 16)
    other = tmp_path / "unrelated"
    for d in (current, recent, stale, other):
        d.mkdir()
    week = cachedir.STALE_S + 60.0
    os.utime(stale, (time.time() - week, time.time() - week))
    os.utime(other, (time.time() - week, time.time() - week))
    os.utime(current, (time.time() - week, time.time() - week))  # in use, however old
    assert cachedir.prune(current) == [stale]
    assert current.is_dir() and recent.is_dir() and other.is_dir() and not stale.exists()
