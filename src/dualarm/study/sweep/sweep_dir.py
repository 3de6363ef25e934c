"""The output folder of one sweep spec: a rerun of the same spec resumes in it, another spec's
sweep is refused (its part files would mix with this one's rows).

The folder's :data:`MARKER` records the spec that owns it: its source file and its identity,
a hash of what decides the rows (the base scenario's text, the planning, the axes and their
values). A folder without the marker is taken when it is empty, or when it holds a sweep of an
earlier dualarm (a ``parts/`` folder and nothing foreign); any other non-empty folder is
someone else's and refused. Refusals are :class:`~dualarm.errors.OutputError` (exit 2).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from dualarm.errors import OutputError
from dualarm.report.export import ensure_dir, write_json_atomic
from dualarm.study.sweep.scenario_key import scenario_key_text
from dualarm.study.sweep.spec import SweepSpec

MARKER = ".dualarm-sweep.json"
SWEEP_FILES = ("parts", "results.parquet", "results.csv", "figures", MARKER)


def spec_identity(spec: SweepSpec) -> str:
    """A hash of what decides a sweep's rows: base scenario, planning, axes with values."""
    data = {
        "scenario": scenario_key_text(spec.scenario),
        "plan": spec.plan.to_dict(),
        "axes": [[a.key, a.index, [repr(v) for v in a.values]] for a in spec.axes],
    }
    text = json.dumps(data, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def claim_sweep_dir(out: str | Path, spec: SweepSpec) -> Path:
    """The folder ``out`` for ``spec`` (created when missing, marked as the spec's); an
    OutputError when another spec's sweep, or something not a sweep, is there."""
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise OutputError(f"--out {path} is a file, not a directory")
    ident = spec_identity(spec)
    marker = path / MARKER
    if marker.is_file():
        old = _read(marker)
        if old.get("identity") != ident:
            src = old.get("source") or "another spec"
            raise OutputError(
                f"--out {path} holds the sweep of another spec ({src}); use another --out, "
                "or delete the directory to start over"
            )
    elif path.is_dir() and any(p.name not in SWEEP_FILES for p in path.iterdir()):
        raise OutputError(
            f"--out {path} is not empty and holds no sweep: its files are someone else's; "
            "give a new or empty directory"
        )
    ensure_dir(path)
    if not marker.is_file():
        write_json_atomic(marker, {"source": spec.source, "identity": ident})
    return path


def _read(marker: Path) -> dict[str, Any]:
    try:
        data = json.loads(marker.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}
