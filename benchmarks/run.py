"""Benchmarks of dualarm: compiled rollouts vs the scipy reference, batch throughput, the planners.

Usage::

    python benchmarks/run.py [--quick] [--out DIR] [--repeats N]

Writes ``DIR/latest.json`` (every number, machine facts) and ``DIR/latest.md`` (the same as
markdown tables), each atomically. Timings are medians of several repeats after a warm-up; the
machine is assumed noisy, so compare ratios measured in the same run (speed-up over the reference,
parallel speed-up) rather than absolute times across runs. See ``benchmarks/README.md``.

``--quick`` shrinks everything so that the run (numba compile included) takes well under 30 s;
the test suite runs it so this script cannot rot. Exit code 0 when every phase ran (an optional
module that is missing, the scipy reference or the time-optimal bound, is reported as unavailable
and is not an error), 1 when a phase raised (its error is in the report).
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as _dt
import json
import math
import os
import platform
import resource
import statistics
import sys
import tempfile
import time
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

SCHEMA = 1
SETTLE_S = 0.02  # pause before a call at another thread count (see measure_interleaved)
SECTIONS = ("machine", "config", "rollout", "batch", "optimize", "bound", "memory", "targets")

# The team's targets (the full run only; a quick run measures other sizes).
TARGET_ROLLOUT_MS = 5.0  # 2-s quintic, dt = 1 ms, one core, warm, record=False
TARGET_REFERENCE_SPEEDUP = 300.0  # vs simulate_reference in the same run
TARGET_PARALLEL_FRACTION = 0.75  # batch of 30 "uses both cores": speed-up >= 0.75 x threads
TARGET_GA_S = 2.0
TARGET_BISECT_S = 0.3
TARGET_EXACT_S = 0.05


# ---- configuration -------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Config:
    quick: bool
    repeats: int  # repeats of rollout and batch timings
    rollout_duration: float  # the quintic of the single-rollout phase [s]
    rollout_horizon: float  # simulated span of that phase [s] (the duration, or less when quick)
    single_repeats: int  # single rollouts are cheap: more samples
    batch_sizes: tuple[int, ...]
    horizons: tuple[float, ...]  # quintic durations of the batch phase [s]
    spread_batch: int  # a GA-like batch: durations spread over the scenario's bounds
    reference_rtols: tuple[float, ...]
    ga_repeats: int
    bisect_repeats: int
    exact_repeats: int
    bound_repeats: int
    cell_budget_s: float  # stop repeating a batch cell after this many seconds (>= 3 samples)
    scenarios: tuple[str, ...] = ("paper", "realistic")
    kinds: tuple[str, ...] = ("cubic", "quintic")

    @classmethod
    def make(cls, quick: bool, repeats: int | None) -> Config:
        n = repeats if repeats is not None else (1 if quick else 5)
        if n < 1:
            raise SystemExit("--repeats must be >= 1")
        if quick:
            return cls(
                quick=True,
                repeats=n,
                rollout_duration=2.0,
                rollout_horizon=0.25,
                single_repeats=max(3, 2 * n),
                batch_sizes=(1, 4),
                horizons=(0.5,),
                spread_batch=4,
                reference_rtols=(1e-8,),
                ga_repeats=n,
                bisect_repeats=n,
                exact_repeats=n,
                bound_repeats=n,
                cell_budget_s=1.0,
            )
        return cls(
            quick=False,
            repeats=n,
            rollout_duration=2.0,
            rollout_horizon=2.0,
            single_repeats=4 * n,
            batch_sizes=(1, 30, 300),
            horizons=(1.0, 2.0, 4.0),
            spread_batch=30,
            reference_rtols=(1e-8, 1e-10),
            ga_repeats=min(n, 3),
            bisect_repeats=min(n, 3),
            exact_repeats=n,
            bound_repeats=min(n, 3),
            cell_budget_s=4.0,
        )


# ---- helpers -------------------------------------------------------------------------------
def peak_rss_mib() -> float:
    """Peak resident set size of this process so far [MiB] (ru_maxrss)."""
    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return r / 2**20 if sys.platform == "darwin" else r / 2**10  # bytes on macOS, KiB on Linux


Variant = tuple[int | None, Callable[[], object]]  # (numba threads or None = as is, callable)


def measure_interleaved(
    variants: list[Variant],
    repeats: int,
    *,
    warmup: int = 1,
    budget_s: float = math.inf,
    min_repeats: int = 3,
) -> list[dict[str, Any]]:
    """Time each variant ``repeats`` times, round-robin (A B A B ...) so that every variant sees
    the same background load, after ``warmup`` calls of each. Stops early once ``budget_s``
    seconds are spent and at least ``min_repeats`` rounds are done. Before a call at another
    thread count than the previous one it sleeps ``SETTLE_S``.

    Per variant: median, min and max wall time [s], the median process CPU time [s] (all threads;
    idle OpenMP workers that spin count too) and ``cores_busy`` = median CPU / wall, the raw
    ``samples_s`` (paired across variants: round i of each) and ``n``.
    """

    last: list[int | None] = [None]

    def once(threads: int | None, fn: Callable[[], object]) -> tuple[float, float]:
        if threads is not None and threads != last[0]:
            # after a parallel call the OpenMP workers spin for a few ms: let them sleep, or
            # the next (1-thread) call competes with them and its CPU time counts the spin
            time.sleep(SETTLE_S)
            last[0] = threads
        with numba_threads(threads):
            c, t = time.process_time(), time.perf_counter()
            fn()
            return time.perf_counter() - t, time.process_time() - c

    for threads, fn in variants:
        for _ in range(warmup):
            once(threads, fn)
    wall: list[list[float]] = [[] for _ in variants]
    cpu: list[list[float]] = [[] for _ in variants]
    start = time.perf_counter()
    for r in range(repeats):
        for i, (threads, fn) in enumerate(variants):
            w, c = once(threads, fn)
            wall[i].append(w)
            cpu[i].append(c)
        if r + 1 >= min(min_repeats, repeats) and time.perf_counter() - start > budget_s:
            break
    return [
        {
            "threads": threads,
            "median_s": statistics.median(w),
            "min_s": min(w),
            "max_s": max(w),
            "cpu_median_s": statistics.median(c),
            "cores_busy": statistics.median(ci / wi for ci, wi in zip(c, w, strict=True)),
            "n": len(w),
            "samples_s": w,
        }
        for (threads, _), w, c in zip(variants, wall, cpu, strict=True)
    ]


def measure(fn: Callable[[], object], repeats: int, **kw: Any) -> dict[str, Any]:
    """:func:`measure_interleaved` of one callable at the current thread count."""
    return measure_interleaved([(None, fn)], repeats, **kw)[0]


def paired_ratio(num: dict[str, Any], den: dict[str, Any]) -> float:
    """Median over rounds of num / den wall time (both from one :func:`measure_interleaved`)."""
    return statistics.median(a / b for a, b in zip(num["samples_s"], den["samples_s"], strict=True))


@contextmanager
def numba_threads(n: int | None) -> Iterator[None]:
    import numba

    if n is None:
        yield
        return
    old = numba.get_num_threads()
    numba.set_num_threads(n)
    try:
        yield
    finally:
        numba.set_num_threads(old)


def _clean(v: Any) -> Any:
    """JSON-safe copy: numpy scalars and arrays to Python, non-finite floats to None."""
    if isinstance(v, dict):
        return {str(k): _clean(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_clean(x) for x in v]
    if isinstance(v, np.ndarray):
        return _clean(v.tolist())
    if isinstance(v, np.generic):
        return _clean(v.item())
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder and os.replace."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _load1() -> float | None:
    """1-minute load average (other processes competing for the cores show up here)."""
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else None


def _error(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


# ---- phases --------------------------------------------------------------------------------
def machine_facts() -> dict[str, Any]:
    import numba
    import scipy

    import dualarm

    cpu_model = ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu_model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    return {
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "python": sys.version.split()[0],
        "implementation": platform.python_implementation(),
        "platform": platform.platform(),
        "cpu_model": cpu_model or platform.processor(),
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


def phase_rollout(cfg: Config) -> dict[str, Any]:
    """One 2-s quintic on ``paper`` through the compiled kernel, and the scipy reference."""
    import numba

    from dualarm.scenario import load_scenario
    from dualarm.sim.simulate import ClosedLoop, simulate
    from dualarm.trajectory.polynomial import task_trajectory

    sc = load_scenario("paper")
    dt = sc.simulation.dt
    tr = task_trajectory(sc, "quintic", cfg.rollout_duration)
    t_end = tr.t0 + cfg.rollout_horizon
    steps = round(cfg.rollout_horizon / dt)
    t = time.perf_counter()
    loop = ClosedLoop(sc)
    construct_s = time.perf_counter() - t
    t = time.perf_counter()
    loop.run([tr], t_end, record=False)  # loads (or compiles) the kernel
    first_s = time.perf_counter() - t
    threads = numba.get_num_threads()
    variants: list[tuple[str, int, Callable[[], object], bool]] = [
        # (label, threads, callable, per-step figure meaningful)
        (
            "ClosedLoop.run record=False",
            1,
            lambda: loop.run([tr], t_end, record=False),
            True,
        ),
        ("ClosedLoop.run record=True", 1, lambda: loop.run([tr], t_end, record=True), True),
        ("simulate() (record + Rollout)", 1, lambda: simulate(sc, tr, t_end=t_end), True),
        (
            "ClosedLoop.run, one step (call overhead)",
            1,
            lambda: loop.run([tr], tr.t0 + dt, record=False),
            False,
        ),
    ]
    if threads > 1:
        variants += [
            (
                "ClosedLoop.run record=False",
                threads,
                lambda: loop.run([tr], t_end, record=False),
                True,
            ),
            (
                "ClosedLoop.run record=True",
                threads,
                lambda: loop.run([tr], t_end, record=True),
                True,
            ),
        ]
    stats = measure_interleaved([(n, fn) for _, n, fn, _ in variants], cfg.single_repeats)
    kernel = []
    for (label, _, _, per_step), m in zip(variants, stats, strict=True):
        m.update(
            label=label,
            us_per_step=m["median_s"] / steps * 1e6 if per_step else None,
            cpu_us_per_step=m["cpu_median_s"] / steps * 1e6 if per_step else None,
        )
        kernel.append(m)
    k1, k1_rec, sim, overhead = stats[:4]
    out: dict[str, Any] = {
        "scenario": "paper",
        "trajectory": "quintic",
        "duration_s": cfg.rollout_duration,
        "horizon_s": cfg.rollout_horizon,
        "dt_s": dt,
        "steps": steps,
        "closed_loop_construct_s": construct_s,
        "first_call_s": first_s,
        "kernel": kernel,
        "one_core_record_false_s": k1["median_s"],
        "one_core_record_false_cpu_s": k1["cpu_median_s"],
        "one_core_record_true_s": k1_rec["median_s"],
        "record_overhead_ratio": paired_ratio(k1_rec, k1),
        "simulate_s": sim["median_s"],
        "call_overhead_s": overhead["median_s"],
    }
    if threads > 1:
        out["all_threads_vs_one_core_ratio"] = paired_ratio(stats[4], k1)
    out["reference"] = phase_reference(
        cfg, sc, tr, t_end, k1["median_s"], k1_rec["median_s"], sim["median_s"]
    )
    return out


def phase_reference(
    cfg: Config, sc, tr, t_end: float, kernel_1: float, kernel_1_rec: float, sim: float
) -> dict[str, Any]:
    try:
        from dualarm.sim.reference import simulate_reference
    except ImportError as exc:
        return {"available": False, "note": f"reference unavailable ({_error(exc)})", "runs": []}
    from dualarm.sim.simulate import simulate

    z_kernel = simulate(sc, tr, t_end=t_end).z
    runs = []
    for rtol in cfg.reference_rtols:
        t = time.perf_counter()
        ref = simulate_reference(sc, tr, t_end=t_end, rtol=rtol)
        wall = time.perf_counter() - t
        n = min(len(ref.z), len(z_kernel))
        runs.append(
            {
                "rtol": rtol,
                "atol": 1e-12,
                "wall_s": wall,
                "speedup_vs_one_core_record_false": wall / kernel_1,
                "speedup_vs_one_core_record_true": wall / kernel_1_rec,
                "speedup_vs_simulate": wall / sim,
                "max_abs_z_diff": float(np.max(np.abs(ref.z[:n] - z_kernel[:n]))),
            }
        )
    skipped = [r for r in (1e-8, 1e-10) if r not in cfg.reference_rtols]
    note = f"skipped rtol {', '.join(f'{r:g}' for r in skipped)} (quick)" if skipped else ""
    return {"available": True, "note": note, "runs": runs}


def phase_batch(cfg: Config) -> dict[str, Any]:
    """Batches of identical quintics (record=False, the optimizer's path) at all threads and 1,
    interleaved so that both thread counts see the same background load."""
    import numba

    from dualarm.scenario import load_scenario
    from dualarm.sim.simulate import ClosedLoop
    from dualarm.trajectory.polynomial import task_trajectory

    sc = load_scenario("paper")
    dt = sc.simulation.dt
    loop = ClosedLoop(sc)
    loop.run([task_trajectory(sc, "quintic", 0.1)] * 2, record=False)
    threads = numba.get_num_threads()
    thread_set = list(dict.fromkeys((threads, 1)))
    rows, speedup = [], []
    for horizon in cfg.horizons:
        tr = task_trajectory(sc, "quintic", horizon)
        steps = round(horizon / dt)
        for b in cfg.batch_sizes:
            trajs = [tr] * b
            stats = measure_interleaved(
                [(n, lambda trajs=trajs: loop.run(trajs, record=False)) for n in thread_set],
                cfg.repeats,
                budget_s=cfg.cell_budget_s,
            )
            for m in stats:
                m.update(
                    batch=b,
                    horizon_s=horizon,
                    steps=steps,
                    rollouts_per_s=b / m["median_s"],
                    us_per_step=m["median_s"] / (b * steps) * 1e6,
                    cpu_us_per_step=m["cpu_median_s"] / (b * steps) * 1e6,
                )
                rows.append(m)
            speedup.append(
                {
                    "batch": b,
                    "horizon_s": horizon,
                    "threads": threads,
                    "parallel_speedup": paired_ratio(stats[-1], stats[0]),
                    "cores_busy": stats[0]["cores_busy"],
                }
            )
    # a GA-like batch: durations spread over the bounds, sorted or interleaved
    lo, hi = sc.optimizer.duration_bounds
    durations = np.linspace(lo, hi, cfg.spread_batch)
    spread = []
    for order, ds in (("ascending", durations), ("interleaved", _interleave(durations))):
        trajs = [task_trajectory(sc, "quintic", float(d)) for d in ds]
        stats = measure_interleaved(
            [(n, lambda trajs=trajs: loop.run(trajs, record=False)) for n in thread_set],
            cfg.repeats,
            budget_s=cfg.cell_budget_s,
        )
        spread.append(
            {
                "order": order,
                "batch": len(ds),
                "durations_s": [float(lo), float(hi)],
                "total_steps": int(sum(round(float(d) / dt) for d in ds)),
                "wall_s": {str(m["threads"]): m["median_s"] for m in stats},
                "parallel_speedup": paired_ratio(stats[-1], stats[0]),
                "cores_busy": stats[0]["cores_busy"],
            }
        )
    return {
        "scenario": "paper",
        "trajectory": "quintic",
        "dt_s": dt,
        "threads": thread_set,
        "rows": rows,
        "speedup": speedup,
        "spread": spread,
    }


def _interleave(a: np.ndarray) -> np.ndarray:
    """Shortest, longest, second shortest, ... (a shuffled-like order, deterministic)."""
    lo, hi = 0, len(a) - 1
    out = []
    while lo <= hi:
        out.append(a[lo])
        if lo != hi:
            out.append(a[hi])
        lo, hi = lo + 1, hi - 1
    return np.array(out)


METHODS = (("ga", "closed"), ("bisect", "closed"), ("exact", "open"))


def phase_optimize(cfg: Config) -> dict[str, Any]:
    """``optimize`` for every scenario, kind and method: wall time, evaluations, T_f."""
    from dualarm.errors import InfeasibleError
    from dualarm.plan.optimize import optimize
    from dualarm.scenario import load_scenario
    from dualarm.sim.simulate import closed_loop

    repeats = {"ga": cfg.ga_repeats, "bisect": cfg.bisect_repeats, "exact": cfg.exact_repeats}
    rows = []
    for name in cfg.scenarios:
        sc = load_scenario(name)
        small = sc.replace(
            optimizer=dataclasses.replace(
                sc.optimizer, population_size=6, max_generations=2, elite_count=1
            )
        )
        if cfg.quick:
            sc = small
        o = sc.optimizer
        for kind in cfg.kinds:
            for method, loop in METHODS:
                row: dict[str, Any] = {
                    "scenario": name,
                    "kind": kind,
                    "method": method,
                    "loop": loop,
                    "ga": f"{o.population_size}x{o.max_generations}" if method == "ga" else None,
                }
                try:
                    # warm-up: the same code path (the GA with a small population)
                    t = time.perf_counter()
                    optimize(small if method == "ga" else sc, kind, method, loop)
                    row["first_call_s"] = time.perf_counter() - t
                    closed_loop(sc)  # the warm-up's scenario evicted the one-entry loop cache
                    walls, own, results = [], [], []
                    for _ in range(repeats[method]):
                        t = time.perf_counter()
                        res = optimize(sc, kind, method, loop)
                        walls.append(time.perf_counter() - t)
                        own.append(res.wall_time)
                        results.append(res)
                except InfeasibleError as exc:
                    row.update(error=None, infeasible=str(exc))
                    rows.append(row)
                    continue
                res = results[-1]
                wall = statistics.median(walls)
                row.update(
                    wall_s=wall,
                    wall_min_s=min(walls),
                    wall_max_s=max(walls),
                    wall_time_reported_s=statistics.median(own),
                    n=len(walls),
                    evaluations=res.evaluations,
                    ms_per_evaluation=wall / res.evaluations * 1e3,
                    duration_s=res.duration,
                    durations_s=sorted({r.duration for r in results}),
                    feasible=res.feasible,
                )
                rows.append(row)
    return {"rows": rows}


def phase_bound(cfg: Config) -> dict[str, Any]:
    """``time_optimal_bound`` (toppra) when :mod:`dualarm.plan.bound` exists."""
    try:
        from dualarm.plan.bound import time_optimal_bound
    except ImportError as exc:
        return {"available": False, "note": f"bound unavailable ({_error(exc)})", "rows": []}
    from dualarm.scenario import load_scenario

    rows = []
    for name in cfg.scenarios:
        sc = load_scenario(name)
        row: dict[str, Any] = {"scenario": name}
        try:
            t = time.perf_counter()
            b = time_optimal_bound(sc)
            row["first_call_s"] = time.perf_counter() - t
            m = measure(lambda sc=sc: time_optimal_bound(sc), cfg.bound_repeats, warmup=0)
        except Exception as exc:  # a scenario the bound does not handle: reported, not fatal
            row["error"] = _error(exc)
            rows.append(row)
            continue
        row.update(
            wall_s=m["median_s"],
            n=m["n"],
            duration_s=b.duration,
            grid_points=getattr(b, "grid_points", None),
            max_torque_ratio=getattr(b, "max_torque_ratio", None),
            max_velocity_ratio=getattr(b, "max_velocity_ratio", None),
        )
        rows.append(row)
    return {"available": True, "note": "", "rows": rows}


# ---- targets -------------------------------------------------------------------------------
def targets(report: dict[str, Any], cfg: Config) -> list[dict[str, Any]]:
    """The team's targets against this run (only meaningful for the full run)."""
    out: list[dict[str, Any]] = []

    def add(what: str, target: str, measured: str, met: bool | None) -> None:
        out.append({"target": what, "goal": target, "measured": measured, "met": met})

    ro = report.get("rollout", {})
    if "one_core_record_false_s" in ro:
        ms = ro["one_core_record_false_s"] * 1e3
        full = not cfg.quick
        add(
            f"{ro['horizon_s']:g}-s quintic rollout, dt = 1 ms, one core, warm, record=False",
            f"<= {TARGET_ROLLOUT_MS:g} ms (2-s horizon)",
            f"{ms:.2f} ms",
            ms <= TARGET_ROLLOUT_MS if full else None,
        )
        runs = ro.get("reference", {}).get("runs", [])
        if runs:
            worst = min(runs, key=lambda r: r["speedup_vs_one_core_record_true"])
            add(
                "speed-up over simulate_reference (same run, kernel record=True, one core)",
                f">= {TARGET_REFERENCE_SPEEDUP:g}x",
                ", ".join(
                    f"{r['speedup_vs_one_core_record_true']:.0f}x (rtol {r['rtol']:g})"
                    for r in runs
                ),
                worst["speedup_vs_one_core_record_true"] >= TARGET_REFERENCE_SPEEDUP,
            )
        else:
            add(
                "speed-up over simulate_reference", f">= {TARGET_REFERENCE_SPEEDUP:g}x", "n/a", None
            )
    ba = report.get("batch", {})
    threads = max(ba.get("threads", [1]))
    b30 = [s for s in ba.get("speedup", []) if s["batch"] == 30]
    if b30:
        worst = min(s["parallel_speedup"] for s in b30)
        goal = TARGET_PARALLEL_FRACTION * threads
        add(
            f"a batch of 30 uses all {threads} cores (parallel speed-up, horizons 1-4 s)",
            f">= {goal:.2g}x",
            ", ".join(f"{s['parallel_speedup']:.2f}x ({s['horizon_s']:g} s)" for s in b30),
            worst >= goal if threads > 1 else None,
        )
    rows = [r for r in report.get("optimize", {}).get("rows", []) if "wall_s" in r]
    for method, goal in (
        ("ga", TARGET_GA_S),
        ("bisect", TARGET_BISECT_S),
        ("exact", TARGET_EXACT_S),
    ):
        mine = [r for r in rows if r["method"] == method]
        if not mine:
            continue
        worst = max(mine, key=lambda r: r["wall_s"])
        paper_q = next(
            (r for r in mine if r["scenario"] == "paper" and r["kind"] == "quintic"), None
        )
        measured = f"worst {worst['wall_s']:.3g} s ({worst['scenario']} {worst['kind']})"
        if paper_q is not None:
            measured += f"; paper quintic {paper_q['wall_s']:.3g} s"
        label = {"ga": "GA (30x20, closed loop)", "bisect": "bisection (closed loop)"}.get(
            method, "exact (open loop)"
        )
        add(label, f"<= {goal:g} s", measured, worst["wall_s"] <= goal if not cfg.quick else None)
    return out


# ---- markdown ------------------------------------------------------------------------------
def _table(header: list[str], rows: list[list[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join("" if c is None else str(c) for c in r) + " |" for r in rows]
    return [*lines, ""]


def _f(v: Any, fmt: str) -> str:
    return "n/a" if v is None else format(v, fmt)


def markdown(report: dict[str, Any]) -> str:
    m, c = report["machine"], report["config"]
    L = [
        f"# dualarm benchmarks{' (quick)' if c['quick'] else ''}",
        "",
        f"{m['date']} · Python {m['python']} · numpy {m['numpy']} · numba {m['numba']} · "
        f"scipy {m['scipy']} · {m['cpu_count']} CPUs ({m['cpu_model']}), numba threads "
        f"{m['numba_threads']} · load average at start "
        f"{', '.join(f'{x:.2f}' for x in m['load_average'] or [])} · total {report['wall_s']:.1f} s",
        "",
        "Medians over repeats after a warm-up; the machine is noisy, so ratios measured in the "
        "same run matter more than absolute times.",
        "",
    ]
    if report["errors"]:
        L += ["**Errors:** " + "; ".join(f"{k}: {v}" for k, v in report["errors"].items()), ""]

    ro = report["rollout"]
    if "kernel" in ro:
        L += [
            f"## 1. Single rollout: {ro['scenario']}, {ro['duration_s']:g}-s {ro['trajectory']}, "
            f"{ro['horizon_s']:g} s simulated ({ro['steps']} RK4 steps of {ro['dt_s'] * 1e3:g} ms)",
            "",
        ]
        L += _table(
            [
                "what",
                "threads",
                "median [ms]",
                "min [ms]",
                "µs / step",
                "CPU [ms]",
                "cores busy",
                "n",
            ],
            [
                [
                    k["label"],
                    k["threads"],
                    _f(k["median_s"] * 1e3, ".3f"),
                    _f(k["min_s"] * 1e3, ".3f"),
                    _f(k["us_per_step"], ".2f"),
                    _f(k["cpu_median_s"] * 1e3, ".3f"),
                    _f(k["cores_busy"], ".2f"),
                    k["n"],
                ]
                for k in ro["kernel"]
            ],
        )
        extra = ""
        if "all_threads_vs_one_core_ratio" in ro:
            extra = (
                f"; a batch of 1 on {ro['kernel'][-1]['threads']} threads takes "
                f"{ro['all_threads_vs_one_core_ratio']:.2f}x the one-core time"
            )
        L += [
            f"First call (kernel load/compile): {ro['first_call_s']:.2f} s; "
            f"record=True / record=False (one core, paired): {ro['record_overhead_ratio']:.3f}"
            f'{extra}. Rows are measured round-robin; "cores busy" = process CPU time / wall '
            "(idle OpenMP workers spinning count as busy).",
            "",
        ]
        ref = ro["reference"]
        if not ref["available"]:
            L += [f"Reference: {ref['note']}.", ""]
        else:
            L += _table(
                [
                    "scipy reference (DOP853)",
                    "wall [s]",
                    "× vs run(record=False), 1 core",
                    "× vs run(record=True), 1 core",
                    "× vs simulate()",
                    "max |Δz| vs kernel",
                ],
                [
                    [
                        f"rtol {r['rtol']:g}, atol {r['atol']:g}",
                        _f(r["wall_s"], ".2f"),
                        _f(r["speedup_vs_one_core_record_false"], ".0f"),
                        _f(r["speedup_vs_one_core_record_true"], ".0f"),
                        _f(r["speedup_vs_simulate"], ".0f"),
                        _f(r["max_abs_z_diff"], ".2e"),
                    ]
                    for r in ref["runs"]
                ],
            )
            if ref["note"]:
                L += [f"Reference: {ref['note']}.", ""]

    ba = report["batch"]
    if "rows" in ba:
        threads = max(ba["threads"])
        by = {(r["threads"], r["batch"], r["horizon_s"]): r for r in ba["rows"]}
        sp = {(s["batch"], s["horizon_s"]): s for s in ba["speedup"]}
        L += [
            f"## 2. Batch throughput: {ba['scenario']}, identical {ba['trajectory']}s, "
            "record=False (the optimizer's path)",
            "",
        ]
        body = []
        for (b, h), s in sp.items():
            many, one = by[(threads, b, h)], by[(1, b, h)]
            body.append(
                [
                    b,
                    f"{h:g}",
                    many["steps"],
                    _f(many["median_s"] * 1e3, ".2f"),
                    _f(one["median_s"] * 1e3, ".2f"),
                    _f(many["rollouts_per_s"], ".0f"),
                    _f(many["us_per_step"], ".2f"),
                    _f(one["us_per_step"], ".2f"),
                    _f(s["parallel_speedup"], ".2f"),
                    _f(s["cores_busy"], ".2f"),
                ]
            )
        L += _table(
            [
                "batch",
                "horizon [s]",
                "steps",
                f"wall, {threads} threads [ms]",
                "wall, 1 thread [ms]",
                f"rollouts / s ({threads} thr.)",
                f"µs / step ({threads} thr.)",
                "µs / step (1 thr.)",
                "parallel speed-up (paired)",
                f"cores busy ({threads} thr.)",
            ],
            body,
        )
        L += _table(
            [
                "GA-like batch (durations spread)",
                "batch",
                "steps",
                "wall by threads [ms]",
                "speed-up (paired)",
                "cores busy",
            ],
            [
                [
                    f"{s['order']} {s['durations_s'][0]:g}-{s['durations_s'][1]:g} s",
                    s["batch"],
                    s["total_steps"],
                    ", ".join(f"{k}: {v * 1e3:.1f}" for k, v in s["wall_s"].items()),
                    _f(s["parallel_speedup"], ".2f"),
                    _f(s["cores_busy"], ".2f"),
                ]
                for s in ba["spread"]
            ],
        )

    op = report["optimize"]
    if "rows" in op:
        L += ["## 3. optimize()", ""]
        body = []
        for r in op["rows"]:
            if "wall_s" not in r:
                why = r.get("infeasible") or r.get("error") or "?"
                body.append([r["scenario"], r["kind"], r["method"], r["loop"], why, *[""] * 6])
                continue
            body.append(
                [
                    r["scenario"],
                    r["kind"],
                    r["method"] + (f" {r['ga']}" if r["ga"] else ""),
                    r["loop"],
                    _f(r["wall_s"], ".3f"),
                    _f(r["wall_min_s"], ".3f"),
                    r["n"],
                    r["evaluations"],
                    _f(r["ms_per_evaluation"], ".2f"),
                    _f(r["duration_s"], ".6f"),
                    _f(r["first_call_s"], ".3f"),
                ]
            )
        L += _table(
            [
                "scenario",
                "kind",
                "method",
                "loop",
                "wall median [s]",
                "min [s]",
                "n",
                "evaluations",
                "ms / evaluation",
                "T_f [s]",
                "warm-up call [s]",
            ],
            body,
        )

    bo = report["bound"]
    if "rows" in bo:
        L += ["## 4. Time-optimal bound (toppra)", ""]
        if not bo["available"]:
            L += [f"{bo['note']}.", ""]
        else:
            L += _table(
                ["scenario", "wall [s]", "first call [s]", "T_f bound [s]", "grid", "max τ ratio"],
                [
                    [r["scenario"], r.get("error", ""), "", "", "", ""]
                    if "wall_s" not in r
                    else [
                        r["scenario"],
                        _f(r["wall_s"], ".3f"),
                        _f(r["first_call_s"], ".3f"),
                        _f(r["duration_s"], ".6f"),
                        r["grid_points"],
                        _f(r["max_torque_ratio"], ".5f"),
                    ]
                    for r in bo["rows"]
                ],
            )

    me = report["memory"]
    L += ["## 5. Memory (peak RSS, ru_maxrss)", ""]
    L += _table(
        ["phase", "wall [s]", "peak RSS after [MiB]", "peak grew by [MiB]", "load avg after"],
        [
            [
                k,
                _f(v["wall_s"], ".1f"),
                _f(v["peak_rss_mib"], ".0f"),
                _f(v["growth_mib"], ".0f"),
                _f(v["load_average_1min_after"], ".2f"),
            ]
            for k, v in me["phases"].items()
        ]
        + [["whole run", _f(report["wall_s"], ".1f"), _f(me["peak_rss_mib"], ".0f"), "", ""]],
    )

    L += ["## 6. Targets", ""]
    if c["quick"]:
        L += ["Quick run: sizes differ from the targets' definitions; not judged.", ""]
    L += _table(
        ["target", "goal", "measured", "met"],
        [
            [
                t["target"],
                t["goal"],
                t["measured"],
                {True: "yes", False: "**no**"}.get(t["met"], "–"),
            ]
            for t in report["targets"]
        ],
    )
    return "\n".join(L)


# ---- driver --------------------------------------------------------------------------------
def run(cfg: Config) -> dict[str, Any]:
    t_run = time.perf_counter()
    report: dict[str, Any] = {
        "schema": SCHEMA,
        "machine": machine_facts(),
        "config": dataclasses.asdict(cfg),
        "errors": {},
        "memory": {"phases": {}},
    }
    phases: list[tuple[str, Callable[[Config], dict[str, Any]]]] = [
        ("rollout", phase_rollout),
        ("batch", phase_batch),
        ("optimize", phase_optimize),
        ("bound", phase_bound),
    ]
    for name, fn in phases:
        rss0, t0 = peak_rss_mib(), time.perf_counter()
        print(f"[bench] {name} ...", file=sys.stderr, flush=True)
        try:
            report[name] = fn(cfg)
        except Exception as exc:
            traceback.print_exc()
            report[name] = {"error": _error(exc)}
            report["errors"][name] = _error(exc)
        rss1 = peak_rss_mib()
        report["memory"]["phases"][name] = {
            "wall_s": time.perf_counter() - t0,
            "peak_rss_mib": rss1,
            "growth_mib": rss1 - rss0,
            "load_average_1min_after": _load1(),
        }
    import numba

    try:
        report["machine"]["numba_threading_layer"] = numba.threading_layer()
    except ValueError:
        report["machine"]["numba_threading_layer"] = None
    report["memory"]["peak_rss_mib"] = peak_rss_mib()
    report["memory"]["note"] = (
        "ru_maxrss is a high-water mark: a phase's growth is how far it raised the peak"
    )
    report["wall_s"] = time.perf_counter() - t_run
    report["targets"] = targets(report, cfg)
    return report


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="tiny sizes (< 30 s; the test suite)")
    ap.add_argument("--out", default="benchmarks/results", help="output folder")
    ap.add_argument("--repeats", type=int, default=None, help="timed repeats (default 5, quick 1)")
    args = ap.parse_args(argv)
    cfg = Config.make(args.quick, args.repeats)
    report = run(cfg)
    out = Path(args.out)
    write_atomic(out / "latest.json", json.dumps(_clean(report), indent=2, allow_nan=False) + "\n")
    write_atomic(out / "latest.md", markdown(report) + "\n")
    print(f"[bench] wrote {out / 'latest.json'} and {out / 'latest.md'}", file=sys.stderr)
    return 1 if report["errors"] else 0


if __name__ == "__main__":
    sys.exit(main())
