"""Per-lane bookkeeping of the lane kernel (what each lane's rollout is doing), as rows of two
small arrays: ``LF`` (NLF, LANES) float64 times and ``LI`` (NLI, LANES) int64 counters and flags.
The lane kernel's arithmetic lives in the register file (:mod:`~.lanes_rows`); these rows are read
one lane at a time by the scalar parts of the loop (:mod:`~.lanes`).
"""

from __future__ import annotations

# ---- LF: times [s] -------------------------------------------------------------------------------
T = 0  # the lane's current sample time t0 + k dt
T0 = 1
T_END = 2
LAST = 3  # the shorter last step
HSUB = 4  # sub-step length H / nsub of the current sample period
TA = 5  # start of the current RK4 step
H = 6  # its length
TE = 7  # its nominal end ta + h (before a split)
T_ST0 = 8  # time of stage 0 (the step's start, on the side SIDE0)
T_LAST = 9  # time of the last stage
T_EVAL = 10  # time of the evaluation in progress
NLF = 11

# ---- LI: counters and flags ----------------------------------------------------------------------
ROLL = 0  # rollout index, -1 for a free lane
K = 1  # sample index
N_FULL = 2
N_STEPS = 3
NSUB = 4
STATUS = 5
N_DONE = 6
IB = 7  # break pointer: breaks[:IB] are behind
PIECES = 8
SUB = 9  # sub-step index j
SIDE0 = 10
SIDE_LAST = 11
HAVE_K1 = 12  # stage 0 is the sample's own evaluation
SPLIT = 13
SEG = 14  # a step of this sample period is pending
PIECE = 15  # the reference piece held in the lane's COEF rows (-1 none)
ALIVE = 16  # running this sample
PART = 17  # takes part in the evaluation in progress
SIDE_EVAL = 18  # the reference's side in the evaluation in progress
KST_TRUE = 19  # kinematics status at the true state (noisy evaluations)
NOISE0 = 20  # the rollout's first row in the noise table (OPT_NOISE_ROW)
NLI = 21

# ---- joint-angle work, (NQ, LANES, 6) ------------------------------------------------------------
Q = 0
Q_PREV = 1
Q_STAGE = 2
Q_MEAS = 3
QD_MEAS = 4
NQ = 5
