"""The plain numpy/scipy twin of the compiled closed loop (:mod:`dualarm.sim.kernels`).

The same closed loop as :func:`dualarm.sim.simulate.simulate`, written for legibility and
composed only of the model API: the plant is ``DualArmSystem.plant(scenario)`` (the scenario's
object and link mass scales), the controller is :class:`~dualarm.control.hybrid.HybridController`
on its own ``DualArmSystem(scenario)``, and the state (z, ż) is integrated by
``scipy.integrate.solve_ivp(method="DOP853")`` at tight tolerances instead of fixed-step RK4.

Per evaluation of the plant (eq. 2-3 reduced to z, see :mod:`dualarm.model.system`):

    q = IK(z) (unwrapped by continuity),  τ = controller(measurement, reference)   (eq. 5-12)
    τ_applied = clip(τ, ±τ_max) when the plant saturates, else τ
    z̈, F = plant.forward_dynamics(z, ż, τ_applied, friction=F_v)   (τ_applied - F_v q̇ drives it)

Control modes, as in the kernel:

- continuous (``plant.control_period == 0``): the controller is part of the right-hand side.
  Without noise one ``solve_ivp`` covers the whole span (split only at the reference's break
  points, where z̈_d may jump, each part reading the reference from its own side), samples taken
  by its dense output. With noise the measurement noise row k is held over [t_k, t_k+1], so the
  span is integrated step by step (split at the breaks likewise).
- digital (``control_period > 0``): the controller runs at every ``control_steps`` integration
  step (sample index k = 0, every, 2 every, ...) on the measurement at that sample; its torque
  is held (zero-order hold) while ``solve_ivp`` integrates to the next controller sample.

Noise: the controller sees q + n_q and q̇ + n_q̇ with n the rows of
:func:`~dualarm.sim.plant_batch.noise_sequence` (row k // every in digital mode, row k per integration
step in continuous mode), estimates the object state with :func:`estimate_object_state` and runs
eq. 5-12 there, its kinematics by inverse kinematics at the estimate. The estimated θ is
multi-turn like the joint angles it is summed from, in both implementations.

Samples are the kernel's: t0 + k dt, the last one at t_end (:func:`sample_times`). At every
sample the rollout records the command τ in effect, τ_applied, the contact wrench F of the plant's
forward dynamics under τ_applied, and V (eq. 13) of the controller output in effect.

Leaving the workspace: where the kernel stops with a status code (WORKSPACE, SINGULAR, ...), this
twin raises :class:`TwinWorkspaceError`, a :class:`~dualarm.errors.SimulationError` carrying the
time (``.time``) and chained from the model's :class:`~dualarm.errors.UnreachableError`; a failed
integration raises a plain SimulationError.
A returned rollout always has ``status_code == kernels.OK``. It never stops on a violation of
eq. 19 (that is the optimizer's shortcut, not physics).

Slow by design: about ten seconds of CPU per second of simulated time. Units: m, rad, s, kg, N, N m.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

from dualarm.control.distribution import plan_internal_wrench
from dualarm.control.estimate import estimate_object_state
from dualarm.control.hybrid import ControlOutput, HybridController
from dualarm.errors import SimulationError, UnreachableError
from dualarm.model.system import DualArmSystem
from dualarm.scenario import Scenario, as_array
from dualarm.sim import kernels
from dualarm.sim.packed_loop import control_steps, friction
from dualarm.sim.plant_batch import noise_sequence
from dualarm.sim.simulate import Rollout, sample_times
from dualarm.trajectory.trajectory import Trajectory

__all__ = [
    "TwinLoop",
    "TwinWorkspaceError",
    "estimate_object_state",
    "sample_times",
    "simulate_reference",
]


class TwinWorkspaceError(SimulationError):
    """The reference state left the workspace (no inverse-kinematics solution, or a singular one)
    at time ``time`` [s]; the model's :class:`~dualarm.errors.UnreachableError` is the cause."""

    def __init__(self, time: float, cause: UnreachableError) -> None:
        self.time = float(time)
        super().__init__(f"reference simulation left the workspace at t = {time:.6g} s: {cause}")


