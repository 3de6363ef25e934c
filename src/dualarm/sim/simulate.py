"""Closed-loop simulation: the controller (eq. 5-12) driving the plant, as a :class:`Rollout`.

:func:`simulate` runs one reference, :func:`simulate_batch` many in parallel; both use the
compiled RK4 kernel (:mod:`dualarm.sim.kernels`) with the scenario's step ``dt``. Samples are
at t0 + k dt, the last one at the end time. Units: m, rad, s, N, N m.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numba
import numpy as np

from dualarm.errors import SimulationError
from dualarm.model.arm import SINGULAR_TOL
from dualarm.scenario import Scenario, as_scenario
from dualarm.sim import kernels
from dualarm.sim.kernels.layout import (
    OPT_FINT_DT,
    OPT_FINT_N,
    OPT_FINT_T0,
    OPT_NOISE_ROW,
    OPT_REDISTRIBUTE,
    OPT_SUBSTEPS,
    pack_options,
    pack_references,
)
from dualarm.sim.open_loop import (
    internal_tables,
    internal_wrench_table,
    min_norm_inverse_dynamics,
    planned_inverse_dynamics,
)
from dualarm.sim.packed_loop import PackedLoop
from dualarm.sim.plant_batch import PlantBatch, noise_sequence, pack_plants, plant_noise
from dualarm.sim.preflight import check_record_size
from dualarm.sim.rollout_build import BatchRun, build_rollouts
from dualarm.sim.rollout_data import BatchMargins, Rollout
from dualarm.sim.sampling import balanced_order, end_times, sample_times
from dualarm.trajectory.trajectory import Trajectory

REC_KEYS = ("z", "zd", "q", "qd", "tau", "tau_applied", "wrench", "V")


class ClosedLoop(PackedLoop):
    """The compiled closed loop of one scenario, run on its packed parameters
    (:class:`~dualarm.sim.packed_loop.PackedLoop`, which it is).

    Build it once per scenario and pass it down (docs/architecture.md): the planner, the bound
    and the study share one instance instead of looking it up.

    The scenario's dt is the sample (recording, constraint and digital-controller) period; the
    plant is integrated by ``substeps`` RK4 steps per sample, chosen from ``fastest_mode`` [1/s],
    the largest |λ| of the closed loop linearised along the path, so that |λ| h <= 1. Raises
    ScenarioError when that would take more than 1000 steps per sample.
    """

    def noise(self, n_samples: int) -> np.ndarray:
        """(max(n_samples, 1), 12) the plant's measurement noise, or one row of zeros without
        noise; row k is the same for every length (common random numbers)."""
        p = self.scenario.plant
        if not p.has_noise:
            return np.zeros((1, 12))
        return noise_sequence(p, n_samples)

    def n_samples(self, t0: float, t_end: float) -> int:
        return len(sample_times(t0, t_end, self.dt))

    def times(self, t0: float, t_end: float) -> np.ndarray:
        return sample_times(t0, t_end, self.dt)

    def run(
        self,
        trajectories: Sequence[Trajectory],
        t_end: Sequence[float] | float | None = None,
        *,
        record: bool = True,
        stop_on_violation: bool = False,
        plants: Sequence[Scenario] | PlantBatch | None = None,
        kernel: str = "auto",
    ) -> tuple[BatchMargins, dict[str, np.ndarray] | None]:
        """Simulate every reference; returns the margins and, when ``record``, the arrays.

        ``plants``: one simulated robot per rollout instead of the scenario's own (robust
        planning), as scenarios differing from this one in the [plant] keys of
        :data:`~dualarm.sim.plant_batch.PLANT_KEYS` only, or packed by :meth:`plant_batch`; a single
        trajectory is then run on every plant. Each plant's rollout equals the one of its own
        ``ClosedLoop`` bit for bit.

        ``kernel``: "auto" (one rollout: the scalar loop; more: the lane kernel, or the scalar
        batch kernel for references of more than KMAX coefficients), or "lanes" / "scalar" to
        force one (benchmarks and tests; the results are the same bit for bit).
        """
        run = self.recorded_run(
            trajectories, t_end, record=record, stop_on_violation=stop_on_violation,
            plants=plants, kernel=kernel,
        )  # fmt: skip
        if run.rec is not None:  # NaN past each rollout's last sample
            for b in np.flatnonzero(run.margins.samples < run.n_max):
                for k in REC_KEYS:
                    run.rec[k][b, run.margins.samples[b] :] = np.nan
        return run.margins, run.rec

    def recorded_run(
        self,
        trajectories: Sequence[Trajectory],
        t_end: Sequence[float] | float | None = None,
        *,
        record: bool = True,
        stop_on_violation: bool = False,
        plants: Sequence[Scenario] | PlantBatch | None = None,
        kernel: str = "auto",
    ) -> BatchRun:
        """:meth:`run` with the packed batch it ran (:class:`~dualarm.sim.rollout_build.
        BatchRun`); the recorded arrays past each rollout's last sample are left unset."""
        if kernel not in ("auto", "lanes", "scalar"):
            raise SimulationError(f"unknown kernel {kernel!r} (auto, lanes or scalar)")
        trajs = list(trajectories)
        if not trajs:
            raise SimulationError("no trajectory to simulate")
        if plants is not None and not isinstance(plants, PlantBatch):
            plants = self.plant_batch(plants)
        if plants is not None and len(trajs) == 1:
            trajs = trajs * len(plants)
        if plants is not None and len(plants) != len(trajs):
            raise SimulationError(f"{len(trajs)} trajectories for {len(plants)} plants")
        nb = len(trajs)
        t0 = np.array([tr.t0 for tr in trajs])
        ends = end_times(trajs, t_end)
        if not np.all(np.isfinite(ends)) or np.any(ends <= t0):
            raise SimulationError(f"end time must be finite and after the start, got {ends}")
        refs = pack_references([tr.breaks for tr in trajs], [tr.coefs for tr in trajs])
        n_max = max(self.n_samples(a, e) for a, e in zip(t0, ends, strict=True))
        fint = internal_tables(self, trajs, ends)
        opts = pack_options(
            nb,
            dt=self.dt,
            every=self.every,
            saturate=self.scenario.plant.torque_saturation,
            stop_first=stop_on_violation,
            noisy=self.scenario.plant.has_noise,
            record=record,
            singular_tol=SINGULAR_TOL,
            t_end=ends,
            substeps=self.substeps if plants is None else plants.substeps,
            grasp=self.grasp_options,
        )
        if fint is not None:
            opts[:, OPT_FINT_N] = fint.shape[1]
            opts[:, OPT_FINT_T0] = t0
            opts[:, OPT_FINT_DT] = self.dt
        opts[:, OPT_REDISTRIBUTE] = float(self.redistribute)
        if plants is None:
            plants = PlantBatch(
                dynamics=np.broadcast_to(self.dyn_p, (nb, len(self.dyn_p))).copy(),
                friction=np.broadcast_to(self.fric, (nb, 6)).copy(),
                z_start=np.broadcast_to(self.z_start, (nb, 3)).copy(),
                zd_start=np.broadcast_to(self.zd_start, (nb, 3)).copy(),
                substeps=opts[:, OPT_SUBSTEPS],
            )
        rb, rn = (nb, n_max) if record else (1, 1)
        rec = {k: np.empty((rb, rn, 3 if k in ("z", "zd") else 6)) for k in REC_KEYS}
        rec["V"] = np.empty((rb, rn))
        rows = self.margin_rows
        out = (
            np.empty((nb, rows, 6)),
            np.empty((nb, rows, 6), dtype=np.int64),
            np.empty((nb, rows, 6)),
            np.zeros((nb, 2), dtype=np.int64),
        )
        table = fint if fint is not None else np.zeros((nb, 1, 6))
        noise = self.noise(n_max)
        if plants.noise_seeds is not None and self.scenario.plant.has_noise:
            noise, opts[:, OPT_NOISE_ROW] = plant_noise(
                self.scenario.plant, plants.noise_seeds, n_max
            )
        self._launch(kernel, opts, refs, plants, noise, rec, out, ends - t0, table)
        marg, idx, val, info = out
        times = t0[:, None, None] + self.dt * idx
        times = np.minimum(times, ends[:, None, None])
        bm = BatchMargins(marg, idx, val, info[:, 0].copy(), info[:, 1].copy(), times)
        if record and fint is not None:
            rec["internal_wrench"] = fint  # object frame, one row per sample from t0
        return BatchRun(bm, rec if record else None, refs, t0, ends, n_max)

    def _launch(
        self,
        kernel: str,
        opts: np.ndarray,
        refs: tuple[np.ndarray, np.ndarray, np.ndarray],
        plants: PlantBatch,
        noise: np.ndarray,
        rec: dict[str, np.ndarray],
        out: tuple[np.ndarray, ...],
        work: np.ndarray,
        fint: np.ndarray,
    ) -> None:
        """Run the kernel that fits (see :meth:`run`), filling ``rec`` and ``out`` (margins,
        their indices and values, info) in the rollouts' order; ``work`` (B,) their spans [s];
        ``fint`` (B, M, 6) the internal wrench tables.

        The lane kernel runs the paper's distribution without grasp limits; a planned internal
        wrench or grasp limits run on the scalar kernels."""
        breaks, coefs, n_pieces = refs
        nb = len(opts)
        lanes = coefs.shape[-1] <= kernels.KMAX and kernel != "scalar"
        if self.distribution != "min_norm" or self.grasp is not None:
            if kernel == "lanes":
                raise SimulationError(
                    "the lane kernel runs the min_norm distribution without grasp limits only"
                )
            lanes = False
        lanes = lanes and (nb > 1 or kernel == "lanes")
        g, p, q = (self.geo, self.dyn_c), plants, (self.q_ref, noise)
        if nb == 1 and not lanes:  # serial: no worker threads for a single rollout
            kernels.rollout_one(
                *g, p.dynamics[0], p.friction[0], self.gains, self.lim, opts[0], breaks[0],
                coefs[0], fint[0], p.z_start[0], p.zd_start[0], *q, *(rec[k][0] for k in REC_KEYS),
                *(a[0] for a in out),
            )  # fmt: skip
        elif lanes:
            # the lane kernel: blocks of LANES rollouts, one block per thread, each block's queue
            # longest first (block w runs order[w::n_blocks]); results land in place
            n_blocks = max(1, min(numba.get_num_threads(), -(-nb // kernels.LANES)))
            kernels.rollout_lanes(
                np.argsort(-work, kind="stable"), n_blocks, *g, p.dynamics, p.friction,
                self.gains, self.lim, opts, n_pieces, breaks, coefs, p.z_start, p.zd_start, *q,
                *(rec[k] for k in REC_KEYS), *out,
            )  # fmt: skip
        else:
            # the scalar batch kernel: the threads' contiguous chunks balanced, longest first,
            # dealt round-robin
            o = balanced_order(work, numba.get_num_threads())
            shuffled = [a[o] for a in out]
            recp = {k: v[o] for k, v in rec.items()} if rec["z"].shape[0] == nb else rec
            kernels.rollout_batch(
                *g, p.dynamics[o], p.friction[o], self.gains, self.lim, opts[o], n_pieces[o],
                breaks[o], coefs[o], fint[o], p.z_start[o], p.zd_start[o], *q,
                *(recp[k] for k in REC_KEYS), *shuffled,
            )  # fmt: skip
            for a, b in zip(out, shuffled, strict=True):
                a[o] = b
            if recp is not rec:
                for k in REC_KEYS:
                    rec[k][o] = recp[k]

    @property
    def margin_rows(self) -> int:
        """Rows of the margins this loop tracks: angle, velocity, torque (and grasp with
        grasp limits), in the order of :data:`~dualarm.sim.constraints.CONSTRAINTS`."""
        return 3 if self.grasp is None else 4

    def internal_wrench(self, trajectory: Trajectory, t_end: float | None = None) -> np.ndarray:
        """(M, 6) the controller's planned internal wrench (object frame) along ``trajectory``
        at t0 + k dt (:func:`~dualarm.sim.open_loop.internal_wrench_table`)."""
        return internal_wrench_table(self, trajectory, t_end)

    def plant_batch(self, plants: Sequence[Scenario], *, check_start: bool = False) -> PlantBatch:
        """The simulated robots of ``plants`` packed for :meth:`run` (``plants=``)
        (:func:`~dualarm.sim.plant_batch.pack_plants`; ``check_start``: each plant's start pose
        checked as its own loop would)."""
        return pack_plants(self, plants, check_start=check_start)

    def inverse_dynamics(
        self, z: np.ndarray, zd: np.ndarray, zdd: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q̇, τ) (N, 6): the controller model's minimum-norm inverse dynamics along
        (z, ż, z̈) (N, 3), compiled (:func:`~dualarm.sim.open_loop.min_norm_inverse_dynamics`)."""
        return min_norm_inverse_dynamics(self, z, zd, zdd)

    def planned_inverse_dynamics(
        self, z: np.ndarray, zd: np.ndarray, zdd: np.ndarray, *, ideal: bool = False
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q̇, τ) (N, 6) with the loop's load distribution
        (:func:`~dualarm.sim.open_loop.planned_inverse_dynamics`)."""
        return planned_inverse_dynamics(self, z, zd, zdd, ideal=ideal)

    def status_text(self, code: int) -> str:
        """The reason a rollout with status ``code`` stopped ("" when it completed)."""
        return "" if code == kernels.OK else kernels.STATUS_TEXT[int(code)]


LOOP_CACHE_SIZE = 8
"""Scenarios whose :class:`ClosedLoop` :func:`shared_loop` keeps (least recently used out)."""


@lru_cache(maxsize=LOOP_CACHE_SIZE)
def _cached_loop(scenario: Scenario) -> ClosedLoop:
    return ClosedLoop(scenario)


def shared_loop(scenario: Scenario) -> ClosedLoop:
    """The :class:`ClosedLoop` of ``scenario``, built once per scenario *value*: keyed on the
    frozen dataclasses' hash and equality (their content, never their ``id``), so an equal
    scenario loaded again finds it and a changed one (a new value) builds its own. For the
    calls that are given no ``closed_loop=``; the loop it returns is shared, not to be
    changed. A scenario that cannot be hashed gets a loop of its own."""
    try:
        hash(scenario)
    except TypeError:
        return ClosedLoop(scenario)
    return _cached_loop(scenario)


def simulate_batch(
    scenario: Scenario | str,
    trajectories: Sequence[Trajectory],
    *,
    t_end: Sequence[float] | float | None = None,
    stop_on_violation: bool = False,
    closed_loop: ClosedLoop | None = None,
) -> list[Rollout]:
    """Simulate a batch of references in parallel; one :class:`Rollout` each.

    ``scenario``: a :class:`Scenario`, a built-in name or a TOML path; ``closed_loop``: the
    scenario's :class:`ClosedLoop` when the caller already built it (else the one
    :func:`shared_loop` keeps for the scenario's value).
    """
    loop = closed_loop if closed_loop is not None else shared_loop(as_scenario(scenario))
    check_record_size(loop.dt, trajectories, end_times(trajectories, t_end))
    run = loop.recorded_run(trajectories, t_end, record=True, stop_on_violation=stop_on_violation)
    return build_rollouts(loop, trajectories, run)


def simulate(
    scenario: Scenario | str,
    trajectory: Trajectory,
    *,
    t_end: float | None = None,
    stop_on_violation: bool = False,
    closed_loop: ClosedLoop | None = None,
) -> Rollout:
    """Simulate the closed loop of ``scenario`` tracking ``trajectory`` (eq. 5-12 + plant).

    Parameters
    ----------
    t_end : end time [s]; default the trajectory's end (the reference then rests at the goal,
        so a later end shows the settling)
    stop_on_violation : stop at the first sample that breaks a limit of eq. 19
    closed_loop : the scenario's :class:`ClosedLoop` when the caller already built it
    """
    return simulate_batch(
        scenario,
        [trajectory],
        t_end=t_end,
        stop_on_violation=stop_on_violation,
        closed_loop=closed_loop,
    )[0]
