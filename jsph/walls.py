"""Slip walls by fixed ghost particles (Marrone et al. 2011).

The fluid domain is convex: the intersection of half-planes {x : (x - p_w)·n_w ≥ 0}, one
per wall, each with a point ``p_w`` and a unit normal ``n_w`` into the fluid (a flat
bottom, vertical end walls, an inclined beach, a piston). Behind the walls lies a band of
ghost particles on a lattice of spacing δx, as deep as the kernel's support. Each ghost g
at x_g has a mirror point x_m = 2 P(x_g) - x_g, P the projection onto the domain: across
the nearest wall, or through the corner where two walls meet. At every right-hand-side
evaluation the fluid's pressure and velocity are interpolated at the mirror points
(Shepard), and the ghost takes

  P_g = P_m + ρ0 g (y_m - y_g)          (hydrostatic correction, with gravity only)
  ρ_g = Tait⁻¹(P_g),   V_g = δx²
  u_g = u_m - 2 ((u_m - u_w)·n) n,      n = (x_m - x_g)/|x_m - x_g|

so the normal velocity is mirrored relative to the wall's own velocity u_w and the
tangential one is kept (free slip). Ghosts sit on a fixed lattice, so a fluid particle that
nears a wall always meets a full layer of them: unlike plain mirror images of the particles
themselves, the repulsion does not vanish as a particle reaches the wall.

A wall may move rigidly: ``motion(t, params) -> (offset [2] (m), velocity [2] (m/s))``;
its plane and the ghosts it owns move with it.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from typing import Any, NamedTuple, Optional

import jax
import jax.numpy as jnp
import numpy as np

from jsph import eos as tait
from jsph import mls
from jsph.kernels import Kernel
from jsph.pairs import Pairs, PairView, pair_sum

Array = jnp.ndarray
Motion = Callable[[Any, Any], tuple[Array, Array]]


class Wall(NamedTuple):
    """A straight wall: the line through ``point`` (m) with unit ``normal`` into the fluid.

    Attributes:
      name: a label ("bottom", "left", ...).
      point: a point of the wall at rest, (2,) (m).
      normal: unit normal pointing into the fluid, (2,).
      motion: None for a fixed wall, else ``motion(t, params) -> (offset, velocity)``.
    """

    name: str
    point: tuple[float, float]
    normal: tuple[float, float]
    motion: Optional[Motion] = None


class WallSet(NamedTuple):
    """The walls of a scene and their ghost lattice (static, host-side arrays).

    Attributes:
      walls: the walls.
      ghost_base: [G, 2] ghost positions with every wall at rest (m).
      ghost_owner: [G] index of the wall each ghost moves with.
      dx: the lattice's mean spacing √(s_x s_y) (m); a ghost's volume is dx².
    """

    walls: tuple[Wall, ...]
    ghost_base: np.ndarray
    ghost_owner: np.ndarray
    dx: float

    @property
    def n_ghosts(self) -> int:
        return int(self.ghost_base.shape[0])


def wall(name: str, point, normal, motion: Optional[Motion] = None) -> Wall:
    """Makes a :class:`Wall`, normalising ``normal``."""
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    return Wall(name, (float(point[0]), float(point[1])), (float(n[0]), float(n[1])), motion)


def signed_distances(walls: tuple[Wall, ...], x: np.ndarray) -> np.ndarray:
    """[n, W] signed distances (m) of points ``x`` [n, 2] to the walls at rest (>0 inside)."""
    p = np.array([w.point for w in walls])
    n = np.array([w.normal for w in walls])
    return x @ n.T - np.sum(p * n, axis=-1)[None, :]


def ghost_lattice(
    walls: tuple[Wall, ...],
    spacing,
    depth: float,
    lower: tuple[float, float],
    upper: tuple[float, float],
    origin: tuple[float, float] = (0.0, 0.0),
    owner: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Ghost points of the lattice origin + (k + 1/2) s inside the box [lower, upper].

    ``spacing`` is s (m), one number or (s_x, s_y). A wall at rest is mirrored exactly by
    the fluid lattice next to it when it lies on a line of the ghost lattice (origin + k s)
    and s is the fluid's spacing: give the fluid's (h_x, h_y), with the walls a whole number
    of cells apart. Keeps the points outside the domain of ``walls`` that lie within
    ``depth`` (m) of it. Returns (points [G, 2], owner index [G]).
    """
    sx, sy = (spacing, spacing) if np.isscalar(spacing) else spacing
    ks = [
        np.arange(np.floor((lo - o) / s) - 1, np.ceil((hi - o) / s) + 1)
        for lo, hi, o, s in zip(lower, upper, origin, (sx, sy))
    ]
    gx, gy = np.meshgrid(origin[0] + (ks[0] + 0.5) * sx, origin[1] + (ks[1] + 0.5) * sy, indexing="ij")
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    inbox = np.all((pts >= np.array(lower)) & (pts <= np.array(upper)), axis=1)
    pts = pts[inbox]
    outside = np.any(signed_distances(walls, pts) < 0.0, axis=1)
    pts = pts[outside]
    dist = np.linalg.norm(np.asarray(project_to_domain_np(walls, pts)) - pts, axis=1)
    pts = pts[dist <= depth]
    return pts, np.full(len(pts), owner, dtype=np.int32)