class TwinLoop:
    """The closed loop of one scenario in numpy: plant, controller, measurement.

    Attributes
    ----------
    plant : the simulated robot, ``DualArmSystem.plant(scenario)``
    model : the controller's model, ``DualArmSystem(scenario)``
    controller : eq. 5-12 on ``model``
    every : integration steps per controller sample (0 = continuous control)
    """

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        p = scenario.plant
        self.plant = DualArmSystem.plant(scenario)
        self.model = DualArmSystem(scenario)
        self.controller = HybridController(self.model, scenario.controller)
        self.fric = friction(p)
        self.dt = scenario.simulation.dt
        self.every = control_steps(p, self.dt)
        self.noisy = p.has_noise
        self.saturate = bool(p.torque_saturation)
        self.torque_max = self.model.torque_max
        self.q_start = self.model.start_configuration
        self.z_start = as_array(scenario.task.start) + as_array(p.initial_error)
        self.zd_start = as_array(scenario.task.start_velocity)
        self.rtol, self.atol = 1e-10, 1e-12
        self.fint: tuple[float, np.ndarray] | None = None

    # ---- the pieces of the loop -------------------------------------------------------------
    def angles(self, z: np.ndarray, near: np.ndarray) -> np.ndarray:
        """(6,) plant joint angles at z, each next to ``near`` (the dynamics only use their
        cosines and sines; the representation matters for the recorded q)."""
        return self.plant.joint_angles(z, reference=near)

    def command(
        self,
        traj: Trajectory,
        t: float,
        z: np.ndarray,
        zd: np.ndarray,
        q: np.ndarray,
        noise: np.ndarray | None,
    ) -> ControlOutput:
        """Controller output at time t for the true state (z, ż) with joint angles q.

        ``noise`` (12,) [n_q, n_q̇]: the controller then works on the estimate from the noisy
        measurement; None: it sees the true state.
        """
        z_d, zd_d, zdd_d = traj.evaluate(t)
        fo = self.internal_at(t)
        if noise is None:
            return self.controller(z, zd, z_d, zd_d, zdd_d, q=q, internal_wrench=fo)
        A, _ = self.plant.velocity_maps(z, zd, q)
        q_m = q + noise[:6]
        qd_m = A @ zd + noise[6:]
        z_h, zd_h = estimate_object_state(self.model, q_m, qd_m)
        q_h = self.model.joint_angles(z_h, reference=q_m)
        return self.controller(z_h, zd_h, z_d, zd_d, zdd_d, q=q_h, internal_wrench=fo)

    def plan_internal(self, traj: Trajectory, end: float) -> None:
        """With ``load_distribution = "optimal"``: the internal wrench table along ``traj`` at
        t0 + k dt (the numpy model's inverse dynamics and :func:`plan_internal_wrench`)."""
        self.fint = None
        if self.scenario.controller.load_distribution == "min_norm":
            return
        n = max(int(np.ceil((end - traj.t0) / self.dt - 1e-9)) + 1, 2)
        t = traj.t0 + self.dt * np.arange(n)
        z, zd, zdd = traj.evaluate(t)
        q = self.model.joint_angles(z)
        tau0 = self.model.inverse_dynamics(z, zd, zdd, q)
        table = plan_internal_wrench(self.model, z, zd, zdd, q, tau0, self.scenario.grasp)
        self.fint = (traj.t0, table)

    def internal_at(self, t: float) -> np.ndarray | None:
        """The planned internal wrench (object frame) at time t: the table interpolated
        linearly, held beyond its ends; None with the paper's distribution."""
        if self.fint is None:
            return None
        t0, table = self.fint
        x = np.clip((t - t0) / self.dt, 0.0, len(table) - 1)
        k = min(int(np.floor(x)), len(table) - 2)
        a = x - k
        return (1.0 - a) * table[k] + a * table[k + 1]

    def applied(self, tau: np.ndarray) -> np.ndarray:
        """(6,) torque the actuators deliver: the command, clipped at ±τ_max when saturating."""
        return np.clip(tau, -self.torque_max, self.torque_max) if self.saturate else tau

    def dynamics(
        self, z: np.ndarray, zd: np.ndarray, q: np.ndarray, tau_applied: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """z̈ (3,) and contact wrench F (6,) of the plant under τ_applied and viscous friction."""
        return self.plant.forward_dynamics(z, zd, tau_applied, q=q, friction=self.fric)

    # ---- right-hand sides -------------------------------------------------------------------
    def closed_loop_rhs(
        self,
        traj: Trajectory,
        noise: np.ndarray | None,
        window: tuple[float, float] | None = None,
    ) -> Callable[[float, np.ndarray], np.ndarray]:
        """d/dt (z, ż) with the controller in the loop (continuous control).

        ``window`` (ta, tb): the reference is read inside the open interval, one ulp in from its
        ends, so that an integration over [ta, tb] between two breaks sees the one polynomial
        piece of that interval (the right limit at ta, the left limit at tb).
        """
        near = self.q_start.copy()
        lo, hi = (-np.inf, np.inf) if window is None else window
        lo, hi = np.nextafter(lo, np.inf), np.nextafter(hi, -np.inf)

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            z, zd = y[:3], y[3:]
            q = self._guarded(t, self.angles, z, near)
            near[:] = q
            t_ref = min(max(t, lo), hi)
            out = self._guarded(t, self.command, traj, t_ref, z, zd, q, noise)
            zdd, _ = self.dynamics(z, zd, q, self.applied(out.tau))
            return np.concatenate([zd, zdd])

        return rhs

    def held_torque_rhs(self, tau_applied: np.ndarray) -> Callable[[float, np.ndarray], np.ndarray]:
        """d/dt (z, ż) with the actuator torque held (digital control, zero-order hold)."""
        near = self.q_start.copy()

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            z, zd = y[:3], y[3:]
            q = self._guarded(t, self.angles, z, near)
            near[:] = q
            zdd, _ = self.dynamics(z, zd, q, tau_applied)
            return np.concatenate([zd, zdd])

        return rhs

    @staticmethod
    def _guarded(t: float, fn, *args):
        """fn(*args), an UnreachableError turned into :class:`TwinWorkspaceError` at time t."""
        try:
            return fn(*args)
        except UnreachableError as exc:
            raise TwinWorkspaceError(t, exc) from exc

    # ---- integration ------------------------------------------------------------------------
    def _solve(self, rhs, ta: float, tb: float, y0: np.ndarray, t_eval: np.ndarray | None):
        """States (len(t_eval), 6) at t_eval (or None) and the state at tb (6,)."""
        sol = solve_ivp(
            rhs,
            (ta, tb),
            y0,
            method="DOP853",
            rtol=self.rtol,
            atol=self.atol,
            dense_output=t_eval is not None,
            first_step=min(tb - ta, self.dt),
        )
        if not sol.success:
            raise SimulationError(
                f"reference integration failed on [{ta:.6g}, {tb:.6g}] s: {sol.message}"
            )
        y_end = sol.y[:, -1].copy()
        return (None if t_eval is None else sol.sol(t_eval).T), y_end

    def run(
        self,
        traj: Trajectory,
        t_end: float | None = None,
        *,
        rtol: float = 1e-10,
        atol: float = 1e-12,
    ) -> Rollout:
        """Simulate ``traj`` from t0 to ``t_end`` (default its end); see the module docstring."""
        self.rtol, self.atol = rtol, atol
        t0 = traj.t0
        end = float(traj.breaks[-1]) if t_end is None else float(t_end)
        if not np.isfinite(end) or end <= t0:
            raise SimulationError(f"end time must be finite and after the start, got {end}")
        t = sample_times(t0, end, self.dt)
        n = len(t)
        self.plan_internal(traj, end)
        noise = noise_sequence(self.scenario.plant, n) if self.noisy else None
        Y = np.empty((n, 6))
        Y[0, :3], Y[0, 3:] = self.z_start, self.zd_start
        held: list[ControlOutput] = []  # digital mode: the output of controller sample k // every

        if self.every == 0 and noise is None:
            # one integration over the span, split at the reference's breaks (z̈_d may jump)
            cuts = [t0] + [b for b in traj.breaks if t0 < b < end] + [end]
            y = Y[0].copy()
            for ta, tb in itertools.pairwise(cuts):
                rhs = self.closed_loop_rhs(traj, None, (ta, tb))
                inside = np.flatnonzero((t >= ta) & (t <= tb))
                Y[inside], y = self._solve(rhs, ta, tb, y, t[inside])
        elif self.every == 0 and noise is not None:
            # continuous control, noise row k held over [t_k, t_k+1]
            for k in range(n - 1):
                y = Y[k]
                inner = [b for b in traj.breaks if t[k] < b < t[k + 1]]
                for ta, tb in itertools.pairwise([t[k], *inner, t[k + 1]]):
                    rhs = self.closed_loop_rhs(traj, noise[k], (ta, tb))
                    _, y = self._solve(rhs, ta, tb, y, None)
                Y[k + 1] = y
        else:
            # digital control: controller at samples 0, every, 2 every, ...; torque held between
            near = self.q_start
            for k in range(0, n, self.every):
                z, zd = Y[k, :3], Y[k, 3:]
                near = self._guarded(t[k], self.angles, z, near)
                row = None if noise is None else noise[k // self.every]
                out = self._guarded(t[k], self.command, traj, t[k], z, zd, near, row)
                held.append(out)
                stop = min(k + self.every, n - 1)
                if stop == k:
                    continue
                rhs = self.held_torque_rhs(self.applied(out.tau))
                t_eval = t[k + 1 : stop + 1] if stop > k + 1 else None
                inner, y_end = self._solve(rhs, t[k], t[stop], Y[k], t_eval)
                if inner is not None:
                    Y[k + 1 : stop + 1] = inner
                Y[stop] = y_end

        return self._record(traj, t, Y, noise, held)

    def _record(
        self,
        traj: Trajectory,
        t: np.ndarray,
        Y: np.ndarray,
        noise: np.ndarray | None,
        held: list[ControlOutput],
    ) -> Rollout:
        """Everything the kernel records, recomputed at each sample from the integrated state."""
        n = len(t)
        z, zd = Y[:, :3].copy(), Y[:, 3:].copy()
        q = np.empty((n, 6))
        qd = np.empty((n, 6))
        tau = np.empty((n, 6))
        tau_app = np.empty((n, 6))
        F = np.empty((n, 6))
        V = np.empty(n)
        near = self.q_start
        for k in range(n):
            q[k] = near = self._guarded(t[k], self.angles, z[k], near)
            A, _ = self.plant.velocity_maps(z[k], zd[k], q[k])
            qd[k] = A @ zd[k]
            if self.every == 0:
                row = None if noise is None else noise[k]
                out = self._guarded(t[k], self.command, traj, t[k], z[k], zd[k], q[k], row)
            else:
                out = held[k // self.every]
            tau[k] = out.tau
            V[k] = out.V
            tau_app[k] = self.applied(out.tau)
            _, F[k] = self.dynamics(z[k], zd[k], q[k], tau_app[k])
        z_ref, zd_ref, zdd_ref = traj.evaluate(t)
        m = self.model
        return Rollout(
            scenario=self.scenario.name,
            trajectory=traj,
            t=t,
            z=z,
            zd=zd,
            z_ref=z_ref,
            zd_ref=zd_ref,
            zdd_ref=zdd_ref,
            q=q,
            qd=qd,
            tau=tau,
            tau_applied=tau_app,
            wrench=F,
            contact=self.plant.contact_frame_wrenches(z, F),
            V=V,
            status_code=kernels.OK,
            limits={
                "joint_min": m.joint_min,
                "joint_max": m.joint_max,
                "velocity_max": m.velocity_max,
                "torque_max": m.torque_max,
            },
            grasp=grasp_options(self.scenario),
        )


def grasp_options(scenario: Scenario) -> tuple[float, ...] | None:
    """(f_min, f_max, μ, m_max, force scale) of the scenario's grasp limits, or None."""
    if scenario.grasp is None:
        return None
    return (*scenario.grasp.bounds(), max(scenario.object.mass * scenario.gravity, 1.0))


def simulate_reference(
    scenario: Scenario,
    trajectory: Trajectory,
    *,
    t_end: float | None = None,
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> Rollout:
    """The closed loop of ``scenario`` tracking ``trajectory``, integrated by scipy (DOP853).

    The twin of :func:`dualarm.sim.simulate.simulate` (same sample times, same recorded
    quantities) for tests; see the module docstring for the modelling.

    Parameters
    ----------
    t_end : end time [s]; default the trajectory's end
    rtol, atol : ``solve_ivp`` tolerances on the state (z [m, rad], ż [m/s, rad/s])

    Raises
    ------
    TwinWorkspaceError : (a SimulationError) the state, or the controller's estimate of it, left
        the workspace: inverse kinematics has no solution, or only a singular one
    SimulationError : the integration failed, or the end time is not after the start
    """
    return TwinLoop(scenario).run(trajectory, t_end, rtol=rtol, atol=atol)
