"""How stiff the closed loop is: its fastest linear mode along the task's path, and the RK4 steps
per sample period that integrate it stably and accurately.

With continuous control the integrator sees the controller (eq. 5-12) in the right-hand side:
the feedback K_s through the reduced inertia Aᵀ H A + H_z can be fast on a light chain (no rotor
inertia). With a digital controller the torque is held between controller samples, so the
integrator sees the plant alone (friction through the inertia). The Jacobian of the right-hand
side d/dt (z, ż) is taken by central differences of the compiled right-hand side at rest at a
few poses along the straight start -> goal path (z_ref resting there), and the largest |λ| of its
eigenvalues is the fastest mode. RK4 is stable for real λ h > -2.785; the step is kept at
|λ| h <= STEP_RHO = 1, a factor 2.8 below that (paths off the straight line, nonlinearity) and
where RK4's per-step amplification error (|λ| h)^5 / 120 stays under 1 %.
Twin: the numpy model through :mod:`dualarm.sim.scipy_twin`'s right-hand side (tests).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.controller import WORK as CONTROLLER_WORK
from dualarm.sim.kernels.controller import controller
from dualarm.sim.kernels.kinematics import kinematics, kinematics_buffers
from dualarm.sim.kernels.plant import WORK as PLANT_WORK
from dualarm.sim.kernels.plant import plant_accel

STEP_RHO = 1.0
"""Largest |λ| h the sub-step choice allows."""
MAX_SUBSTEPS = 1000
"""More RK4 steps per sample than this is taken as a scenario error (the run would crawl)."""
POSES = 5
"""Poses along the straight path where the closed loop is linearised."""
RELATIVE_STEP = 1e-6
"""Central-difference step, relative to max(1, |component|) [m, rad, m/s, rad/s]."""


@njit(cache=CACHE, error_model="numpy")
def loop_rhs(geo, dyn_c, dyn_p, fric, gains, tol, z, zd, zr, zrd, zrdd, tau, continuous, zdd):
    """z̈ (3,) of the closed loop at (z, ż): with ``continuous`` the controller of eq. 5-12 tracks
    (z_r, ż_r, z̈_r) and writes its command into ``tau`` (6,), else ``tau`` is held. No
    saturation. Returns a status code (non-zero: unreachable, singular or broken inertia)."""
    cs, cd, sd, J, Ji, A, B, qd, phid, r = kinematics_buffers()
    status = kinematics(z, zd, geo, tol, cs, cd, sd, J, Ji, A, B, qd, phid, r)
    if status != 0:
        return status
    if continuous:
        wc = np.empty(CONTROLLER_WORK)
        controller(
            z, zd, zr, zrd, zrdd, dyn_c, gains, cs, cd, sd, J, A, B, phid, r, tau, wc, False, tau,
            False,
        )  # fmt: skip
    w = np.empty(PLANT_WORK)
    det = plant_accel(zd, tau, dyn_p, fric, cs, cd, sd, A, B, qd, phid, zdd, w)
    return 0 if det > 0.0 else 4


@njit(cache=CACHE, error_model="numpy")
def _jacobian(geo, dyn_c, dyn_p, fric, gains, tol, z, zd, continuous, jac):
    """Fill jac (6, 6) as :func:`loop_jacobian` does; False where a pose is unreachable."""
    zero = np.zeros(3)
    zr = z.copy()
    tau = np.zeros(6)
    zdd = np.empty(3)
    # the torque held by a digital controller: its command at this state
    if loop_rhs(geo, dyn_c, dyn_p, fric, gains, tol, zr, zd, zr, zero, zero, tau, True, zdd) != 0:
        return False
    y0 = np.concatenate((zr, zd))
    jac[:] = 0.0
    for a in range(3):
        jac[a, 3 + a] = 1.0
    plus = np.empty(3)
    held = np.empty(6)
    for c in range(6):
        h = RELATIVE_STEP * max(1.0, abs(y0[c]))
        for sign in (1.0, -1.0):
            y = y0.copy()
            y[c] += sign * h
            held[:] = tau
            st = loop_rhs(
                geo, dyn_c, dyn_p, fric, gains, tol, y[:3], y[3:], zr, zero, zero, held,
                continuous, zdd,
            )  # fmt: skip
            if st != 0:
                return False
            if sign > 0.0:
                plus[:] = zdd
        for a in range(3):
            jac[3 + a, c] = (plus[a] - zdd[a]) / (2.0 * h)
    return True


def loop_jacobian(
    args: tuple, z: np.ndarray, zd: np.ndarray, continuous: bool
) -> np.ndarray | None:
    """(6, 6) Jacobian of d/dt (z, ż) at (z, ż) with z_ref resting at z, or None where the pose is
    unreachable. ``args`` = (geo, dyn_c, dyn_p, fric, gains, singular tolerance)."""
    jac = np.empty((6, 6))
    z = np.array(z, dtype=float)
    zd = np.array(zd, dtype=float)
    return jac if _jacobian(*args, z, zd, bool(continuous), jac) else None


def fastest_mode(args: tuple, start: ArrayLike, goal: ArrayLike, continuous: bool) -> float:
    """Largest |λ| [1/s] of the closed loop's linearisation at POSES poses along start -> goal
    (NaN when none is reachable)."""
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    worst = math.nan
    for u in np.linspace(0.0, 1.0, POSES):
        jac = loop_jacobian(args, start + u * (goal - start), np.zeros(3), continuous)
        if jac is None or not np.all(np.isfinite(jac)):
            continue
        lam = float(np.max(np.abs(np.linalg.eigvals(jac))))
        worst = lam if math.isnan(worst) else max(worst, lam)
    return worst


def substeps_for(rate: float, dt: float) -> int:
    """RK4 steps per sample period dt that keep |λ| h <= STEP_RHO for the mode ``rate`` [1/s]."""
    if not math.isfinite(rate):
        return 1
    return max(1, math.ceil(rate * dt / STEP_RHO - 1e-12))


RATES_KEPT = 8192
"""Loops whose fastest mode is kept (about 1 kB of key each): a training set and a validation
set of plants together, each plant estimated once."""

_RATES: dict[bytes, float] = {}
"""Fastest modes already estimated, keyed on the packed loop (a scenario is simulated often)."""


def _known_rate(args: tuple, start: ArrayLike, goal: ArrayLike, continuous: bool) -> float:
    """:func:`fastest_mode`, remembered by the bytes of its inputs (at most RATES_KEPT loops)."""
    parts = [np.ascontiguousarray(a, dtype=float).tobytes() for a in args[:5]]
    ends = (*np.asarray(start, dtype=float), *np.asarray(goal, dtype=float))
    parts.append(np.array([args[5], *ends, float(continuous)], dtype=float).tobytes())
    key = b"|".join(parts)
    rate = _RATES.get(key)
    if rate is None:
        if len(_RATES) >= RATES_KEPT:
            _RATES.clear()
        rate = _RATES[key] = fastest_mode(args, start, goal, continuous)
    return rate


def integration_substeps(
    args: tuple, start: ArrayLike, goal: ArrayLike, dt: float, continuous: bool, source: str = ""
) -> tuple[float, int]:
    """(fastest mode [1/s], RK4 steps per sample period dt) of a closed loop; ``args`` as for
    :func:`loop_jacobian`.

    Raises ScenarioError (naming ``source`` and ``simulation.dt``) when more than MAX_SUBSTEPS
    steps per sample would be needed.
    """
    from dualarm.errors import ScenarioError

    rate = _known_rate(args, start, goal, continuous)
    n = substeps_for(rate, dt)
    if n > MAX_SUBSTEPS:
        raise ScenarioError(
            source,
            "simulation.dt",
            f"the closed loop is too stiff to simulate: its fastest mode is {rate:.3g} 1/s, so "
            f"RK4 needs steps of at most {STEP_RHO / rate:.3g} s, {n} per sample of {dt:g} s "
            f"(more than {MAX_SUBSTEPS}); lower the gains K_s or give the joints rotor inertia",
        )
    return rate, n