def make_wall_set(walls: tuple[Wall, ...], patches: list[tuple[np.ndarray, np.ndarray]], dx: float) -> WallSet:
    """Joins ghost ``patches`` (from :func:`ghost_lattice`) into a :class:`WallSet`."""
    base = np.concatenate([p for p, _ in patches]) if patches else np.zeros((0, 2))
    owner = np.concatenate([o for _, o in patches]) if patches else np.zeros((0,), np.int32)
    return WallSet(tuple(walls), base, owner.astype(np.int32), float(dx))


def project_to_domain(points: Array, normals: Array, x: Array) -> Array:
    """Projects ``x`` [n, 2] onto the convex domain ∩_w {(y - p_w)·n_w ≥ 0}.

    ``points`` [W, 2], ``normals`` [W, 2] (unit). Points inside are returned unchanged.
    The candidates are x itself, its projection on each wall line, and each vertex where
    two lines meet; the nearest feasible one wins.
    """
    # A candidate on a wall line may miss it by round-off (float32: ~1e-7 of the coordinates);
    # judging feasibility with a tolerance of that size keeps it from being rejected in
    # favour of a corner, which would mirror the point to the wrong place.
    tol = 16.0 * jnp.finfo(x.dtype).eps * (1.0 + jnp.max(jnp.abs(x), axis=-1))[:, None, None]
    cands = [x]
    sd = x @ normals.T - jnp.sum(points * normals, axis=-1)[None, :]
    for w in range(points.shape[0]):
        cands.append(x - sd[:, w : w + 1] * normals[w][None, :])
    n_w = points.shape[0]
    for a, b in itertools.combinations(range(n_w), 2):
        na, nb = normals[a], normals[b]
        det = na[0] * nb[1] - na[1] * nb[0]
        ca, cb = jnp.dot(points[a], na), jnp.dot(points[b], nb)
        det_safe = jnp.where(jnp.abs(det) > 1e-12, det, 1.0)
        vx = (ca * nb[1] - cb * na[1]) / det_safe
        vy = (na[0] * cb - nb[0] * ca) / det_safe
        v = jnp.broadcast_to(jnp.stack([vx, vy]), x.shape)
        far = jnp.where(jnp.abs(det) > 1e-12, 0.0, jnp.inf)
        cands.append(v + far)
    c = jnp.stack(cands, axis=1)  # [n, C, 2]
    slack = jnp.einsum("ncd,wd->ncw", c, normals) - jnp.sum(points * normals, axis=-1)[None, None, :]
    feasible = jnp.all(slack >= -tol, axis=-1) & jnp.all(jnp.isfinite(c), axis=-1)
    d2 = jnp.where(feasible, jnp.sum((c - x[:, None, :]) ** 2, axis=-1), jnp.inf)
    best = jnp.argmin(d2, axis=1)
    return jnp.take_along_axis(c, best[:, None, None], axis=1)[:, 0, :]


_project_jit = jax.jit(project_to_domain)


def project_to_domain_np(walls: tuple[Wall, ...], x: np.ndarray) -> np.ndarray:
    """Host-side :func:`project_to_domain` for walls at rest."""
    p = jnp.asarray(np.array([w.point for w in walls]))
    n = jnp.asarray(np.array([w.normal for w in walls]))
    return np.asarray(_project_jit(p, n, jnp.asarray(x, dtype=p.dtype)))


