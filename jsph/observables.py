"""What a flume measures: free-surface gauges, wall run-up, wall pressure probes, wall load.

Every observable is a smooth or piecewise-smooth function of the fluid particles, computed
directly against all N particles (there are few observation points, so no neighbour list
is needed) and recorded at every time step inside the compiled chunk.

- Gauge at x_g: the water column's height from a 1D kernel sum over the particles,
  d(x_g) = Σ_j V_j w₁(x_g - x_j), with w₁ the truncated 1D Gaussian of width ε (integral
  1); η = d + y_bed(x_g) - h. Every particle counts with its volume spread over its
  column, so for a layer of thickness d the sum is d to the accuracy of the lattice sum
  (no y-resolution quantisation) and η is differentiable in the particle positions.
  Particles are mirrored across the vertical walls (piston, end wall) so a gauge near a
  wall is not cut off.
- Run-up at a vertical wall: the highest particle within one spacing of the wall, plus
  half a spacing (the top of its cell), minus the still-water level h.
- Pressure probe at a point of a straight wall: a linear moving-least-squares fit of the fluid
  pressure around the point (:mod:`jsph.mls`; exact for a linear field, so the wall and
  the bed cutting the kernel do not bias it), faded to zero as the point dries (the kernel
  sum S = Σ V_j W falls from about 1/2 on a wetted wall to 0; the probe is dry below
  S = 0.1 and fully wet above 0.25). A probe with a size (a sensor's diameter) reads the
  mean of that fit over its face, a partly dry face counting its dry part as 0, as a
  pressure cell does; the runner keeps the raw per-step reading and its moving average
  over a window in s.
- Wall load: the probe estimate on a line of points every δx up the wall, giving the
  maximum pressure, the horizontal force per metre of span, F = Σ_k p_k δx (N/m), and its
  overturning moment about the wall's foot, M = Σ_k p_k (y_k - y_foot) δx (N m/m); the
  force acts at M / F above the foot.

Times in s, lengths in m, pressures in Pa.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Optional

import jax
import jax.numpy as jnp
import numpy as np

from jsph import mls
from jsph.kernels import Kernel

Array = jnp.ndarray

_CUT = 3.0
_NORM_1D = 1.0 / (math.sqrt(math.pi) * math.erf(_CUT) - 42.0 * math.exp(-(_CUT**2)))  # ∫ of the bracket, -3..3
DRY_S, WET_S = 0.1, 0.25


class Gauge(NamedTuple):
    """A free-surface gauge at ``x`` (m) over a bed at height ``bed`` (m)."""

    name: str
    x: float
    bed: float = 0.0


class Probe(NamedTuple):
    """A pressure probe centred at the point (``x``, ``y``) (m) of a straight wall at rest, a
    sensor ``size`` (m) across (0: a point) whose face lies along the unit vector ``tangent``
    (the wall's direction; (0, 1) on a vertical wall)."""

    name: str
    x: float
    y: float
    size: float = 0.0
    tangent: tuple[float, float] = (0.0, 1.0)

    def offsets(self, dx: float) -> np.ndarray:
        """Heights (m) of the sensor's sampling points relative to its centre: the midpoints
        of ``n`` equal parts of the sensor, n = ⌈size / (δx/4)⌉ (one point for a point probe;
        the fitted field is smooth on the kernel's scale, so δx/4 resolves it)."""
        n = max(1, math.ceil(self.size / (0.25 * dx) - 1e-9))
        return (np.arange(n) + 0.5) * self.size / n - 0.5 * self.size


@dataclass(frozen=True)
class Observers:
    """The observables of a scene (static).

    Attributes:
      h: still-water level (m).
      dx: particle spacing (m).
      gauges: free-surface gauges.
      mirror_walls: indices of the vertical walls across which gauges mirror particles.
      runup_wall: index of the vertical wall whose run-up is recorded, or None.
      runup_bed: bed height at that wall (m); run-up is bed - h when no fluid touches it.
      probes: pressure probes.
      probe_wall: index of the wall the probes and the wall load refer to (moves with it).
      probe_origin: that wall's first vertex at rest (m): the probes move with its offset.
      wall_line: (y_bottom, y_top) of the wall-load line (m), or None.
      probe_average: trailing moving average of the probes over this many steps (1: none;
        a window in s is turned into steps by the scene builder).
      wall_names: the scene's wall names, by index (for the records' attributes).
      reach: the kernel's support (m), within which of a wall the probes look for particles.
      reaction_walls: indices of the walls whose reaction — the force and moment the fluid
        exerts on them through their ghosts and contact force, the step's mean — is recorded
        (:func:`jsph.solver.rhs_and_reaction`; computed in the step, not here).
    """

    h: float
    dx: float
    gauges: tuple[Gauge, ...] = ()
    mirror_walls: tuple[int, ...] = ()
    runup_wall: Optional[int] = None
    runup_bed: float = 0.0
    probes: tuple[Probe, ...] = ()
    probe_wall: Optional[int] = None
    probe_origin: tuple[float, float] = (0.0, 0.0)
    wall_line: Optional[tuple[float, float]] = None
    probe_average: int = 1
    wall_names: tuple[str, ...] = ()
    reach: float = 0.0
    reaction_walls: tuple[int, ...] = ()

    def near_wall_capacity(self, n_fluid: int) -> int:
        """How many particles the probes' and the wall load's sums take (see
        :func:`wall_readings`): those within ``reach`` (m, the kernel's support at the
        scene's ε; 0: every particle) of the wall segment their points span, bounded by
        1.5 particles per δx² of that neighbourhood (the density band allows 1.25), and
        0 (every particle) where that is more than half the fluid."""
        if self.reach <= 0.0 or self.probe_wall is None:
            return 0
        _, pts = self.wall_samples()
        if not len(pts):
            return 0
        w, h = np.ptp(pts, axis=0)
        area = 2.0 * self.reach * (w + h) + w * h + math.pi * self.reach**2  # the points' box, widened by the reach
        capacity = math.ceil(1.5 * area / self.dx**2) + 16
        return 0 if capacity > n_fluid // 2 else capacity

    def wall_samples(self) -> tuple[list[int], np.ndarray]:
        """The points the wall is read at, [M, 2] (m, at rest, static): each probe's sampling
        points along its face (their probe's index in ``owners``), then the wall-load line's
        (no owner)."""
        rows = [
            (k, (pr.x + d * pr.tangent[0], pr.y + d * pr.tangent[1]))
            for k, pr in enumerate(self.probes)
            for d in pr.offsets(self.dx)
        ]
        line = self.wall_line_y() if self.wall_line is not None else np.zeros(0)
        line_pts = np.stack([np.full(len(line), self.probe_origin[0]), line], axis=1)
        return [k for k, _ in rows], np.concatenate([np.array([p for _, p in rows]).reshape(-1, 2), line_pts])

    def wall_name(self, index: Optional[int]) -> str:
        """The name of wall ``index`` ("" when unknown)."""
        return self.wall_names[index] if index is not None and index < len(self.wall_names) else ""

    @property
    def wall_line_points(self) -> int:
        if self.wall_line is None:
            return 0
        return max(1, int(round((self.wall_line[1] - self.wall_line[0]) / self.dx)))

    def wall_line_y(self) -> np.ndarray:
        """Heights (m) of the wall-load sampling points, one per δx cell (float64, static)."""
        y0, y1 = self.wall_line
        n = self.wall_line_points
        return y0 + (np.arange(n) + 0.5) * (y1 - y0) / n


def column_kernel(r: Array, eps: Array) -> Array:
    """1D truncated Gaussian w₁ = [exp(-q²) - e⁻⁹ (10 - q²)] / (ε (√π erf 3 - 42 e⁻⁹)) (1/m), q = r/ε < 3:
    zero with its slope at the cut, so a particle entering the gauge's column adds smoothly."""
    q2 = (r / eps) ** 2
    cut = math.exp(-(_CUT**2))
    return jnp.where(q2 < _CUT**2, _NORM_1D / eps * (jnp.exp(-q2) - cut * (1.0 + _CUT**2 - q2)), 0.0)


def column_height(x_gauge: Array, x: Array, vol: Array, eps: Array, mirrors: Array) -> Array:
    """Σ_j V_j w₁(x_g - x_j) (m) for gauges ``x_gauge`` [M], with images across ``mirrors`` [K] (m)."""
    xs = x[:, 0]
    d = jnp.sum(vol[None, :] * column_kernel(x_gauge[:, None] - xs[None, :], eps), axis=1)
    for k in range(mirrors.shape[0]):
        image = 2.0 * mirrors[k] - xs
        d = d + jnp.sum(vol[None, :] * column_kernel(x_gauge[:, None] - image[None, :], eps), axis=1)
    return d


def column_flux(x_gauge: Array, x: Array, u: Array, vol: Array, eps: Array, mirrors: Array) -> Array:
    """Horizontal volume flux (m²/s per metre of span) through the columns at ``x_gauge`` [M]:
    q = Σ_j V_j u_j w₁(x_g - x_j), the column sum of :func:`column_height` weighted by the
    horizontal velocities ``u`` [N] (m/s), so q / d is the depth-averaged velocity. Images
    across ``mirrors`` [K] (m, walls at rest) carry -u."""
    xs = x[:, 0]
    q = jnp.sum((vol * u)[None, :] * column_kernel(x_gauge[:, None] - xs[None, :], eps), axis=1)
    for k in range(mirrors.shape[0]):
        image = 2.0 * mirrors[k] - xs
        q = q - jnp.sum((vol * u)[None, :] * column_kernel(x_gauge[:, None] - image[None, :], eps), axis=1)
    return q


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


def runup(x: Array, wall_x: Array, dx: float, bed: float, h: float) -> Array:
    """Run-up (m) above ``h`` at the vertical wall at ``wall_x`` (m)."""
    touching = jnp.abs(x[:, 0] - wall_x) < dx
    top = jnp.max(jnp.where(touching, x[:, 1], -jnp.inf))
    return jnp.where(jnp.isfinite(top), jnp.maximum(top + 0.5 * dx, bed), bed) - h


def observe(
    obs: Observers,
    kernel: Kernel,
    wall_points: Array,
    x: Array,
    vol: Array,
    p: Array,
    eps: Array,
    u: Optional[Array] = None,
) -> dict:
    """All observables of one fluid state.

    Args:
      obs: what to record.
      kernel: the scene's 2D kernel (for the probes).
      wall_points: [W, 2] a point of each wall at this time (m) (from the wall state).
      x, vol, p: particle positions [N, 2] (m), volumes [N] (m²), pressures [N] (Pa).
      eps: smoothing length (m).
      u: particle velocities [N, 2] (m/s), for the gauges' flux (None: no flux).

    Returns a dict: ``eta`` [gauges] (m), ``q`` [gauges] (m²/s, with ``u``), ``runup`` [] (m),
    ``probes`` [probes] (Pa), ``force`` [] (N/m), ``moment`` [] (N m/m, about the wall's
    foot), ``p_max`` [] (Pa) — each present only when the scene has it.
    """
    out = {}
    if obs.gauges:
        xg = jnp.asarray([g.x for g in obs.gauges], x.dtype)
        bed = jnp.asarray([g.bed for g in obs.gauges], x.dtype)
        mirrors = jnp.stack([wall_points[w, 0] for w in obs.mirror_walls]) if obs.mirror_walls else jnp.zeros(0)
        out["eta"] = column_height(xg, x, vol, eps, mirrors) + bed - obs.h
        if u is not None:
            out["q"] = column_flux(xg, x, u[:, 0], vol, eps, mirrors)
    if obs.runup_wall is not None:
        out["runup"] = runup(x, wall_points[obs.runup_wall, 0], obs.dx, obs.runup_bed, obs.h)
    if obs.probe_wall is None or not (obs.probes or obs.wall_line is not None):
        return out
    owners, rest = obs.wall_samples()
    offset = wall_points[obs.probe_wall] - jnp.asarray(obs.probe_origin, x.dtype)  # the wall's motion
    pts = jnp.asarray(rest, x.dtype) + offset[None, :]
    pw = wall_readings(pts, x, p, vol, kernel, eps, obs.near_wall_capacity(x.shape[0]))
    ys = pts[:, 1]
    n = len(owners)
    if obs.probes:
        if n == len(obs.probes):  # point probes
            out["probes"] = pw[:n]
        else:
            owner = np.asarray(owners)
            weight = np.asarray([1.0 / np.sum(owner == k) for k in owner])
            out["probes"] = jnp.zeros(len(obs.probes), pw.dtype).at[owner].add(pw[:n] * jnp.asarray(weight, pw.dtype))
    if obs.wall_line is not None:
        pw, y = pw[n:], ys[n:]
        step = (obs.wall_line[1] - obs.wall_line[0]) / obs.wall_line_points
        out["force"] = jnp.sum(pw) * step
        out["moment"] = jnp.sum(pw * (y - obs.wall_line[0])) * step
        out["p_max"] = jnp.max(pw)
    return out
