"""Reading the fluid's pressure at points of a straight wall: a linear moving-least-squares fit
of the fluid pressure around each point (:mod:`jsph.mls`; exact for a linear field, so the
wall and the bed cutting the kernel do not bias it), faded to zero as the point dries (the
kernel sum S = Σ V_j W falls from about 1/2 on a wetted wall to 0; the point is dry below
S = 0.1 and fully wet above 0.25). The probes and the wall load read their wall once,
together (:func:`read`). Lengths in m, pressures in Pa.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from jsph import mls
from jsph.kernels import Kernel

Array = jnp.ndarray

DRY_S, WET_S = 0.1, 0.25


def wall_pressure(points: Array, x: Array, p: Array, vol: Array, kernel: Kernel, eps: Array) -> Array:
    """Fluid pressure (Pa) at ``points`` [M, 2] by linear MLS (see :mod:`jsph.mls`), zero where dry."""
    d = x[None, :, :] - points[:, None, :]
    r = jnp.sqrt(jnp.sum(d**2, axis=-1) + 1e-30)
    w = kernel.w(r, eps) * vol[None, :]
    s = jnp.sum(w, axis=1)
    terms = mls.moment_terms(w, d[..., 0] / eps, d[..., 1] / eps, (jnp.broadcast_to(p[None, :], w.shape),))
    sums = tuple(jnp.sum(t, axis=1) for t in terms)
    value, _ = mls.solve(sums, s > 0)
    ramp = jnp.clip((s - DRY_S) / (WET_S - DRY_S), 0.0, 1.0)
    return ramp * ramp * (3.0 - 2.0 * ramp) * value[:, 0]


def wall_readings(pts: Array, x: Array, p: Array, vol: Array, kernel: Kernel, eps: Array, capacity: int) -> Array:
    """:func:`wall_pressure` (Pa) at the points ``pts`` [M, 2] (m) of a wall, summed over the
    particles within the kernel's reach of the box those points span.

    The particles in reach (distance to the box below ``kernel.support · eps``; on a
    vertical wall the box is the segment the points span) are gathered into a table of
    ``capacity`` rows, the rest padded with zero volume far away; a particle out of reach
    has W = 0 at every point, so the reading is the sum over all particles, in another
    order. When more than ``capacity`` particles are in reach (or ``capacity`` is 0) every
    particle is summed. A wall load's line of points over a whole flume's particles so costs
    what its neighbourhood holds.
    """
    n = x.shape[0]
    if capacity <= 0 or capacity >= n:
        return wall_pressure(pts, x, p, vol, kernel, eps)
    lo, hi = jnp.min(pts, axis=0), jnp.max(pts, axis=0)
    off = jnp.maximum(jnp.maximum(lo[None, :] - x, x - hi[None, :]), 0.0)
    near = jnp.sum(off**2, axis=1) < (kernel.support * eps) ** 2
    slot = jnp.where(near, jnp.cumsum(near) - 1, capacity)
    take = jnp.full((capacity,), n, jnp.int32).at[slot].set(jnp.arange(n, dtype=jnp.int32), mode="drop")
    far = jnp.asarray([[1.0, 1.0]], x.dtype) * (jnp.max(jnp.abs(pts)) + jnp.sum(hi - lo) + 1e3 * kernel.support * eps)

    def nearby(_):
        xs = jnp.concatenate([x, far])[take]
        return wall_pressure(
            pts,
            xs,
            jnp.concatenate([p, jnp.zeros(1, p.dtype)])[take],
            jnp.concatenate([vol, jnp.zeros(1, vol.dtype)])[take],
            kernel,
            eps,
        )

    def every(_):
        return wall_pressure(pts, x, p, vol, kernel, eps)

    return jax.lax.cond(jnp.sum(near) <= capacity, nearby, every, None)


def read(obs, kernel: Kernel, wall_points: Array, x: Array, p: Array, vol: Array, eps: Array) -> tuple[Array, Array]:
    """The pressure (Pa) [M] at the points [M, 2] (m) of :meth:`Observers.wall_samples` of the
    observers ``obs``, moved with their wall (whose first vertex is ``wall_points[probe_wall]``
    now and ``probe_origin`` at rest), and those points."""
    _, rest = obs.wall_samples()
    offset = wall_points[obs.probe_wall] - jnp.asarray(obs.probe_origin, x.dtype)  # the wall's motion
    pts = jnp.asarray(np.asarray(rest), x.dtype) + offset[None, :]
    return wall_readings(pts, x, p, vol, kernel, eps, obs.near_wall_capacity(x.shape[0])), pts