# Fluid presence at a mirror point below which its ghost is dry, above which it is wet.
DRY_PRESENCE, WET_PRESENCE = 0.05, 0.3


class WallState(NamedTuple):
    """The walls and ghosts at one time.

    Attributes:
      points: [W, 2] a point of each wall (m).
      normals: [W, 2] unit normals into the fluid.
      velocity: [W, 2] velocity of each wall (m/s).
      x_ghost: [G, 2] ghost positions (m).
      x_mirror: [G, 2] their mirror points in the fluid (m).
      normal: [G, 2] unit vector from each ghost to its mirror point.
      u_wall: [G, 2] velocity of the wall point each ghost is mirrored across (m/s): its
        owner's velocity, or at a corner the corner's own velocity (see
        :func:`mirror_velocity`).
    """

    points: Array
    normals: Array
    velocity: Array
    x_ghost: Array
    x_mirror: Array
    normal: Array
    u_wall: Array


def wall_motion(walls: tuple[Wall, ...], t: Array, params: Any, dtype) -> tuple[Array, Array]:
    """[W, 2] offsets (m) from rest and [W, 2] velocities (m/s) of the walls at time ``t`` (s)."""
    offsets, vels = [], []
    for w in walls:
        if w.motion is None:
            offsets.append(jnp.zeros(2, dtype))
            vels.append(jnp.zeros(2, dtype))
        else:
            off, vel = w.motion(t, params)
            offsets.append(jnp.asarray(off, dtype))
            vels.append(jnp.asarray(vel, dtype))
    return jnp.stack(offsets), jnp.stack(vels)


def wall_points(walls: tuple[Wall, ...], t: Array, params: Any, dtype) -> Array:
    """[W, 2] a point of each wall at time ``t`` (s) (m)."""
    offset, _ = wall_motion(walls, t, params, dtype)
    return _rest_points(walls, dtype) + offset


def _rest_points(walls: tuple[Wall, ...], dtype) -> Array:
    return jnp.asarray(np.array([w.point for w in walls]), dtype)


def wall_state(ws: WallSet, t: Array, params: Any, dtype) -> WallState:
    """Positions of walls, ghosts and mirror points at time ``t`` (s)."""
    offset, velocity = wall_motion(ws.walls, t, params, dtype)
    points = _rest_points(ws.walls, dtype) + offset
    normals = jnp.asarray(np.array([w.normal for w in ws.walls]), dtype)
    owner = jnp.asarray(ws.ghost_owner)
    x_g = jnp.asarray(ws.ghost_base, dtype) + offset[owner]
    proj = project_to_domain(points, normals, x_g)
    x_m = 2.0 * proj - x_g
    d = x_m - x_g
    dn = jnp.sqrt(jnp.sum(d**2, axis=-1, keepdims=True))
    normal = d / jnp.where(dn > 0, dn, 1.0)
    u_wall = mirror_velocity(points, normals, velocity, proj, velocity[owner], ws.dx)
    return WallState(points, normals, velocity, x_g, x_m, normal, u_wall)


def mirror_velocity(points: Array, normals: Array, velocity: Array, proj: Array, u_owner: Array, dx: float) -> Array:
    """[G, 2] velocity (m/s) of the wall points ``proj`` [G, 2] the ghosts are mirrored across.

    A point on one wall moves, normal to it, with that wall; a corner where two walls meet
    moves so that it stays on both: n_a·v = n_a·u_a and n_b·v = n_b·u_b. (A corner of a
    moving piston and the fixed bottom slides along the bottom with the piston; taking the
    bottom's velocity there would reflect the fluid's velocity against a wall at rest and
    squeeze the corner.) v solves Σ_touched (n nᵀ) v = Σ_touched n (n·u_w), regularised
    by 10⁻³ towards the owner's velocity, which only the tangential part of a single wall
    takes.
    """
    tol = 1e-3 * dx
    sd = proj @ normals.T - jnp.sum(points * normals, axis=-1)[None, :]  # [G, W]
    on = (jnp.abs(sd) <= tol).astype(proj.dtype)
    reg = 1e-3
    a = on @ (normals[:, 0] ** 2) + reg
    b = on @ (normals[:, 0] * normals[:, 1])
    c = on @ (normals[:, 1] ** 2) + reg
    un = jnp.sum(normals * velocity, axis=-1)  # [W]
    r = on @ (normals * un[:, None]) + reg * u_owner  # [G, 2]
    det = a * c - b * b
    return jnp.stack([c * r[:, 0] - b * r[:, 1], a * r[:, 1] - b * r[:, 0]], axis=-1) / det[:, None]


