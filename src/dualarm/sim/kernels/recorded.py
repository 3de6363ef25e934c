"""What a recorded rollout carries besides the integrated state, compiled: its sample times, the
reference sampled there and each arm's wrench in its contact frame, for a whole batch in one
call, so that building the public :class:`~dualarm.sim.rollout_data.Rollout` allocates only.

The arithmetic is that of the numpy model, operation for operation, so the results are its bit
for bit: :func:`~dualarm.sim.sampling.sample_times`, :meth:`~dualarm.trajectory.Trajectory.
evaluate` (the kernel's :func:`~dualarm.sim.kernels.zref.ref_eval` with ``side`` 0 is the same
Horner scheme on the same piece) and :meth:`~dualarm.model.grasp.Grasp.contact_frame`
(glibc's sincos gives ``math.sin``/``math.cos``, as numpy's). Units: m, rad, s, N, N m.
"""

from __future__ import annotations

from numba import njit

from dualarm.sim.kernels.cachedir import CACHE
from dualarm.sim.kernels.libm import sincos
from dualarm.sim.kernels.zref import ref_eval


@njit(cache=CACHE, error_model="numpy")
def recorded_extras(
    breaks, coefs, n_pieces, t0, t_end, dt, n_grid, samples, grasp_angles, rec_z, rec_F,
    t_out, zr, zrd, zrdd, contact,
):  # fmt: skip
    """Fill, for rollout b and sample k < samples[b]: t_out[b, k] = t0[b] + k dt (the last of
    the n_grid[b] grid samples clipped to t_end[b]); zr, zrd, zrdd[b, k] (3,) the reference
    there (breaks (B, P+1), coefs (B, P, 3, K), n_pieces (B,) as packed for the kernels); and
    contact[b, k] (2, 3) = (normal f, tangential λ, moment m) of the recorded wrench
    rec_F[b, k] (6,) at the recorded pose rec_z[b, k] (3,), grasp_angles (2,) [rad]."""
    for b in range(samples.shape[0]):
        p = n_pieces[b]
        br = breaks[b, : p + 1]
        cf = coefs[b, :p]
        last = n_grid[b] - 1
        for k in range(samples[b]):
            t = t0[b] + dt * k
            if k == last:
                t = min(t, t_end[b])
            t_out[b, k] = t
            ref_eval(br, cf, t, zr[b, k], zrd[b, k], zrdd[b, k])
            th = rec_z[b, k, 2]
            for i in range(2):
                s, c = sincos(th + grasp_angles[i])
                fx = rec_F[b, k, 3 * i]
                fy = rec_F[b, k, 3 * i + 1]
                contact[b, k, i, 0] = fx * c + fy * s
                contact[b, k, i, 1] = fx * -s + fy * c
                contact[b, k, i, 2] = rec_F[b, k, 3 * i + 2]
