"""A recorded batch as public results: the packed batch a :class:`~dualarm.sim.simulate.
ClosedLoop` ran (:class:`BatchRun`) and its :class:`~dualarm.sim.rollout_data.Rollout` s.

The sample times, the reference there and the contact-frame wrenches are computed for the
whole batch by one compiled pass (:func:`~dualarm.sim.kernels.recorded.recorded_extras`,
bit for bit the numpy model's); each Rollout then holds views of the batch's arrays.
Units: m, rad, s, N, N m.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from dualarm.model.grasp import to_base_frame
from dualarm.sim.kernels import recorded_extras
from dualarm.sim.packed_loop import PackedLoop
from dualarm.sim.rollout_data import LIMIT_KEYS, BatchMargins, Rollout
from dualarm.sim.sampling import sample_count
from dualarm.trajectory.trajectory import Trajectory


@dataclass(frozen=True)
class BatchRun:
    """One :meth:`ClosedLoop.run` with what it packed: its margins, the recorded arrays (None
    without recording; rows past each rollout's ``margins.samples`` unset), the packed
    references (breaks (B, P+1), coefs (B, P, 3, K), pieces (B,)), start and end times (B,)
    [s] and the recorded rows per rollout ``n_max``."""

    margins: BatchMargins
    rec: dict[str, np.ndarray] | None
    refs: tuple[np.ndarray, np.ndarray, np.ndarray]
    t0: np.ndarray
    ends: np.ndarray
    n_max: int


def build_rollouts(
    loop: PackedLoop, trajectories: Sequence[Trajectory], run: BatchRun
) -> list[Rollout]:
    """The :class:`Rollout` of every rollout of a recorded ``run`` of ``trajectories``."""
    rec = run.rec
    assert rec is not None
    bm = run.margins
    nb, n = len(trajectories), run.n_max
    grid = np.array(
        [sample_count(float(e - a), loop.dt) for a, e in zip(run.t0, run.ends, strict=True)],
        dtype=np.int64,
    )
    t = np.empty((nb, n))
    zr, zrd, zrdd = np.empty((nb, n, 3)), np.empty((nb, n, 3)), np.empty((nb, n, 3))
    contact = np.empty((nb, n, 2, 3))
    angles = np.ascontiguousarray(loop.model.grasp.angles, dtype=float)
    recorded_extras(
        *run.refs, run.t0, run.ends, loop.dt, grid, bm.samples.astype(np.int64), angles,
        rec["z"], rec["wrench"], t, zr, zrd, zrdd, contact,
    )  # fmt: skip
    lim = loop.model.limits
    limits = dict(zip(LIMIT_KEYS, (lim.q_min, lim.q_max, lim.qd_max, lim.tau_max), strict=True))
    fint = rec.get("internal_wrench")
    name = loop.scenario.name
    out = []
    for b, tr in enumerate(trajectories):
        k = int(bm.samples[b])
        z = rec["z"][b, :k]
        out.append(
            Rollout(
                scenario=name,
                trajectory=tr,
                t=t[b, :k],
                z=z,
                zd=rec["zd"][b, :k],
                z_ref=zr[b, :k],
                zd_ref=zrd[b, :k],
                zdd_ref=zrdd[b, :k],
                q=rec["q"][b, :k],
                qd=rec["qd"][b, :k],
                tau=rec["tau"][b, :k],
                tau_applied=rec["tau_applied"][b, :k],
                wrench=rec["wrench"][b, :k],
                contact=contact[b, :k],
                V=rec["V"][b, :k],
                status_code=int(bm.status[b]),
                limits=limits,
                grasp=loop.grasp_options,
                internal_wrench=None if fint is None else to_base_frame(fint[b][:k], z[:, 2]),
            )
        )
    return out
