"""The register file of the lane kernel: every per-rollout scalar of a block of LANES rollouts as
one row of LANES values, in one flat array ``R`` (row ``x`` of lane ``l`` at ``x * LANES + l``).

The row offsets are module-level integers generated from one (name, size) table (ROWS), so numba
freezes them into the machine code: every access of a lane loop is a constant offset from one
base pointer, which lets LLVM vectorise the loop across lanes (structure of arrays, lanes innermost). Naming follows the scalar kernel
(:mod:`~dualarm.sim.kernels.kinematics`, :mod:`~dualarm.sim.kernels.controller`,
:mod:`~dualarm.sim.kernels.plant`); multi-index blocks are row-major as there.
"""

from __future__ import annotations

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.layout import DYN_SIZE

LANES = 8
"""Rollouts advanced together by one block (two AVX2 vectors of float64)."""
KMAX = 8
"""Most polynomial coefficients per piece the lane kernel holds (degree 7)."""

ROWS = (
    # state, and the point where the loop is evaluated (a sample or an RK4 stage)
    ("Z", 3),
    ("ZD", 3),
    ("IN_Z", 3),
    ("IN_ZD", 3),
    ("SAVE_Z", 3),  # the true stage state while the controller sees the estimate
    ("SAVE_ZD", 3),
    ("KZ", 12),  # RK4 stage slopes: stage s, component a at 3 s + a
    ("KZD", 12),
    ("ZDD", 3),
    ("STEP_C", 1),  # stage offset c [s] and step length h [s] of each lane
    ("STEP_H", 1),
    ("CTH", 1),  # cos θ, sin θ at IN_Z
    ("STH", 1),
    # kinematics at IN (eq. 1): see kinematics.kinematics
    ("CS", 12),  # 6 i + 2 j + (0 cos, 1 sin)
    ("CD", 6),  # 3 i + pair
    ("SD", 6),
    ("J", 18),  # 9 i + 3 row + col
    ("JI", 18),
    ("A", 18),  # 3 k + col
    ("B", 18),
    ("QD", 6),
    ("PHID", 6),  # 3 i + j
    ("RC", 4),  # contact offsets, 2 i + (x, y)
    ("KST", 1),  # kinematics status (float)
    # reference at the evaluation time: piece coefficients of each lane, time into it, inside
    ("COEF", 3 * KMAX),  # KMAX a + j
    ("RTAU", 1),
    ("RIN", 1),
    ("ZR", 3),
    ("ZRD", 3),
    ("ZRDD", 3),
    # controller (eq. 5-12) and its work
    ("TAU", 6),  # the command in effect
    ("TAU_NEW", 6),  # the controller's output at this evaluation
    ("TAU_APP", 6),
    ("V", 1),
    ("V_NEW", 1),
    ("FD", 6),
    ("QDR", 6),
    ("QDDR", 6),
    ("S", 6),
    ("HS", 6),
    # plant work
    ("BZ", 6),
    ("U", 6),
    ("HA", 6),
    ("QDD", 6),
    ("VV", 6),
    ("F", 6),
    ("DET", 1),
    # per-lane parameters: the controller's and the plant's dynamics, friction
    ("DC", DYN_SIZE),
    ("DP", DYN_SIZE),
    ("FR", 6),
)
"""(name, rows) of every block of the register file, in order: a block's offset is the sum of
the sizes before it, set below as the module-level integer ``name`` (a compile-time constant of
every kernel that imports it). Adding a quantity is adding its line here."""

OFFSETS: dict[str, int] = {}
"""name -> first row, from ROWS."""
NROWS = 0
"""Rows of the register file."""
for _name, _size in ROWS:
    OFFSETS[_name] = NROWS
    NROWS += _size
globals().update(OFFSETS)
del _name, _size

assert len(OFFSETS) == len(ROWS), "a register block named twice"
assert OFFSETS["DP"] - OFFSETS["DC"] == DYN_SIZE and OFFSETS["FR"] - OFFSETS["DP"] == DYN_SIZE, (
    "lane rows out of date with the layout"
)


@njit(cache=CACHE, error_model="numpy", inline="always")
def at(R, row, n):
    """Row ``row`` of lane n."""
    return R[row * LANES + n]


@njit(cache=CACHE, error_model="numpy", inline="always")
def get3(R, row, n):
    """Rows row .. row + 2 of lane n, a triple."""
    return R[row * LANES + n], R[(row + 1) * LANES + n], R[(row + 2) * LANES + n]


@njit(cache=CACHE, error_model="numpy", inline="always")
def put2(R, row, n, t):
    """Rows row, row + 1 of lane n = the pair t."""
    R[row * LANES + n] = t[0]
    R[(row + 1) * LANES + n] = t[1]


@njit(cache=CACHE, error_model="numpy", inline="always")
def put3(R, row, n, t):
    """Rows row .. row + 2 of lane n = the triple t."""
    R[row * LANES + n] = t[0]
    R[(row + 1) * LANES + n] = t[1]
    R[(row + 2) * LANES + n] = t[2]


@njit(cache=CACHE, error_model="numpy", inline="always")
def put6(R, row, n, t):
    """Rows row .. row + 5 of lane n = the 6-tuple t."""
    put3(R, row, n, (t[0], t[1], t[2]))
    put3(R, row + 3, n, (t[3], t[4], t[5]))


@njit(cache=CACHE, error_model="numpy", inline="always")
def put9(R, row, n, t):
    """Rows row .. row + 8 of lane n = the 9-tuple t (a 3x3 block row-major)."""
    put3(R, row, n, (t[0], t[1], t[2]))
    put3(R, row + 3, n, (t[3], t[4], t[5]))
    put3(R, row + 6, n, (t[6], t[7], t[8]))