# The wall contact force (see :func:`contact_acceleration`): its reach, as a fraction of δx,
# and its strength at the wall, as a fraction of c0²/δx.
CONTACT_REACH = 0.25
CONTACT_STIFFNESS = 0.08


def contact_acceleration(ws_t: WallState, x: Array, dx: float, c0: Array) -> Array:
    """[N, 2] acceleration (m/s²) pushing a fluid particle away from a wall it nears closer
    than δx/4: a = A (1 - d/(δx/4))³ n, d its distance to the wall, A = 0.08 c0²/δx.

    The ghosts keep the fluid off the walls but fade out where the fluid's free surface
    meets a wall (their wetness goes to zero there), and a surface particle at a wall can
    creep into it. The hard reflection of :func:`reflect_into_domain` then puts it back,
    but that is a jump in the state at a step that depends on every input, so the run is
    no longer a differentiable map of (a, h): tangents and finite differences part at the
    first such event. This force stops the particle first, smoothly (it and its first
    two derivatives vanish at d = δx/4, half way from the wall to where the lattice puts
    the first row, so a fluid at rest, and a run-up against a wall whose ghosts hold, do
    not feel it; with a reach of δx/2 it thinned the soliton's run-up column by 2 %); it
    derives from a potential in the wall's frame, so at a fixed wall it does no net work
    over an approach and return. It stops a particle heading into the wall at up to 0.1 c0
    (its potential A δx/16 = 0.005 c0² against u²/2), the bound of weak compressibility; its stiffness
    3A/(δx/4) = 0.96 c0²/δx² gives ω δt = 1.3 CFL, inside RK4's stability interval (2.8 on
    the imaginary axis) for every CFL the run-time check allows (≤ 1.2).
    """
    reach = CONTACT_REACH * dx
    sd = x @ ws_t.normals.T - jnp.sum(ws_t.points * ws_t.normals, axis=-1)[None, :]  # [N, W]
    push = jnp.clip(1.0 - sd / reach, 0.0, 1.0) ** 3
    return CONTACT_STIFFNESS * c0**2 / dx * push @ ws_t.normals


def reflect_into_domain(ws_t: WallState, x: Array, u: Array) -> tuple[Array, Array, Array]:
    """Puts back a fluid particle that ended a step behind a wall: a last line of defence.

    The ghosts keep particles out in all but grazing cases, such as the free-surface corner
    of a dam-break front sliding on the bottom at zero pressure. A particle found behind a
    wall is mirrored across it, and its normal velocity relative to the wall is reversed
    if it points out of the fluid; walls are treated one after the other, so a corner
    sends a particle back across both. Returns (x, u, [n] True where a particle was put
    back); the count goes into the diagnostics.
    """
    hit = jnp.zeros(x.shape[0], bool)
    for w in range(ws_t.points.shape[0]):
        n = ws_t.normals[w][None, :]
        sd = jnp.sum((x - ws_t.points[w][None, :]) * n, axis=-1)
        behind = sd < 0.0
        x = jnp.where(behind[:, None], x - 2.0 * sd[:, None] * n, x)
        un = jnp.sum((u - ws_t.velocity[w][None, :]) * n, axis=-1)
        u = jnp.where((behind & (un < 0.0))[:, None], u - 2.0 * un[:, None] * n, u)
        hit = hit | behind
    return x, u, hit


def outside_domain(points: Array, normals: Array, x: Array) -> Array:
    """[n] True where a point ``x`` lies behind any wall."""
    sd = x @ normals.T - jnp.sum(points * normals, axis=-1)[None, :]
    return jnp.any(sd < 0.0, axis=-1)


