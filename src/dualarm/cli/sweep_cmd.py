"""``dualarm sweep``: a parameter sweep (README "Sweeps") on Dask, resumable, with a progress bar."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated

import typer

from dualarm.cli.common import DebugOpt, app, guarded


@contextlib.contextmanager
def quiet_dask() -> Iterator[None]:
    """Dask's own log lines and warnings kept off the terminal while a sweep runs: its
    heartbeat and shutdown tracebacks (a worker lost, Ctrl-C) say nothing the sweep's rows and
    its one-line errors do not. The workers get the same level through the environment
    (``DASK_LOGGING__DISTRIBUTED``, unless the user set it)."""
    import logging
    import os
    import warnings

    os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "critical")
    logger = logging.getLogger("distributed")
    level = logger.level
    logger.setLevel(logging.CRITICAL)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", module="distributed")
            warnings.filterwarnings("ignore", module="dask")
            yield
    finally:
        logger.setLevel(level)


def available_cores() -> int:
    """The CPU cores this process may run on (its affinity; os.cpu_count() elsewhere)."""
    import os

    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


@app.command()
@guarded
def sweep(
    spec: Annotated[
        Path, typer.Argument(help="The sweep spec (TOML; the README's Sweeps section).")
    ],
    out: Annotated[Path, typer.Option("--out", "-o", help="Output directory.")],
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="Address of a running Dask scheduler (tcp://host:8786); default: a local cluster.",
        ),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers", "-w", help="Worker processes of the local cluster (default: one per core)."
        ),
    ] = None,
    debug: DebugOpt = False,
) -> None:
    """Plan every case of a parameter sweep and write one row per case and trajectory.

    SPEC names a base scenario, the planning (the plan table: trajectories, method, loop,
    robust) and axes tables: dotted keys into the scenario (object.mass, task.goal with index,
    arms.torque_max for both arms or arms[1].torque_max for arm 2, plant.object_mass_scale,
    controller.Ks, ...) each with values, a linspace (start, stop, count) or a logspace; the
    cases are their product (README, "Sweeps"). uncertainty.KEY axes set the scenario's
    [uncertainty] section (samples, validation, seed, confidence: numbers; a plant key such as
    uncertainty.initial_error: whole distributions as values), for robust = true.
    Every case is checked before any work: a bad spec exits 2 naming the key; a case whose
    values make a bad scenario or an unreachable goal is a row with status invalid.

    Writes OUT/results.parquet and OUT/results.csv (columns: case, one per axis, trajectory,
    duration, feasible, status, reason, binding_kind, binding_arm, binding_joint,
    evaluations, wall_time, then extras), OUT/parts/ (one file per finished chunk of cases),
    OUT/figures/ (T_f heat maps over two axes with each cell's T_f and the axes' units, lines
    over one), and OUT/index.html: the maps
    and the table on one page (works offline with OUT/plotly.min.js; numbers as in
    OUT/summary.json; its file:// address is printed). Rerunning with the same
    --out skips the finished cases: an interrupted sweep resumes where it stopped; an --out
    written by another spec, or holding other files, is refused (exit 2). plan.trajectories
    takes every kind (topp, spline and free with their own method, closed loop).
    """
    from dualarm.cli.progress_display import work_progress
    from dualarm.errors import DualArmError
    from dualarm.progress import Step
    from dualarm.study.sweep.run import sweep as run_sweep
    from dualarm.study.sweep.spec import load_sweep_spec

    if workers is not None and scheduler:
        raise DualArmError("--workers applies to the local cluster only, not with --scheduler")
    if workers is not None and workers < 1:
        raise DualArmError(f"--workers must be >= 1, got {workers}")
    cores = available_cores()
    if workers is not None and workers > cores:
        raise DualArmError(
            f"--workers must be at most {cores}, the CPU cores this process may use, got "
            f"{workers}: each worker is one process with one thread, more only compete for the "
            "cores (and each holds its own compiled kernels)"
        )
    parsed = load_sweep_spec(spec)  # a bad spec stops here, before any cluster starts
    with quiet_dask(), work_progress() as display:  # the case checks, then the cases planned

        def tell(done: int, total: int) -> None:
            if display is not None:
                display.show(Step("sweep: cases done", done, total))

        res = run_sweep(parsed, out=out, workers=workers, scheduler=scheduler, on_progress=tell)
    counts = ", ".join(f"{n} {s}" for s, n in sorted(res.counts.items()))
    typer.echo(
        f"{len(res.rows)} rows ({counts}) for {res.cases} cases: {res.computed} computed, "
        f"{res.reused} reused, in {res.wall_time:.1f} s on {res.workers or 0} workers"
    )
    typer.echo(f"wrote {', '.join(res.files)}")
    page = out / "index.html"
    if any(Path(f).name == page.name for f in res.files):
        typer.echo(f"report: {page.resolve().as_uri()}")
    if res.counts.get("error"):
        typer.echo(
            f"dualarm: {res.counts['error']} rows have status error (see their reason); "
            "rerun the same command to try them again",
            err=True,
        )
