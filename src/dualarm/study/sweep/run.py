"""Running a sweep on Dask distributed: ``dualarm.sweep(spec, client=None)``.

The engine (README "Sweeps"):

1. The spec is parsed and every case resolved and validated before any work starts
   (:mod:`dualarm.study.sweep.spec`, :mod:`dualarm.study.sweep.cases`); invalid cases become
   rows at once. With an output folder, rows finished by an earlier run (same resume key) are
   taken from its part files and not computed again.
2. The numba kernels are compiled (or loaded from the disk cache) here, in the parent, before
   any worker starts; then on one worker, then on the others at once (``client.run``):
   concurrent first compiles race on numba's cache.
3. The cluster: the ``client`` given; else ``Client(scheduler)`` for an address; else a
   ``LocalCluster`` with one process per core (or ``workers``), one thread each.
4. Cases are grouped into chunks (about :data:`CHUNKS_PER_SLOT` per worker thread, at most
   :data:`MAX_CHUNK` cases) so that Dask's per-task overhead stays small against the work; each
   chunk is one task with ``retries`` (a worker lost mid-task is retried by the scheduler on
   another worker). Each task runs the kernel on one numba thread: the parallelism is Dask's.
5. Results are gathered with ``as_completed``: each finished chunk is written as one part file
   at once, the results table rewritten (throttled), the progress callback told. Ctrl-C or a
   crash loses at most the chunks in flight.

Units: s.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dualarm.errors import DualArmError
from dualarm.model import DualArmSystem
from dualarm.report.export import jsonable
from dualarm.report.page_sections import sweep_page, write_page
from dualarm.report.sweep_figures import sweep_figures
from dualarm.study.sweep.cases import Case, Row, invalid_rows, one_line, resolve_cases, run_case
from dualarm.study.sweep.spec import PlanSpec, SweepSpec, load_sweep_spec, parse_sweep_spec
from dualarm.study.sweep.sweep_dir import claim_sweep_dir
from dualarm.study.sweep.table import (
    CONSOLIDATE_EVERY_S,
    FINAL_STATUSES,
    SweepStore,
    columns,
    table_rows,
)

CHUNKS_PER_SLOT = 16
MAX_CHUNK = 64
CONNECT_TIMEOUT_S = 20.0
Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class SweepResult:
    """A finished (or interrupted) sweep: its table rows and how the run went.

    ``computed``: rows planned by this run; ``reused``: rows taken from an earlier run's part
    files; ``sweep_time``: first submission to last result [s]; ``work_time``: the sum of the
    chunks' compute times in the workers [s] and ``work_cpu_time`` their CPU times (the share
    of the cores the workers got: less than ``work_time`` when other processes compete);
    ``startup_time``: cluster start and warm-ups [s].
    """

    rows: tuple[dict[str, Any], ...]
    columns: tuple[str, ...]
    cases: int
    computed: int
    reused: int
    workers: int
    chunk_size: int
    wall_time: float
    sweep_time: float
    work_time: float
    work_cpu_time: float
    startup_time: float
    files: tuple[str, ...] = ()

    @property
    def counts(self) -> dict[str, int]:
        """Rows per status."""
        out: dict[str, int] = {}
        for r in self.rows:
            out[r["status"]] = out.get(r["status"], 0) + 1
        return out

    def to_dict(self) -> dict[str, Any]:
        return {
            "rows": [dict(r) for r in self.rows],
            "columns": list(self.columns),
            "cases": self.cases,
            "counts": self.counts,
            "computed": self.computed,
            "reused": self.reused,
            "workers": self.workers,
            "chunk_size": self.chunk_size,
            "wall_time": self.wall_time,
            "sweep_time": self.sweep_time,
            "work_time": self.work_time,
            "work_cpu_time": self.work_cpu_time,
            "startup_time": self.startup_time,
            "files": list(self.files),
        }


def sweep(
    spec: SweepSpec | str | Path | Mapping[str, Any],
    client: Any = None,
    *,
    out: str | Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    on_progress: Progress | None = None,
) -> SweepResult:
    """Run a sweep: every case planned, one row per case and trajectory kind.

    Parameters
    ----------
    spec : a :class:`SweepSpec`, a spec file path, or parsed spec data (paths relative to the
        current folder)
    client : a ``distributed.Client`` to run on (it is left open); None: connect to
        ``scheduler``, or start a LocalCluster of ``workers`` processes (default: one per core)
        and close it at the end
    out : output folder (part files, results.parquet, results.csv, figures/); None: nothing
        is written and nothing is resumed
    on_progress : called with (cases done, cases in all) as cases finish

    Raises
    ------
    ScenarioError : the spec itself is bad (exit code 2), before any work
    OutputError : ``out`` holds another spec's sweep, or files that are not a sweep's (exit
        code 2; :mod:`dualarm.study.sweep.sweep_dir`)
    """
    t_start = time.perf_counter()
    spec = _as_spec(spec)
    if workers is not None and (workers < 1 or client is not None or scheduler):
        raise DualArmError("workers must be >= 1 and applies to the local cluster only")
    if out is not None:
        claim_sweep_dir(out, spec)  # another spec's sweep there: refused before any work
    cases = resolve_cases(spec)
    store = SweepStore(out) if out is not None else None
    run = _Run(spec, cases, store, on_progress)
    pending = [c for c in cases if c.valid and not run.finished(c)]
    run.record(
        [
            r
            for c in cases
            if not c.valid and not run.finished(c)
            for r in invalid_rows(c, spec.plan)
        ]
    )
    n_workers = chunk = 0
    try:
        if pending:
            n_workers, chunk = run.compute(pending, client, scheduler, workers)
    finally:
        rows = run.rows()
        files = store.write_results(spec, rows) if store else []
    if store and spec.figures and len(rows) == len(cases) * len(spec.plan.trajectories):
        files += _figures(spec, rows, store.out / "figures")
    return SweepResult(
        rows=tuple(rows),
        columns=tuple(columns(spec)),
        cases=len(cases),
        computed=run.computed,
        reused=run.reused,
        workers=n_workers,
        chunk_size=chunk,
        wall_time=time.perf_counter() - t_start,
        sweep_time=run.sweep_time,
        work_time=run.work_time,
        work_cpu_time=run.work_cpu_time,
        startup_time=run.startup_time,
        files=tuple(str(f) for f in files),
    )


def run_chunk(cases: list[Case], plan: PlanSpec) -> tuple[list[Row], float, float]:
    """One Dask task: plan each case of the chunk; (rows, wall seconds, CPU seconds of the
    task's thread)."""
    import numba

    numba.set_num_threads(1)  # one kernel thread per task: the parallelism is Dask's
    t0, c0 = time.perf_counter(), time.thread_time()
    rows = [r for c in cases for r in run_case(c, plan)]
    return rows, time.perf_counter() - t0, time.thread_time() - c0


def warm_worker(scenario: Any) -> float:
    """Compile or load the kernels on a worker (``client.run``); seconds."""
    from dualarm.sim import warm_up

    return warm_up(scenario)


def chunk_size(n_cases: int, slots: int, fixed: int = 0) -> int:
    """Cases per task: ``fixed`` when > 0, else about CHUNKS_PER_SLOT tasks per worker thread
    (few tasks per thread keep the per-task overhead small, enough keep the ends balanced)."""
    if fixed > 0:
        return fixed
    return max(1, min(MAX_CHUNK, math.ceil(n_cases / (CHUNKS_PER_SLOT * max(slots, 1)))))


class _Run:
    """The bookkeeping of one sweep: known rows by key, part files, progress, timings."""

    def __init__(
        self, spec: SweepSpec, cases: list[Case], store: SweepStore | None, cb: Progress | None
    ) -> None:
        self.spec, self.cases, self.store, self.cb = spec, cases, store, cb
        self.by_index = {c.index: c for c in cases}
        self.results: dict[str, dict[str, Any]] = store.finished() if store else {}
        wanted = {k for c in cases for k in c.keys}
        self.reused = sum(1 for k in wanted if self._final(k))
        self.computed = 0
        self.done = sum(1 for c in cases if self.finished(c))
        self.sweep_time = self.work_time = self.work_cpu_time = self.startup_time = 0.0
        self._last_write = time.perf_counter()
        self._tell()

    def _final(self, key: str) -> bool:
        r = self.results.get(key)
        return r is not None and r["status"] in FINAL_STATUSES

    def finished(self, case: Case) -> bool:
        return all(self._final(k) for k in case.keys)

    def _tell(self) -> None:
        if self.cb is not None:
            self.cb(self.done, len(self.cases))

    def record(self, rows: list[Row], computed: bool = False) -> None:
        """Keep the rows of finished cases: part file, table (throttled), progress."""
        if not rows:
            return
        if self.store:
            self.store.write_part(rows, self.by_index)
        for r in rows:
            self.results[r.key] = r.to_dict()
        self.computed += len(rows) if computed else 0
        self.done += len({r.case for r in rows})
        now = time.perf_counter()
        if self.store and now - self._last_write > CONSOLIDATE_EVERY_S:
            self.store.write_results(self.spec, self.rows())
            self._last_write = now
        self._tell()

    def rows(self) -> list[dict[str, Any]]:
        return table_rows(self.spec, self.cases, self.results)

    def compute(
        self, pending: list[Case], client: Any, scheduler: str | None, workers: int | None
    ) -> tuple[int, int]:
        """Plan the pending cases on the cluster; (worker threads, chunk size)."""
        from distributed import as_completed

        t0 = time.perf_counter()
        warm = next(c.scenario for c in pending)
        warm_worker(warm)  # the parent fills numba's cache before any worker exists
        with _connect(client, scheduler, workers) as cl:
            _warm_workers(cl, warm)
            slots = sum(cl.nthreads().values())
            size = chunk_size(len(pending), slots, self.spec.chunk_size)
            chunks = [pending[i : i + size] for i in range(0, len(pending), size)]
            self.startup_time = time.perf_counter() - t0
            t1 = time.perf_counter()
            futures = {
                cl.submit(run_chunk, ch, self.spec.plan, retries=self.spec.retries, pure=False): ch
                for ch in chunks
            }
            try:
                for fut in as_completed(futures):
                    self._collect(fut, futures[fut])
            finally:
                for fut in futures:
                    fut.cancel()
                self.sweep_time = time.perf_counter() - t1
        return slots, size

    def _collect(self, fut: Any, chunk: list[Case]) -> None:
        try:
            rows, seconds, cpu = fut.result()
        except Exception as exc:  # a task lost for good (KilledWorker, ...): error rows
            why = f"{type(exc).__name__}: {one_line(exc)}"
            plan = self.spec.plan
            rows = [
                Row(key, c.index, kind, plan.method_for(kind), plan.loop_for(kind), "error", why)
                for c in chunk
                for kind, key in zip(plan.trajectories, c.keys, strict=True)
            ]
            seconds = cpu = 0.0
        self.work_time += seconds
        self.work_cpu_time += cpu
        self.record(rows, computed=True)


@contextlib.contextmanager
def _connect(client: Any, scheduler: str | None, workers: int | None) -> Iterator[Any]:
    """The client to use: the caller's, one connected to ``scheduler``, or a LocalCluster's."""
    if client is not None:
        yield client
        return
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            cl = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as exc:
            raise DualArmError(
                f"cannot connect to the scheduler {scheduler}: {one_line(exc)}"
            ) from None
        with cl:
            yield cl
        return
    n = workers or os.cpu_count() or 1
    with _sigint_ignored():  # the workers inherit it: Ctrl-C is the parent's to handle
        cluster = LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0"
        )
    with cluster, Client(cluster) as cl:
        yield cl


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    """SIGINT ignored while the local workers are spawned (an ignored signal stays ignored
    across exec, and Python then installs no KeyboardInterrupt handler): a Ctrl-C in the
    terminal reaches every process of its group, and the workers, each with a traceback of
    its own, would otherwise die before the parent closes the cluster. Outside the main
    thread (no signal handlers there) nothing changes."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def _warm_workers(client: Any, scenario: Any) -> None:
    """Kernels on one worker first, then on the others at once (their cache is then filled,
    also on a remote cluster whose workers share a file system)."""
    addresses = sorted(client.nthreads())
    if not addresses:
        raise DualArmError("the Dask cluster has no workers")
    client.run(warm_worker, scenario, workers=addresses[:1])
    if len(addresses) > 1:
        client.run(warm_worker, scenario, workers=addresses[1:])


def _as_spec(spec: SweepSpec | str | Path | Mapping[str, Any]) -> SweepSpec:
    if isinstance(spec, SweepSpec):
        return spec
    if isinstance(spec, Mapping):
        return parse_sweep_spec(dict(spec), "<spec>", Path.cwd())
    return load_sweep_spec(spec)


def _figures(spec: SweepSpec, rows: list[dict[str, Any]], out: Path) -> list[Path]:
    """The PNGs into ``out`` (figures/), then summary.json and the page beside the table."""
    files = [
        Path(p)
        for p in sweep_figures(
            rows, spec.columns, spec.plan.trajectories, out, system=DualArmSystem(spec.scenario)
        )
    ]
    summary = jsonable(
        {"axes": list(spec.columns), "trajectories": list(spec.plan.trajectories), "rows": rows}
    )
    plan = spec.plan
    title = (
        f"{spec.scenario.name}, {', '.join(plan.trajectories)}, {plan.method} ({plan.loop} loop)"
    )
    page = sweep_page(summary, spec.columns, spec.plan.trajectories, title)
    return files + write_page(page, out.parent, summary)
