"""The register file of the lane kernel: every per-rollout scalar of a block of LANES rollouts as
one row of LANES values, in one flat array ``R`` (row ``x`` of lane ``l`` at ``x * LANES + l``).

The row offsets are module-level integers laid out from one (name, size) list (``_block``), so numba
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

_next_row = 0


def _block(size: int) -> int:
    """The first row of a block of ``size`` rows placed after every block before it."""
    global _next_row
    first, _next_row = _next_row, _next_row + size
    return first


# The register file's blocks in order, one (name, size) each: a block's offset is the sum of
# the sizes before it, a module-level integer (a compile-time constant of every kernel that
# imports it). Adding a quantity is adding its line here.

# state, and the point where the loop is evaluated (a sample or an RK4 stage)
Z = _block(3)
ZD = _block(3)
IN_Z = _block(3)
IN_ZD = _block(3)
SAVE_Z = _block(3)  # the true stage state while the controller sees the estimate
SAVE_ZD = _block(3)
KZ = _block(12)  # RK4 stage slopes: stage s, component a at 3 s + a
KZD = _block(12)
ZDD = _block(3)
STEP_C = _block(1)  # stage offset c [s] and step length h [s] of each lane
STEP_H = _block(1)
CTH = _block(1)  # cos θ, sin θ at IN_Z
STH = _block(1)
# kinematics at IN (eq. 1): see kinematics.kinematics
CS = _block(12)  # 6 i + 2 j + (0 cos, 1 sin)
CD = _block(6)  # 3 i + pair
SD = _block(6)
J = _block(18)  # 9 i + 3 row + col
JI = _block(18)
A = _block(18)  # 3 k + col
B = _block(18)
QD = _block(6)
PHID = _block(6)  # 3 i + j
RC = _block(4)  # contact offsets, 2 i + (x, y)
KST = _block(1)  # kinematics status (float)
# reference at the evaluation time: piece coefficients of each lane, time into it, inside
COEF = _block(3 * KMAX)  # KMAX a + j
RTAU = _block(1)
RIN = _block(1)
ZR = _block(3)
ZRD = _block(3)
ZRDD = _block(3)
# controller (eq. 5-12) and its work
TAU = _block(6)  # the command in effect
TAU_NEW = _block(6)  # the controller's output at this evaluation
TAU_APP = _block(6)
V = _block(1)
V_NEW = _block(1)
FD = _block(6)
QDR = _block(6)
QDDR = _block(6)
S = _block(6)
HS = _block(6)
# plant work
BZ = _block(6)
U = _block(6)
HA = _block(6)
QDD = _block(6)
VV = _block(6)
F = _block(6)
DET = _block(1)
# per-lane parameters: the controller's and the plant's dynamics, friction
DC = _block(DYN_SIZE)
DP = _block(DYN_SIZE)
FR = _block(6)
NROWS = _next_row
"""Rows of the register file."""

assert DP - DC == DYN_SIZE and FR - DP == DYN_SIZE, "lane rows out of date with the layout"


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
