"""Facts about the machine and the process: versions, CPUs, numba threads, peak memory."""

from __future__ import annotations

import datetime as _dt
import os
import platform
import resource
import sys
from typing import Any

import numpy as np


def _cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo ("" where there is none)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return ""


def machine_facts() -> dict[str, Any]:
    """The report's ``machine`` section (versions, CPUs, numba threads, load, environment)."""
    import numba
    import scipy

    import dualarm

    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    return {
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "python": sys.version.split()[0],
        "implementation": platform.python_implementation(),
        "platform": platform.platform(),
        "cpu_model": _cpu_model() or platform.processor(),
        "cpu_count": os.cpu_count(),
        "cpu_usable": usable,
        "numba_threads": numba.get_num_threads(),
        "numba_max_threads": numba.config.NUMBA_NUM_THREADS,
        "numpy": np.__version__,
        "numba": numba.__version__,
        "scipy": scipy.__version__,
        "dualarm": dualarm.__version__,
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "env": {
            k: os.environ.get(k)
            for k in ("OMP_WAIT_POLICY", "NUMBA_THREADING_LAYER", "NUMBA_NUM_THREADS")
        },
    }


def numba_threading_layer() -> str | None:
    """The threading layer numba chose (None before any parallel kernel ran)."""
    import numba

    try:
        return numba.threading_layer()
    except ValueError:
        return None


def peak_rss_mib() -> float:
    """Peak resident set size of this process so far [MiB] (ru_maxrss)."""
    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return r / 2**20 if sys.platform == "darwin" else r / 2**10  # bytes on macOS, KiB on Linux
