"""The packed arrays the compiled kernels read, defined once: named offsets, status codes and the
functions that pack a model into them.

Every offset is a module-level integer, so numba freezes it into the machine code as a constant;
the packing functions below and the kernels use the same names. All arrays are float64.

- geometry ``geo`` (2, GEO_SIZE): one row per arm, columns ``GEO_*``;
- dynamics ``dyn`` (DYN_SIZE,): per arm i the block at ``DYN_ARM * i`` (the 3x3 coupling M of the
  absolute-angle inertia row-major, link inertias, rotor inertias, g μ), then the object's mass,
  inertia and weight. One for the controller's model, one for the plant;
- gains (GAINS_SIZE,): γ (3), K_s (6), desired squeeze normal force per contact (2), eq. 5-12;
- limits ``lim`` (4, 6): rows ``LIM_*`` (eq. 19);
- options ``opts`` (OPTS_SIZE,): entries ``OPT_*``;
- internal wrench table ``fint`` (M, 6): each arm's planned internal wrench (f_x, f_y, m) in
  the object frame, rows at ``OPT_FINT_T0 + k OPT_FINT_DT`` (``OPT_FINT_N`` rows);
- margins (MARGIN_ROWS, 6): rows ``MARGIN_*``; ``info`` (2,): ``INFO_STATUS``, ``INFO_SAMPLES``.

Units: m, rad, s, kg, N, N m.
"""

from __future__ import annotations

import numpy as np

from dualarm.errors import SimulationError
from dualarm.model.system import DualArmSystem

# ---- status codes of a rollout ------------------------------------------------------------------
OK, VIOLATION, DIVERGED, WORKSPACE, SINGULAR = 0, 1, 2, 3, 4
DIVERGENCE_SPEED = 1e3
"""Object speed [m/s or rad/s] taken as a diverged integration."""
STATUS_TEXT = {
    OK: "ok",
    VIOLATION: "stopped at the first limit violation",
    DIVERGED: "the simulation diverged (non-finite state or an object speed above 1000 m/s)",
    WORKSPACE: "the object left an arm's workspace (inverse kinematics has no solution)",
    SINGULAR: "an arm reached a singular configuration",
}

# ---- geometry: columns of geo[i] -----------------------------------------------------------------
GEO_BASE_X = 0
GEO_BASE_Y = 1
GEO_L1 = 2
GEO_L2 = 3
GEO_L3 = 4
GEO_GRASP_X = 5  # grasp point in the object frame
GEO_GRASP_Y = 6
GEO_COS_GRASP = 7  # cos, sin of the grasp angle (last link against the object)
GEO_SIN_GRASP = 8
GEO_ELBOW = 9  # elbow sign ±1
GEO_TURNS = 10  # 2π times the whole turns of φ_3 - grasp angle - θ at the start
GEO_SIZE = 11

# ---- dynamics: offsets into dyn ------------------------------------------------------------------
DYN_ARM = 18  # stride of one arm's block
DYN_M00 = 0  # M row-major within the block: M_ab at DYN_M00 + 3 a + b
DYN_M01 = 1
DYN_M02 = 2
DYN_M11 = 4
DYN_M12 = 5
DYN_M22 = 8
DYN_LINK_INERTIA = 9  # (3,)
DYN_ROTOR = 12  # (3,)
DYN_GRAVITY = 15  # (3,) g μ_a
DYN_OBJECT_MASS = 36
DYN_OBJECT_INERTIA = 37
DYN_OBJECT_WEIGHT = 38  # mass g
DYN_SIZE = 39

# ---- gains ---------------------------------------------------------------------------------------
GAIN_GAMMA = 0  # (3,)
GAIN_KS = 3  # (6,)
GAIN_SQUEEZE = 9  # (2,)
GAINS_SIZE = 11

# ---- limits: rows of lim -------------------------------------------------------------------------
LIM_Q_MIN = 0
LIM_Q_MAX = 1
LIM_QD_MAX = 2
LIM_TAU_MAX = 3

# ---- options -------------------------------------------------------------------------------------
OPT_DT = 0  # sample (recording and controller) period [s]
OPT_EVERY = 1  # samples per controller sample (0 = continuous control)
OPT_SATURATE = 2  # 0/1
OPT_STOP_FIRST = 3  # stop at the first violation, 0/1
OPT_NOISY = 4  # 0/1
OPT_RECORD = 5  # 0/1
OPT_SING_TOL = 6  # singular tolerance on |sin q_2|
OPT_T_END = 7  # [s]
OPT_SUBSTEPS = 8  # RK4 steps per sample period (>= 1)
OPT_FINT_N = 9  # rows of the planned internal wrench table (0: none, the paper's E⁺ alone)
OPT_FINT_T0 = 10  # time of its first row [s]
OPT_FINT_DT = 11  # spacing of its rows [s] (linear interpolation, held beyond the ends)
OPT_GRASP = 12  # 0/1: track the grasp limits on the plant's contact wrenches
OPT_FN_MIN = 13  # normal force bounds [N]
OPT_FN_MAX = 14
OPT_MU = 15  # friction coefficient (inf: no friction limit)
OPT_M_MAX = 16  # |moment| limit [N m] (inf: none)
OPT_W_SCALE = 17  # force scale of the normal and friction margins [N] (the object's weight)
OPT_NOISE_ROW = 18  # the rollout's first row in the batch's noise table (per-plant noise)
OPT_REDISTRIBUTE = 19  # 0/1: the command redistributed online over the internal wrench
OPTS_SIZE = 20

