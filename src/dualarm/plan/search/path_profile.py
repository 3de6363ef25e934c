"""The open loop of a rest-to-rest polynomial along its fixed path, in closed form: the torque
is τ(u) = G̃(u) + D(u) / T² and the joint velocity V(u) / T, with u = (t - t0) / T; from it the
exact open-loop optimum (docs/architecture.md, "The exact optimum").
Units: s, rad, rad/s, N m.
"""

from __future__ import annotations

import contextlib

import numpy as np

from dualarm.errors import DualArmError, InfeasibleError
from dualarm.plan.path.path_checks import check_path_limits
from dualarm.scenario import as_array
from dualarm.sim import ClosedLoop, Margins, margins_of
from dualarm.trajectory.polynomial import polynomial_trajectory

PROFILE_POINTS = 5001
"""Grid of the closed-form open loop; the grid only has to find the peaks: the exact optimum
polishes each by bounded scalar maximisation, and the margins add true evaluations at those
peaks and at the parabolic vertices of the grid minima (never an extrapolated value)."""


class PathProfile:
    """The open loop of a rest-to-rest polynomial along its fixed path, in closed form.

    On a grid of u ∈ [0, 1]: joint angles q(u), static torque G̃(u) (gravity through the
    minimum-norm distribution), dynamic part D(u) (torque at T = 1 minus G̃), and joint
    velocity V(u) at T = 1.
    """

    def __init__(self, closed_loop: ClosedLoop, kind: str, n: int = PROFILE_POINTS) -> None:
        self.scenario = closed_loop.scenario
        self.kind = kind
        self.closed_loop = closed_loop
        self.limits = closed_loop.model.limits
        task = self.scenario.task
        self.z0 = as_array(task.start)
        self.delta = as_array(task.goal) - self.z0
        self.unit = polynomial_trajectory(kind, np.zeros(3), np.ones(3), 1.0)
        self.u = np.linspace(0.0, 1.0, n)
        self.q, self.G, self.D, self.V = self._at(self.u)
        self._required: list[tuple[float, str, int, float]] | None = None

    def _at(self, u: np.ndarray) -> tuple[np.ndarray, ...]:
        s, sd, sdd = (a[:, 0] for a in self.unit.evaluate(u))
        z = self.z0 + self.delta * s[:, None]
        zd = self.delta * sd[:, None]
        zdd = self.delta * sdd[:, None]
        zero = np.zeros_like(z)
        q, _, G = self.closed_loop.inverse_dynamics(z, zero, zero)
        _, V, tau1 = self.closed_loop.inverse_dynamics(z, zd, zdd)
        return q, G, tau1 - G, V

    def margins(self, T: float) -> Margins:
        """Open-loop margins at duration T over true evaluations only: the grid, the polished
        peaks of :meth:`required_duration` and, per kind and joint, the vertex of the parabola
        through the grid minimum and its neighbours (evaluated there, not extrapolated). So
        ``feasible`` holds exactly when T is at least the required duration of every one of
        these points, and the margins never contradict it."""
        grid = margins_of(self.u * T, self.q, self.V / T, self.G + self.D / T**2, self.limits)
        n = len(self.u)
        k = np.rint(grid.time[1:] / T * (n - 1)).astype(int)  # (2, 6) grid minima
        extra = [self._vertex(T, kind, int(k[kind - 1, j]), j) for kind in (1, 2) for j in range(6)]
        with contextlib.suppress(InfeasibleError):  # none feasible: the grid shows where
            extra += [u for *_, u in self._peaks()]
        u_x = np.unique(np.clip(extra, 0.0, 1.0))
        q_x, G_x, D_x, V_x = self._at(u_x)
        near = np.clip(np.rint(u_x * (n - 1)).astype(int), 0, n - 1)
        q_x = q_x + 2 * np.pi * np.round((self.q[near] - q_x) / (2 * np.pi))  # the grid's branch
        return _merged(grid, margins_of(u_x * T, q_x, V_x / T, G_x + D_x / T**2, self.limits))

    def _vertex(self, T: float, kind: int, k: int, j: int) -> float:
        """u of the vertex of the parabola through the margin of (kind 1 velocity / 2 torque,
        joint j) at grid points k-1, k, k+1 (the grid point itself at the ends, or where the
        three are not convex)."""
        if k <= 0 or k >= len(self.u) - 1:
            return float(self.u[k])
        rows = slice(k - 1, k + 2)
        if kind == 1:
            v = 1.0 - np.abs(self.V[rows, j] / T) / self.limits.qd_max[j]
        else:
            v = 1.0 - np.abs(self.G[rows, j] + self.D[rows, j] / T**2) / self.limits.tau_max[j]
        den = v[0] - 2 * v[1] + v[2]
        if not den > 0:
            return float(self.u[k])
        return float(self.u[k] + 0.5 * (self.u[k + 1] - self.u[k]) * (v[0] - v[2]) / den)

    def smallest_feasible(self, T: float) -> tuple[float, Margins]:
        """The smallest duration from T up (by relative steps from 1e-16, doubling) whose own
        :meth:`margins` are feasible, with those margins: T* computed by
        :meth:`required_duration` can sit a rounding error below the limit it binds."""
        for k in range(40):
            m = self.margins(T)
            if m.feasible:
                return T, m
            if m.margin.min() < -1e-9:  # more than rounding: the evaluations disagree
                raise DualArmError(
                    f"internal inconsistency: margins {m.margin.min():.3g} at the required "
                    f"duration {T:.12g} s"
                )
            T = T * (1.0 + 2.0 ** (k - 52))
        raise DualArmError(f"internal inconsistency: no feasible margins near {T:.12g} s")

    def required_duration(self) -> tuple[float, str, int, float]:
        """The smallest feasible T: (T*, kind, joint index 0-5, u at the binding point).

        Raises InfeasibleError when no duration is feasible (the path leaves the joint limits,
        or the static torque alone exceeds a limit).
        """
        return max(self._peaks(), key=lambda p: p[0])

    def _peaks(self) -> list[tuple[float, str, int, float]]:
        """(T, kind, joint, u) for every limit kind and joint: where along the path it requires
        the longest duration, polished (computed once)."""
        if self._required is None:
            self._required = self._polished_peaks()
        return self._required

    def _polished_peaks(self) -> list[tuple[float, str, int, float]]:
        s = self.unit.evaluate(self.u)[0][:, :1]
        check_path_limits(self.closed_loop.model, self.z0 + self.delta * s, self.q)
        req_tau = _required_torque_T(self.G, self.D, self.limits.tau_max)
        if not np.all(np.isfinite(req_tau)):
            k, j = map(int, np.unravel_index(int(np.argmax(~np.isfinite(req_tau))), req_tau.shape))
            raise InfeasibleError(
                f"no duration is feasible: the static torque of arm {j // 3 + 1} joint "
                f"{j % 3 + 1} at u = {self.u[k]:.4f} is {self.G[k, j]:.4g} N m, beyond the "
                f"limit {self.limits.tau_max[j]:g} N m"
            )
        req_vel = np.abs(self.V) / self.limits.qd_max
        peaks = []
        for name, req in (("torque", req_tau), ("joint_velocity", req_vel)):
            for j in range(6):
                k = int(np.argmax(req[:, j]))
                T, u = self._polish(name, j, k)
                peaks.append((T, name, j, u))
        return peaks

    def _polish(self, name: str, j: int, k: int) -> tuple[float, float]:
        """Maximise the required duration of (kind, joint) near grid point k, exactly."""
        from scipy.optimize import minimize_scalar

        lo = self.u[max(k - 1, 0)]
        hi = self.u[min(k + 1, len(self.u) - 1)]

        def required(u: float) -> float:
            _, G, D, V = self._at(np.array([u]))
            if name == "torque":
                return float(_required_torque_T(G, D, self.limits.tau_max)[0, j])
            return float(abs(V[0, j]) / self.limits.qd_max[j])

        grid_value = required(self.u[k])
        res = minimize_scalar(
            lambda u: -required(u), bounds=(lo, hi), method="bounded", options={"xatol": 1e-13}
        )
        if -res.fun > grid_value:
            return float(-res.fun), float(res.x)
        return grid_value, float(self.u[k])


def _required_torque_T(G: np.ndarray, D: np.ndarray, tmax: np.ndarray) -> np.ndarray:
    """Smallest T with |G + D/T²| <= τ_max at each point (0 when no dynamic torque, inf when
    the static torque alone exceeds the limit)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        room = np.where(D > 0, tmax - G, tmax + G)
        T = np.sqrt(np.abs(D) / room)
    T = np.where(np.abs(D) == 0, 0.0, T)
    return np.where(np.abs(G) > tmax, np.inf, np.where(room <= 0, np.inf, T))


def _merged(a: Margins, b: Margins) -> Margins:
    """The smaller margin of each kind and joint from two evaluations, with its time and value."""
    take = b.margin < a.margin
    margin, t, value = (
        np.where(take, getattr(b, f), getattr(a, f)) for f in ("margin", "time", "value")
    )
    return Margins(margin, t, value, a.limits, a.status, a.reason)