def ghost_values(
    pairs_m: Pairs,
    x_fluid: Array,
    ws_t: WallState,
    u_fluid: Array,
    p_fluid: Array,
    vol_fluid: Array,
    dx: float,
    eos: tait.Tait,
    g: Optional[Array],
    kernel: Kernel,
    eps: Array,
) -> tuple[Array, Array, Array, Array]:
    """Ghost velocity [G, 2], density [G], pressure [G] and wetness [G] from the fluid.

    ``pairs_m`` pairs the mirror points (rows) with the fluid particles at ``x_fluid``
    [N, 2] (m) (senders; ghost senders masked out), rows in the mirror points' order or in
    the order ``pairs_m.rows``. Pressure and velocity are fitted
    linearly around each mirror point over the fluid senders by moving least squares
    (exact for a linear field, so a wall that cuts the kernel's support does not bias
    them); where the fit is ill-conditioned the Shepard average replaces it. With
    gravity ``g`` (m/s², along -y) each sender's pressure is first carried hydrostatically
    to the ghost's height, P_j + ρ0 g (y_j - y_g), which gives P_g = P_m + ρ0 g (y_m - y_g)
    and keeps still water exact. ``None`` for ``g`` leaves the correction out.

    The wetness φ ∈ [0, 1] of a ghost (its volume is φ δx²) says whether there is fluid
    at its mirror point itself: with the presence s = Σ_fluid exp(-(r_mj / (δx/2))²),
    about 1 when a particle sits on the mirror point, 0.37 half a spacing from one and
    0.02 a whole spacing away (a mirror point one row above the free surface), φ rises
    smoothly from 0 at s = :data:`DRY_PRESENCE` to 1 at s = :data:`WET_PRESENCE`. Ghosts so
    mirror exactly the fluid that touches the wall, fade in and out as a free surface moves
    along it with no jump in the forces, and a thin sheet on a wall (a dam-break front)
    keeps the ghost layer under it.
    """
    rows = pairs_m.rows

    def at_rows(a):  # the values in the table's row order (the points with fluid in reach first)
        return a if rows is None else a[rows]

    receivers = {
        "x": at_rows(ws_t.x_mirror[:, 0]),
        "y": at_rows(ws_t.x_mirror[:, 1]),
        "lift": at_rows(ws_t.x_mirror[:, 1] - ws_t.x_ghost[:, 1]),  # y_m - y_g
    }
    senders = {"x": x_fluid[:, 0], "y": x_fluid[:, 1], "p": p_fluid, "u": u_fluid[:, 0], "v": u_fluid[:, 1]}
    senders["vol"] = vol_fluid  # ghosts' own values are not known yet: fluid senders only

    def moments(v: PairView):
        wv = v.w * v.j["vol"]
        presence = jnp.exp(-((2.0 * v.r / dx) ** 2)) * v.active
        p_j = v.j["p"]
        if g is not None:
            p_j = p_j + eos.rho0 * g * (v.i["lift"] + v.dy)  # P_j + ρ0 g (y_j - y_g)
        return wv, presence, mls.moment_terms(wv, v.dx / eps, v.dy / eps, (p_j, v.j["u"], v.j["v"]))

    s_fluid, presence, sums = pair_sum(pairs_m, receivers, senders, kernel, eps, moments, coincident=True)
    ramp = jnp.clip((presence - DRY_PRESENCE) / (WET_PRESENCE - DRY_PRESENCE), 0.0, 1.0)
    wetness = ramp * ramp * (3.0 - 2.0 * ramp)
    wet = (wetness > 0.0) & (s_fluid > 0.0)
    f_m, _ = mls.solve(sums, wet)
    if rows is not None:  # back to the mirror points' order

        def unsort(a):
            return jnp.zeros_like(a).at[rows].set(a, unique_indices=True)

        wetness, wet, f_m = unsort(wetness), unsort(wet), unsort(f_m)
    p_g = jnp.where(wet, f_m[:, 0], 0.0)
    u_m = jnp.where(wet[:, None], f_m[:, 1:], ws_t.u_wall)
    rho_g = tait.density(eos, p_g)
    un = jnp.sum((u_m - ws_t.u_wall) * ws_t.normal, axis=-1, keepdims=True)
    u_g = u_m - 2.0 * un * ws_t.normal
    return u_g, rho_g, p_g, wetness