# ---- outputs -------------------------------------------------------------------------------------
MARGIN_ANGLE = 0
MARGIN_VELOCITY = 1
MARGIN_TORQUE = 2
MARGIN_GRASP = 3  # columns 3 i + (normal, friction, moment) for arm i
MARGIN_ROWS = 4
INFO_STATUS = 0
INFO_SAMPLES = 1

# ---- measurement noise: columns of a noise row ---------------------------------------------------
NOISE_Q = 0  # (6,) joint angle noise [rad]
NOISE_QD = 6  # (6,) joint velocity noise [rad/s]


def pack_geometry(system: DualArmSystem) -> np.ndarray:
    """(2, GEO_SIZE) kernel geometry of both arms."""
    geo = np.zeros((2, GEO_SIZE))
    q0 = system.start_configuration
    th0 = system.scenario.task.start[2]
    for i, arm in enumerate(system.arms):
        if arm.n != 3:
            raise SimulationError("the compiled simulator needs 3-link arms")
        geo[i, GEO_BASE_X : GEO_BASE_Y + 1] = arm.base
        geo[i, GEO_L1 : GEO_L3 + 1] = arm.lengths
        geo[i, GEO_GRASP_X : GEO_GRASP_Y + 1] = system.grasp.points[i]
        geo[i, GEO_COS_GRASP] = np.cos(system.grasp.angles[i])
        geo[i, GEO_SIN_GRASP] = np.sin(system.grasp.angles[i])
        geo[i, GEO_ELBOW] = system.elbows[i]
        phi3 = float(np.sum(q0[3 * i : 3 * i + 3]))
        turns = np.round((phi3 - system.grasp.angles[i] - th0) / (2 * np.pi))
        geo[i, GEO_TURNS] = 2 * np.pi * turns
    return geo


def pack_dynamics(system: DualArmSystem) -> np.ndarray:
    """(DYN_SIZE,) kernel dynamic parameters of a model (the controller's or the plant's)."""
    dyn = np.zeros(DYN_SIZE)
    for i, arm in enumerate(system.arms):
        b = DYN_ARM * i
        dyn[b + DYN_M00 : b + DYN_M22 + 1] = arm.M.ravel()
        dyn[b + DYN_LINK_INERTIA : b + DYN_LINK_INERTIA + 3] = arm.inertias
        dyn[b + DYN_ROTOR : b + DYN_ROTOR + 3] = arm.rotors
        dyn[b + DYN_GRAVITY : b + DYN_GRAVITY + 3] = arm.gravity * arm.mu
    body = system.body
    dyn[DYN_OBJECT_MASS] = body.mass
    dyn[DYN_OBJECT_INERTIA] = body.inertia
    dyn[DYN_OBJECT_WEIGHT] = body.mass * body.gravity
    return dyn


def pack_gains(gamma: np.ndarray, Ks: np.ndarray, squeeze: np.ndarray) -> np.ndarray:
    """(GAINS_SIZE,) controller gains γ (3,) [1/s], K_s (6,) [N m s/rad] and the squeeze normal
    force per contact (2,) [N] (eq. 5-12)."""
    gains = np.zeros(GAINS_SIZE)
    gains[GAIN_GAMMA : GAIN_GAMMA + 3] = gamma
    gains[GAIN_KS : GAIN_KS + 6] = Ks
    gains[GAIN_SQUEEZE : GAIN_SQUEEZE + 2] = squeeze
    return gains


def pack_references(
    breaks: list[np.ndarray], coefs: list[np.ndarray]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Piecewise-polynomial references padded to one batch: breaks (B, P+1) [s], coefficients
    (B, P, 3, K) (zeros past each reference's pieces and degree) and the pieces of each (B,)."""
    nb = len(breaks)
    P = max(len(c) for c in coefs)
    K = max(c.shape[-1] for c in coefs)
    out_b = np.zeros((nb, P + 1))
    out_c = np.zeros((nb, P, 3, K))
    n_pieces = np.zeros(nb, dtype=np.int64)
    for b, (br, c) in enumerate(zip(breaks, coefs, strict=True)):
        n = len(c)
        n_pieces[b] = n
        out_b[b, : n + 1] = br
        out_c[b, :n, :, : c.shape[-1]] = c
    return out_b, out_c, n_pieces


def pack_options(
    n: int,
    *,
    dt: float,
    every: int,
    saturate: bool,
    stop_first: bool,
    noisy: bool,
    record: bool,
    singular_tol: float,
    t_end: np.ndarray,
    substeps: np.ndarray | int,
    grasp: tuple[float, float, float, float, float] | None = None,
) -> np.ndarray:
    """(n, OPTS_SIZE) options of n rollouts; ``t_end`` and ``substeps`` one each or one for all.

    ``grasp``: (f_min, f_max, μ, m_max, force scale) [N, N, -, N m, N] to track the grasp limits
    (DESIGN §13), or None. The internal wrench table's entries are set by the caller.
    """
    opts = np.zeros((n, OPTS_SIZE))
    opts[:, OPT_DT] = dt
    opts[:, OPT_EVERY] = every
    opts[:, OPT_SATURATE] = float(saturate)
    opts[:, OPT_STOP_FIRST] = float(stop_first)
    opts[:, OPT_NOISY] = float(noisy)
    opts[:, OPT_RECORD] = float(record)
    opts[:, OPT_SING_TOL] = singular_tol
    opts[:, OPT_T_END] = t_end
    opts[:, OPT_SUBSTEPS] = substeps
    if grasp is not None:
        opts[:, OPT_GRASP] = 1.0
        opts[:, OPT_FN_MIN : OPT_W_SCALE + 1] = grasp
    return opts
