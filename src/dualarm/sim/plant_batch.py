"""The simulated robot: how it differs from the controller's model.

The plant is the reduced closed-chain dynamics (see :mod:`dualarm.model.system`) with its own
object and link mass scales, viscous joint friction, an initial pose error, seeded sensor noise
on the measured q and q̇, an optional digital controller (sample period, zero-order hold) and
torque saturation at the actuator limit. Everything defaults to the ideal case.
Units: m, rad, s, kg, N m.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from dualarm.errors import SimulationError
from dualarm.model.arm import SINGULAR_TOL
from dualarm.model.system import DualArmSystem
from dualarm.scenario import PlantParams, Scenario, as_array
from dualarm.sim.kernels.layout import pack_dynamics
from dualarm.sim.kernels.stiffness import integration_substeps
from dualarm.sim.packed_loop import PackedLoop, friction
from dualarm.sim.preflight import check_plant_start

NOISE_BLOCK = 1024
"""Rows of measurement noise drawn at a time: a sequence grows by whole blocks."""
NOISE_CACHE_BYTES = 64 * 2**20
"""Standard-normal draws kept across runs (least recently used seed out first): the robust
search runs the same plants at many durations."""

_DRAWN: OrderedDict[int, tuple[np.random.Generator, np.ndarray]] = OrderedDict()
_DRAWN_LOCK = threading.Lock()
_drawn_bytes = 0


def _standard_normals(seed: int, n_blocks: int) -> np.ndarray:
    """(n_blocks NOISE_BLOCK, 12) read-only: the first n_blocks blocks of ``seed``'s stream of
    standard normals, each block one ``standard_normal((NOISE_BLOCK, 12))`` draw in turn, kept
    (with the generator, to draw on) for the next call."""
    global _drawn_bytes
    with _DRAWN_LOCK:
        entry = _DRAWN.pop(seed, None)
        if entry is None:
            rng, raw = np.random.default_rng(seed), np.empty((0, 12))
        else:
            rng, raw = entry
        have = len(raw) // NOISE_BLOCK
        if have < n_blocks:
            more = [rng.standard_normal((NOISE_BLOCK, 12)) for _ in range(n_blocks - have)]
            _drawn_bytes -= raw.nbytes
            raw = np.concatenate([raw, *more])
            raw.flags.writeable = False
            _drawn_bytes += raw.nbytes
        _DRAWN[seed] = (rng, raw)
        while _drawn_bytes > NOISE_CACHE_BYTES and len(_DRAWN) > 1:
            _drawn_bytes -= _DRAWN.popitem(last=False)[1][1].nbytes
    return raw[: n_blocks * NOISE_BLOCK]


def noise_sequence(plant: PlantParams, n_samples: int) -> np.ndarray:
    """(n_samples, 12) measurement noise [q noise (6) rad, q̇ noise (6) rad/s], one row per
    controller sample.

    Drawn from ``plant.noise_seed`` in fixed blocks, so row k is the same whatever the length:
    every candidate duration sees the same noise (common random numbers).
    """
    n_blocks = max(1, -(-int(n_samples) // NOISE_BLOCK))
    raw = _standard_normals(int(plant.noise_seed), n_blocks)
    scale = np.concatenate(
        [np.full(6, plant.joint_angle_noise), np.full(6, plant.joint_velocity_noise)]
    )
    return raw[: max(1, int(n_samples))] * scale


PLANT_KEYS = (
    "object_mass_scale",
    "link_mass_scale",
    "initial_error",
    "viscous_friction",
    "noise_seed",
)
"""The [plant] keys that may differ from rollout to rollout in one batch (the rest, the noise
amplitudes, the controller period and saturation, are the batch's)."""


def plant_noise(
    plant: PlantParams, seeds: np.ndarray, n_samples: int
) -> tuple[np.ndarray, np.ndarray]:
    """(table (S max(n_samples, 1), 12), first rows (len(seeds),)): the measurement noise of
    each seed of ``seeds`` with ``plant``'s amplitudes, one :func:`noise_sequence` per distinct
    seed stacked, and the row where each rollout's own sequence starts."""
    distinct, which = np.unique(np.asarray(seeds, dtype=np.int64), return_inverse=True)
    n = max(1, int(n_samples))
    table = np.concatenate([noise_sequence(replace(plant, noise_seed=int(s)), n) for s in distinct])
    return table, (which.reshape(-1) * n).astype(float)


@dataclass(frozen=True)
class PlantBatch:
    """One simulated robot per rollout, packed for the batch kernel (robust planning runs one
    reference on many sampled plants): each plant's dynamics (N, DYN_SIZE) in the kernel layout
    (:mod:`dualarm.sim.kernels.layout`), viscous friction (N, 6) [N m s/rad], initial object
    state z_start, zd_start (N, 3) [m, rad, m/s, rad/s], RK4 sub-steps per sample (N,) and the
    noise seeds (N,) (None: every plant the loop's own noise)."""

    dynamics: np.ndarray
    friction: np.ndarray
    z_start: np.ndarray
    zd_start: np.ndarray
    substeps: np.ndarray
    noise_seeds: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = len(self.dynamics)
        arrays = (self.friction, self.z_start, self.zd_start, self.substeps, self.noise_seeds)
        shapes = [a.shape[0] for a in arrays if a is not None]
        if any(s != n for s in shapes):
            raise ValueError(
                f"a plant batch needs one row per plant in every array, got {n}, {shapes}"
            )

    def __len__(self) -> int:
        return len(self.dynamics)

    def take(self, rows: np.ndarray) -> PlantBatch:
        """The plants ``rows`` (indices, repeats allowed) of this batch."""
        seeds = None if self.noise_seeds is None else self.noise_seeds[rows]
        return PlantBatch(
            self.dynamics[rows],
            self.friction[rows],
            self.z_start[rows],
            self.zd_start[rows],
            self.substeps[rows],
            seeds,
        )


def pack_plants(
    loop: PackedLoop, plants: Sequence[Scenario], *, check_start: bool = False
) -> PlantBatch:
    """The simulated robots of ``plants`` packed for :meth:`ClosedLoop.run` (``plants=``): scenarios
    that differ from ``loop``'s only in the [plant] keys of PLANT_KEYS; each with the RK4
    sub-steps its own loop would take. ``check_start``: each plant's start pose checked first,
    as its own loop would (:func:`~dualarm.sim.preflight.check_plant_start`), plant by plant."""
    rows = []
    for sc in plants:
        same = {k: getattr(loop.scenario.plant, k) for k in PLANT_KEYS}
        # the scenarios are valid: compared as they are, no re-validation (Scenario.replace)
        if replace(sc, name=loop.scenario.name, plant=replace(sc.plant, **same)) != loop.scenario:
            raise SimulationError(
                f"plant {sc.name!r} differs from {loop.scenario.name!r} beyond the plant "
                f"keys {', '.join(PLANT_KEYS)}"
            )
        model = DualArmSystem.plant(sc)
        z0 = as_array(sc.task.start) + as_array(sc.plant.initial_error)
        if check_start:
            check_plant_start(sc, model, z0)
        dyn = pack_dynamics(model)
        fric = friction(sc.plant)
        args = (loop.geo, loop.dyn_c, dyn, fric, loop.gains, SINGULAR_TOL)
        _, n = integration_substeps(
            args, sc.task.start, sc.task.goal, loop.dt, loop.every == 0, sc.name
        )
        rows.append((dyn, fric, z0, n, sc.plant.noise_seed))
    if not rows:
        raise SimulationError("no plant to simulate")
    return PlantBatch(
        dynamics=np.stack([r[0] for r in rows]),
        friction=np.stack([r[1] for r in rows]),
        z_start=np.stack([r[2] for r in rows]),
        zd_start=np.tile(loop.zd_start, (len(rows), 1)),
        substeps=np.array([r[3] for r in rows], dtype=float),
        noise_seeds=np.array([r[4] for r in rows], dtype=np.int64),
    )
