"""Slip walls by fixed ghost particles (Marrone et al. 2011).

A wall is a named polyline with the fluid on its left (walk the fluid's boundary
anticlockwise: a bed from left to right, a right-hand wall upwards, a left-hand wall
downwards; an obstacle in the fluid clockwise). Walls whose ends meet are joined into one
boundary chain; a chain's free end continues as a ray. At a junction the fluid's corner
is *convex* (the boundary turns left: the foot of a wall, the toe of a steepening slope)
or *reflex* (it turns right: the crest of a step, a slope that flattens). Behind the walls
lies a band of ghost particles on a lattice of spacing δx, as deep as the kernel's support.
Each ghost g at x_g has a mirror point x_m = 2 P(x_g) - x_g, P(x) the nearest point of the
boundary: the foot of the perpendicular on a segment, or a junction. At every
right-hand-side evaluation the fluid's pressure and velocity are interpolated at the
mirror points, and the ghost takes

  P_g = P_m + ρ0 g (y_m - y_g)          (hydrostatic correction, with gravity only)
  ρ_g = Tait⁻¹(P_g),   V_g = δx²
  u_g = u_m - 2 ((u_m - u_w)·n) n,      n = (x_m - x_g)/|x_m - x_g|

so the normal velocity is mirrored relative to the wall's own velocity u_w and the
tangential one is kept (free slip). Ghosts sit on a fixed lattice, so a fluid particle that
nears a wall always meets a full layer of them: unlike plain mirror images of the particles
themselves, the repulsion does not vanish as a particle reaches the wall.

A straight wall may move rigidly: ``motion(t, params) -> (offset [2] (m), velocity [2] (m/s))``;
its segment and the ghosts it owns move with it, and a junction with another wall slides
along both (the corner of a piston and the bed is where their lines cross).
"""

from __future__ import annotations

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
    """A wall: a polyline at rest with the fluid on its left.

    Attributes:
      name: a label ("bottom", "piston", "end", ...).
      vertices: its points at rest, ((x, y), ...) (m), at least two.
      motion: None for a fixed wall, else ``motion(t, params) -> (offset, velocity)`` (a
        straight wall only).
    """

    name: str
    vertices: tuple[tuple[float, float], ...]
    motion: Optional[Motion] = None

    @property
    def point(self) -> tuple[float, float]:
        """Its first vertex at rest (m): where a wall's offset is measured from."""
        return self.vertices[0]


def wall(name: str, vertices, motion: Optional[Motion] = None) -> Wall:
    """Makes a :class:`Wall` from ``vertices`` [[x, y], ...] (m), fluid on the left."""
    v = tuple((float(x), float(y)) for x, y in vertices)
    if len(v) < 2:
        raise ValueError(f"wall {name!r}: needs at least two vertices")
    if any(np.hypot(b[0] - a[0], b[1] - a[1]) == 0.0 for a, b in zip(v, v[1:])):
        raise ValueError(f"wall {name!r}: two consecutive vertices coincide")
    if motion is not None and len(v) != 2:
        raise ValueError(f"wall {name!r}: only a straight wall (two vertices) can move")
    return Wall(name, v, motion)


def _left_normal(a, b) -> tuple[float, float]:
    d = np.array(b, dtype=float) - np.array(a, dtype=float)
    n = np.array([-d[1], d[0]]) / np.hypot(d[0], d[1])
    return float(n[0]) + 0.0, float(n[1]) + 0.0  # + 0.0: no negative zeros


class Boundary(NamedTuple):
    """The segments of a set of walls and how they join (static, host side).

    Segment s lies on the line through ``point[s]`` with unit ``normal[s]`` into the fluid,
    belongs to wall ``owner[s]``, and runs from junction ``start[s]`` to junction ``end[s]``
    (-1: a free end, the segment continues as a ray). Junction j joins segment ``a[j]``'s
    end to segment ``b[j]``'s start at ``rest[j]``; ``convex[j]`` says the fluid's corner
    there is convex; ``meet[j]`` that two different walls meet there, so that where it is
    at time t is where their lines cross.
    """

    owner: tuple[int, ...]
    point: np.ndarray
    normal: np.ndarray
    start: tuple[int, ...]
    end: tuple[int, ...]
    a: tuple[int, ...]
    b: tuple[int, ...]
    rest: np.ndarray
    convex: tuple[bool, ...]
    meet: tuple[bool, ...]

    @property
    def n_segments(self) -> int:
        return len(self.owner)

    @property
    def all_convex(self) -> bool:
        """True when every junction is convex: the fluid is then the intersection of the
        segments' half-planes, and the inside test is that of the lines."""
        return all(self.convex)


def boundary(walls: tuple[Wall, ...], only: Optional[tuple[int, ...]] = None) -> Boundary:
    """The :class:`Boundary` of ``walls`` (or of the walls of index ``only``): consecutive
    vertices of a wall are joined, and a wall's last vertex to the first vertex of the wall
    that starts there (within 10⁻⁹ of the walls' size)."""
    keep = tuple(range(len(walls))) if only is None else tuple(only)
    owner, point, normal, first, last = [], [], [], {}, {}
    for w in keep:
        v = walls[w].vertices
        first[w] = len(owner)
        for p, q in zip(v, v[1:]):
            owner.append(w)
            point.append(p)
            normal.append(_left_normal(p, q))
        last[w] = len(owner) - 1
    n_seg = len(owner)
    start, end = [-1] * n_seg, [-1] * n_seg
    ja, jb, rest = [], [], []

    def join(sa: int, sb: int, at) -> None:
        end[sa], start[sb] = len(ja), len(ja)
        ja.append(sa)
        jb.append(sb)
        rest.append(at)

    scale = max([1.0] + [abs(c) for w in keep for p in walls[w].vertices for c in p])
    for w in keep:
        v = walls[w].vertices
        for k in range(1, len(v) - 1):
            join(first[w] + k - 1, first[w] + k, v[k])
    for w in keep:
        tail = walls[w].vertices[-1]
        for u in keep:
            head = walls[u].vertices[0]
            if u != w and np.hypot(tail[0] - head[0], tail[1] - head[1]) <= 1e-9 * scale:
                if start[first[u]] != -1 or end[last[w]] != -1:
                    raise ValueError(
                        f"walls {walls[w].name!r} and {walls[u].name!r}: more than two walls meet at {tail}"
                    )
                join(last[w], first[u], tail)
    normal = np.asarray(normal, dtype=float).reshape(-1, 2)
    convex, meet = [], []
    for sa, sb in zip(ja, jb):
        da = (normal[sa][1], -normal[sa][0])
        db = (normal[sb][1], -normal[sb][0])
        convex.append(bool(da[0] * db[1] - da[1] * db[0] > 1e-12))
        meet.append(owner[sa] != owner[sb])
    return Boundary(
        tuple(owner),
        np.asarray(point, dtype=float).reshape(-1, 2),
        normal,
        tuple(start),
        tuple(end),
        tuple(ja),
        tuple(jb),
        np.asarray(rest, dtype=float).reshape(-1, 2),
        tuple(convex),
        tuple(meet),
    )


class Geometry(NamedTuple):
    """A :class:`Boundary` at one time: segment lines ``points`` [S, 2] (m), ``normals``
    [S, 2], segment ``velocity`` [S, 2] (m/s) and junction ``vertices`` [J, 2] (m)."""

    points: Array
    normals: Array
    velocity: Array
    vertices: Array


def _crossing(pa: Array, na: Array, pb: Array, nb: Array, fallback: Array, xp=jnp) -> Array:
    """Where the lines (pa, na) and (pb, nb) cross; ``fallback`` where they are parallel."""
    det = na[0] * nb[1] - na[1] * nb[0]
    ca, cb = xp.dot(pa, na), xp.dot(pb, nb)
    det_safe = xp.where(xp.abs(det) > 1e-12, det, 1.0)
    v = xp.stack([(ca * nb[1] - cb * na[1]) / det_safe, (na[0] * cb - nb[0] * ca) / det_safe])
    return xp.where(xp.abs(det) > 1e-12, v, fallback)


def geometry(bd: Boundary, offsets: Array, velocities: Array, xp=jnp) -> Geometry:
    """The boundary ``bd`` with each wall moved by ``offsets`` [W, 2] (m) at ``velocities`` [W, 2].

    ``xp`` is the array module: ``jax.numpy`` (traced), or ``numpy`` for the host side's
    walls at rest (:func:`rest_geometry`), where it costs no compilation.
    """
    dtype = offsets.dtype
    owner = np.asarray(bd.owner, dtype=np.int32)
    points = xp.asarray(bd.point, dtype) + offsets[owner]
    normals = xp.asarray(bd.normal, dtype)
    velocity = velocities[owner]
    verts = []
    for j, (sa, sb) in enumerate(zip(bd.a, bd.b)):
        moved = xp.asarray(bd.rest[j], dtype) + offsets[bd.owner[sa]]
        if bd.meet[j]:
            moved = _crossing(points[sa], normals[sa], points[sb], normals[sb], moved, xp)
        verts.append(moved)
    vertices = xp.stack(verts) if verts else xp.zeros((0, 2), dtype)
    return Geometry(points, normals, velocity, vertices)


def _tolerance(x: Array, xp=jnp) -> Array:
    """[n] round-off tolerance (m) of points ``x`` (float32: ~10⁻⁶ of the coordinates)."""
    return 16.0 * xp.finfo(x.dtype).eps * (1.0 + xp.max(xp.abs(x), axis=-1))


def _past(bd: Boundary, geo: Geometry, foot: Array, s: int, j: int, xp=jnp) -> Array:
    """[n] True where ``foot`` [n, 2], on segment s's line, lies past the segment's end at
    junction j: at a convex junction, behind the other wall's line (a foot on the line may
    miss it by round-off: judged with a tolerance of that size, so that it is not rejected in
    favour of the corner, which would mirror a point to the wrong place); at a reflex one,
    past the junction along the segment."""
    at_start = bd.start[s] == j
    if bd.convex[j]:
        o = bd.a[j] if at_start else bd.b[j]
        slack = foot @ geo.normals[o] - xp.dot(geo.points[o], geo.normals[o])
        return slack < -_tolerance(foot, xp)
    along = (foot - geo.vertices[j][None, :]) @ xp.stack([geo.normals[s][1], -geo.normals[s][0]])
    return along < 0.0 if at_start else along > 0.0


def signed_distances(geo: Geometry, x: Array, xp=jnp) -> Array:
    """[n, S] signed distances (m) of points ``x`` [n, 2] to the segments' lines (> 0 on the
    fluid's side)."""
    return x @ geo.normals.T - xp.sum(geo.points * geo.normals, axis=-1)[None, :]


def on_segments(bd: Boundary, geo: Geometry, x: Array, margin: float) -> Array:
    """[n, S] True where the foot of ``x`` [n, 2] on a segment's line lies on the segment or
    within ``margin`` (m) of it (a segment's free end is a ray): the segments a point is
    near enough to be pushed or put back by."""
    cols = []
    for s in range(bd.n_segments):
        d = jnp.stack([geo.normals[s][1], -geo.normals[s][0]])  # unit, along the segment
        j0, j1 = bd.start[s], bd.end[s]
        ok = jnp.ones(x.shape[0], bool)
        if j0 >= 0:
            ok = ok & ((x - geo.vertices[j0][None, :]) @ d >= -margin)
        if j1 >= 0:
            ok = ok & ((x - geo.vertices[j1][None, :]) @ d <= margin)
        cols.append(ok)
    return jnp.stack(cols, axis=1) if cols else jnp.zeros((x.shape[0], 0), bool)


def nearest(bd: Boundary, geo: Geometry, x: Array, xp=jnp) -> tuple[Array, Array]:
    """The nearest boundary point P(x) [n, 2] (m) of points ``x`` [n, 2], and [n] True where
    x lies outside the fluid: behind the nearest segment or, nearest to a junction, behind
    the sum of its two segments' normals. Points inside are not moved (P(x) is then the
    nearest boundary point all the same). ``xp``: the array module (see :func:`geometry`)."""
    sd = signed_distances(geo, x, xp)
    cands, signs = [], []
    for s in range(bd.n_segments):
        foot = x - sd[:, s : s + 1] * geo.normals[s][None, :]
        c, sign = foot, sd[:, s]
        for j in (bd.end[s], bd.start[s]):  # past both ends (a short segment): its start
            if j < 0:
                continue
            v = geo.vertices[j]
            past = _past(bd, geo, foot, s, j, xp)
            c = xp.where(past[:, None], v[None, :], c)
            sign = xp.where(past, (x - v[None, :]) @ (geo.normals[bd.a[j]] + geo.normals[bd.b[j]]), sign)
        cands.append(c)
        signs.append(sign)
    c = xp.stack(cands, axis=1)  # [n, S, 2]
    d2 = xp.sum((c - x[:, None, :]) ** 2, axis=-1)
    best = xp.argmin(d2, axis=1)
    proj = xp.take_along_axis(c, best[:, None, None], axis=1)[:, 0, :]
    sign = xp.take_along_axis(xp.stack(signs, axis=1), best[:, None], axis=1)[:, 0]
    return proj, sign < 0.0


class WallSet(NamedTuple):
    """The walls of a scene and their ghost lattice (static, host-side arrays).

    Attributes:
      walls: the walls.
      ghost_base: [G, 2] ghost positions with every wall at rest (m).
      ghost_owner: [G] index of the wall each ghost moves with.
      dx: the lattice's mean spacing √(s_x s_y) (m); a ghost's volume is dx².
      boundary: the walls' segments and junctions.
      at_rest: where no wall moves, the :class:`WallState` of every time (float64, host
        arrays), computed once; ``None`` where a wall moves.
    """

    walls: tuple[Wall, ...]
    ghost_base: np.ndarray
    ghost_owner: np.ndarray
    dx: float
    boundary: Boundary
    at_rest: Optional[WallState] = None

    @property
    def n_ghosts(self) -> int:
        return int(self.ghost_base.shape[0])

    def index(self, name: str) -> int:
        """The index of the wall called ``name``."""
        names = [w.name for w in self.walls]
        if name not in names:
            raise ValueError(f"no wall {name!r}; walls: {', '.join(names)}")
        return names.index(name)


def make_wall_set(walls: tuple[Wall, ...], patches: list[tuple[np.ndarray, np.ndarray]], dx: float) -> WallSet:
    """Joins ghost ``patches`` (from :func:`ghost_lattice`) into a :class:`WallSet`."""
    base = np.concatenate([p for p, _ in patches]) if patches else np.zeros((0, 2))
    owner = np.concatenate([o for _, o in patches]) if patches else np.zeros((0,), np.int32)
    ws = WallSet(tuple(walls), base, owner.astype(np.int32), float(dx), boundary(tuple(walls)))
    if any(w.motion is not None for w in walls):
        return ws
    # No wall moves: the ghosts, their mirror points and the walls' velocities are the same
    # at every time; computed here once (on the host by numpy, in float64) instead of at
    # every stage of a step.
    return ws._replace(at_rest=_wall_state_at(ws, 0.0, None, np.float64, np))


class GhostGroups(NamedTuple):
    """Which wall takes each ghost's force on the fluid (static, host side).

    A wall with free-slip ghosts pushes the fluid along its normal. A ghost that moves with
    a wall, or whose nearest boundary point is on one wall only, is that wall's: it takes
    the whole force. A ghost behind a corner, equally near two walls (its nearest point is
    their junction), stands in for both: its force f = α n_a + β n_b is split along the
    two walls' normals at the corner, wall a taking α n_a and wall b β n_b. Each ghost's
    parts sum to its force, so the walls' reactions together are what all the ghosts exert.

    Attributes:
      group: [G] the group of each ghost.
      walls: the walls of each group (one, or the two of a corner).
      parts: for each group, [len(walls), 2, 2] the matrices S that give each wall its part
        S f of the group's force f (Σ S = I).
    """

    group: np.ndarray
    walls: tuple[tuple[int, ...], ...]
    parts: tuple[np.ndarray, ...]


def _corner_parts(na: np.ndarray, nb: np.ndarray) -> np.ndarray:
    """[2, 2, 2] the matrices that split a force f = α n_a + β n_b into α n_a and β n_b
    (half each where the normals are parallel)."""
    m = np.stack([na, nb], axis=1)
    if abs(np.linalg.det(m)) < 1e-9:
        return np.stack([0.5 * np.eye(2), 0.5 * np.eye(2)])
    inv = np.linalg.inv(m)
    return np.stack([np.outer(na, inv[0]), np.outer(nb, inv[1])])


def ghost_groups(ws: WallSet) -> GhostGroups:
    """The :class:`GhostGroups` of the scene's ghosts, found with the walls at rest (a free
    end continued as a ray, as the ghost lattice is laid out)."""
    x = np.asarray(ws.ghost_base, float)
    bd = ws.boundary
    fixed = [s for s in range(bd.n_segments) if ws.walls[bd.owner[s]].motion is None]
    dist = np.where([s in fixed for s in range(bd.n_segments)], _host_distances(bd, x), np.inf)
    tie = dist <= np.min(dist, axis=1, keepdims=True) + 1e-6 * ws.dx
    moving = np.array([ws.walls[o].motion is not None for o in ws.ghost_owner], bool) | (not fixed)
    # a ghost's kind: its owner when it moves with a wall, else the segments it is nearest to
    kind = np.where(moving[:, None], False, tie)
    kind = np.concatenate([np.where(moving, ws.ghost_owner, -1)[:, None], kind], axis=1)
    rows, inverse = np.unique(kind, axis=0, return_inverse=True)
    keys, walls, parts, of_row = {}, [], [], []
    for row in rows:
        if row[0] >= 0:
            key = (int(row[0]),)
        else:
            by_wall = {bd.owner[s]: s for s in np.flatnonzero(row[1:])}  # one segment per wall
            key = tuple(sorted(by_wall.items())) if len(by_wall) > 1 else (next(iter(by_wall)),)
        if key not in keys:
            keys[key] = len(walls)
            if len(key) == 1:
                walls.append((int(key[0]),))
                parts.append(np.eye(2)[None])
            elif len(key) == 2:
                (wa, sa), (wb, sb) = key
                walls.append((int(wa), int(wb)))
                parts.append(_corner_parts(np.asarray(bd.normal[sa], float), np.asarray(bd.normal[sb], float)))
            else:  # three walls equally near: an equal split
                walls.append(tuple(int(w) for w, _ in key))
                parts.append(np.stack([np.eye(2) / len(key)] * len(key)))
        of_row.append(keys[key])
    group = np.asarray(of_row, np.int64)[np.asarray(inverse).ravel()]
    return GhostGroups(group, tuple(walls), tuple(parts))


def rest_geometry(walls: tuple[Wall, ...], only: Optional[tuple[int, ...]] = None) -> tuple[Boundary, Geometry]:
    """The boundary of ``walls`` (or of those of index ``only``) at rest, in float64, computed
    on the host by numpy."""
    bd = boundary(walls, only)
    zeros = np.zeros((len(walls), 2))
    return bd, geometry(bd, zeros, zeros, np)


def host_nearest(walls: tuple[Wall, ...], x: np.ndarray, only: Optional[tuple[int, ...]] = None):
    """:func:`nearest` for the walls (or those of index ``only``) at rest, on the host in
    float64, by numpy (the same function as the traced one): (P(x) [n, 2] (m), [n] True outside)."""
    bd, geo = rest_geometry(walls, only)
    return nearest(bd, geo, np.asarray(x, dtype=float).reshape(-1, 2), np)


def ghost_lattice(
    walls: tuple[Wall, ...],
    spacing,
    depth: float,
    lower: tuple[float, float],
    upper: tuple[float, float],
    origin: tuple[float, float] = (0.0, 0.0),
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Ghost points of the lattice origin + (k + 1/2) s inside the box [lower, upper].

    ``spacing`` is s (m), one number or (s_x, s_y). A wall at rest is mirrored exactly by
    the fluid lattice next to it when it lies on a line of the ghost lattice (origin + k s)
    and s is the fluid's spacing: give the fluid's (h_x, h_y), with the walls a whole number
    of cells apart. Returns patches (points [G, 2], owner index [G]): first the fixed
    walls' ghosts — the points outside the fixed walls' boundary within ``depth`` (m) of it,
    owned by :func:`fixed_owner` —,
    then each moving wall's — the points behind it and within ``depth`` of it that lie inside
    the fixed walls' boundary (they move with it).
    """
    sx, sy = (spacing, spacing) if np.isscalar(spacing) else spacing
    ks = [
        np.arange(np.floor((lo - o) / s) - 1, np.ceil((hi - o) / s) + 1)
        for lo, hi, o, s in zip(lower, upper, origin, (sx, sy))
    ]
    gx, gy = np.meshgrid(origin[0] + (ks[0] + 0.5) * sx, origin[1] + (ks[1] + 0.5) * sy, indexing="ij")
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    pts = pts[np.all((pts >= np.array(lower)) & (pts <= np.array(upper)), axis=1)]
    fixed = tuple(k for k, w in enumerate(walls) if w.motion is None)
    # the bands only (the box holds far more points): of the fixed walls alone, whose free ends
    # continue as rays (the bed under a piston's stroke), and of all of them
    band = _within(boundary(walls), pts, depth)
    if fixed:
        band |= _within(boundary(walls, fixed), pts, depth)
    pts = pts[band]
    patches = []
    proj, outside = host_nearest(walls, pts, fixed) if fixed else (pts, np.zeros(len(pts), bool))
    near = np.linalg.norm(proj - pts, axis=1) <= depth
    patches.append((pts[outside & near], np.full(int(np.sum(outside & near)), fixed_owner(walls), np.int32)))
    for k, w in enumerate(walls):
        if w.motion is None:
            continue
        n = np.asarray(_left_normal(*w.vertices))
        sd = pts @ n - np.dot(w.vertices[0], n)
        mine = (sd < 0.0) & (sd >= -depth) & ~outside
        patches.append((pts[mine], np.full(int(np.sum(mine)), k, np.int32)))
    return patches


def fixed_owner(walls: tuple[Wall, ...]) -> int:
    """The owner of the fixed walls' ghosts: the first wall at rest (its offset is always 0),
    so that they stay where they are whichever wall is listed first (0 when none is at rest:
    then there are no such ghosts)."""
    return next((k for k, w in enumerate(walls) if w.motion is None), 0)


def _host_distances(bd: Boundary, x: np.ndarray) -> np.ndarray:
    """[n, S] distance (m) of the points ``x`` [n, 2] from each segment of ``bd`` at rest, a
    free end continued as a ray (host side, float64)."""
    dist = np.empty((len(x), bd.n_segments))
    for s in range(bd.n_segments):
        a, n = bd.point[s], bd.normal[s]
        d = np.array([n[1], -n[0]])
        t = (x - a) @ d
        if bd.start[s] >= 0:
            t = np.maximum(t, 0.0)
        if bd.end[s] >= 0:
            t = np.minimum(t, float((bd.rest[bd.end[s]] - a) @ d))
        dist[:, s] = np.linalg.norm(x - (a + t[:, None] * d), axis=1)
    return dist


def _within(bd: Boundary, x: np.ndarray, depth: float) -> np.ndarray:
    """[n] True for points ``x`` [n, 2] within ``depth`` (m) of a segment of ``bd`` or of the
    ray a free end continues as (host side, a coarse pass before :func:`nearest`)."""
    return np.any(_host_distances(bd, x) <= depth * (1.0 + 1e-9) + 1e-12, axis=1)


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
    """[W, 2] each wall's first vertex at time ``t`` (s) (m)."""
    offset, _ = wall_motion(walls, t, params, dtype)
    return jnp.asarray(np.array([w.point for w in walls]), dtype) + offset


class WallState(NamedTuple):
    """The walls and ghosts at one time.

    Attributes:
      geometry: the boundary's segments and junctions at this time.
      x_ghost: [G, 2] ghost positions (m).
      x_mirror: [G, 2] their mirror points in the fluid (m).
      normal: [G, 2] unit vector from each ghost to its mirror point.
      u_wall: [G, 2] velocity of the wall point each ghost is mirrored across (m/s): its
        owner's velocity, or at a corner the corner's own velocity (see
        :func:`mirror_velocity`).
    """

    geometry: Geometry
    x_ghost: Array
    x_mirror: Array
    normal: Array
    u_wall: Array


def wall_state(ws: WallSet, t: Array, params: Any, dtype) -> WallState:
    """Positions of walls, ghosts and mirror points at time ``t`` (s)."""
    if ws.at_rest is not None:
        return jax.tree_util.tree_map(lambda a: jnp.asarray(a, dtype), ws.at_rest)
    return _wall_state_at(ws, t, params, dtype)


def _wall_state_at(ws: WallSet, t: Array, params: Any, dtype, xp=jnp) -> WallState:
    """:func:`wall_state` computed at ``t``; with ``xp`` numpy (walls at rest only: their
    motion functions are traced), on the host."""
    if xp is jnp:
        offset, velocity = wall_motion(ws.walls, t, params, dtype)
    else:
        offset = velocity = np.zeros((len(ws.walls), 2), dtype)
    geo = geometry(ws.boundary, offset, velocity, xp)
    owner = np.asarray(ws.ghost_owner)
    x_g = xp.asarray(ws.ghost_base, dtype) + offset[owner]
    proj, _ = nearest(ws.boundary, geo, x_g, xp)
    x_m = 2.0 * proj - x_g
    d = x_m - x_g
    dn = xp.sqrt(xp.sum(d**2, axis=-1, keepdims=True))
    normal = d / xp.where(dn > 0, dn, 1.0)
    u_wall = mirror_velocity(geo.points, geo.normals, geo.velocity, proj, velocity[owner], ws.dx, xp)
    return WallState(geo, x_g, x_m, normal, u_wall)


def mirror_velocity(
    points: Array, normals: Array, velocity: Array, proj: Array, u_owner: Array, dx: float, xp=jnp
) -> Array:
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
    sd = proj @ normals.T - xp.sum(points * normals, axis=-1)[None, :]  # [G, W]
    on = (xp.abs(sd) <= tol).astype(proj.dtype)
    reg = 1e-3
    a = on @ (normals[:, 0] ** 2) + reg
    b = on @ (normals[:, 0] * normals[:, 1])
    c = on @ (normals[:, 1] ** 2) + reg
    un = xp.sum(normals * velocity, axis=-1)  # [W]
    r = on @ (normals * un[:, None]) + reg * u_owner  # [G, 2]
    det = a * c - b * b
    return xp.stack([c * r[:, 0] - b * r[:, 1], a * r[:, 1] - b * r[:, 0]], axis=-1) / det[:, None]


# The wall contact force (see :func:`contact_acceleration`): its reach, as a fraction of δx,
# and its strength at the wall, as a fraction of c0²/δx.
CONTACT_REACH = 0.25
CONTACT_STIFFNESS = 0.08


def contact_acceleration(ws: WallSet, ws_t: WallState, x: Array, c0: Array) -> Array:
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
    return CONTACT_STIFFNESS * c0**2 / ws.dx * _contact_push(ws, ws_t, x) @ ws_t.geometry.normals


def _contact_push(ws: WallSet, ws_t: WallState, x: Array) -> Array:
    """[N, S] the contact force's profile (1 - d/(δx/4))³ of each particle at each segment."""
    reach = CONTACT_REACH * ws.dx
    geo = ws_t.geometry
    sd = signed_distances(geo, x)  # [N, S]
    push = jnp.clip(1.0 - sd / reach, 0.0, 1.0) ** 3
    if not ws.boundary.all_convex:
        # past a reflex corner a line cuts into the fluid: a segment pushes only the particles
        # whose foot is on it, in front of it or less than δx behind
        push = push * (on_segments(ws.boundary, geo, x, reach) & (sd > -ws.dx))
    return push


def contact_by_wall(ws: WallSet, ws_t: WallState, x: Array, c0: Array, walls: tuple[int, ...]) -> Array:
    """[N, K, 2] the part of :func:`contact_acceleration` (m/s²) that the segments of wall
    ``walls[k]`` exert."""
    owner = np.asarray(ws.boundary.owner)
    pick = jnp.asarray(np.stack([owner == k for k in walls], axis=1).astype(float), x.dtype)  # [S, K]
    push = _contact_push(ws, ws_t, x)
    return CONTACT_STIFFNESS * c0**2 / ws.dx * jnp.einsum("ns,sk,sd->nkd", push, pick, ws_t.geometry.normals)


def reflect_into_domain(ws: WallSet, ws_t: WallState, x: Array, u: Array) -> tuple[Array, Array, Array]:
    """Puts back a fluid particle that ended a step behind a wall: a last line of defence.

    The ghosts keep particles out in all but grazing cases, such as the free-surface corner
    of a dam-break front sliding on the bottom at zero pressure. A particle found outside
    the fluid is mirrored across each segment it is behind (not past a reflex junction of
    it), and its normal velocity relative to the wall is reversed if it points out of the
    fluid; segments are treated one after the other, so a corner sends a particle back
    across both. Returns (x, u, [n] True where a particle was put
    back); the count goes into the diagnostics.
    """
    geo = ws_t.geometry
    convex = ws.boundary.all_convex
    if not convex:
        _, outside = nearest(ws.boundary, geo, x)
        on = on_segments(ws.boundary, geo, x, ws.dx)
    hit = jnp.zeros(x.shape[0], bool)
    for s in range(ws.boundary.n_segments):
        n = geo.normals[s][None, :]
        sd = jnp.sum((x - geo.points[s][None, :]) * n, axis=-1)
        behind = sd < 0.0
        if not convex:
            behind = behind & outside & on[:, s]
        x = jnp.where(behind[:, None], x - 2.0 * sd[:, None] * n, x)
        un = jnp.sum((u - geo.velocity[s][None, :]) * n, axis=-1)
        u = jnp.where((behind & (un < 0.0))[:, None], u - 2.0 * un[:, None] * n, u)
        hit = hit | behind
    return x, u, hit


def outside_domain(ws: WallSet, ws_t: WallState, x: Array) -> Array:
    """[n] True where a point ``x`` lies outside the fluid's domain (behind the walls)."""
    if ws.boundary.all_convex:
        return jnp.any(signed_distances(ws_t.geometry, x) < 0.0, axis=-1)
    _, outside = nearest(ws.boundary, ws_t.geometry, x)
    return outside


# Fluid presence at a mirror point below which its ghost is dry, above which it is wet.
DRY_PRESENCE, WET_PRESENCE = 0.05, 0.3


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


def kernel_completeness(ws: WallSet, wall: int, x, vol, kernel: Kernel, eps: float, span: tuple[float, float]) -> float:
    """The fraction of a uniform pressure that a straight wall's ghosts pass to the wall
    over ``span`` = (s0, s1) (m along the wall from its first vertex, at rest), for fluid
    at ``x`` [n, 2] (m) of volumes ``vol`` [n] (m²):

      G = 2 Σ_i Σ_g V_i V_g (-∇_i W_ig · n) / (s1 - s0),

    the sum over the ghosts behind the wall whose foot on it lies in the span, n the wall's
    normal into the fluid. With the pressure force (P_i + P_j) ∇W, a pressure P held by
    the fluid and its ghosts pushes that part of the wall with G P (s1 - s0): on the
    particles' lattice G = 1 (to 10⁻⁴), and it falls as the first particles leave the wall
    (continuum, Gaussian kernel: erfc(δ/ε) with the fluid a gap δ further off). A pressure
    read from the particles (the wall's line, its probes) reads 1/G of the load its ghosts
    take where the pressure is uniform across the kernel. Host side, float64."""
    if len(ws.walls[wall].vertices) != 2:
        raise ValueError(f"wall {ws.walls[wall].name!r}: the kernel completeness needs a straight wall (two vertices)")
    a, b = (np.asarray(v, float) for v in ws.walls[wall].vertices)
    tangent = (b - a) / np.linalg.norm(b - a)
    normal = np.asarray(_left_normal(a, b))
    reach = kernel.support * eps
    g = np.asarray(ws.ghost_base, float)
    depth, along = (g - a) @ normal, (g - a) @ tangent
    g = g[(depth < 0) & (depth > -reach - ws.dx) & (along >= span[0]) & (along < span[1])]
    x, vol = np.asarray(x, float), np.asarray(vol, float)
    depth_x, along_x = (x - a) @ normal, (x - a) @ tangent
    near = (depth_x < reach) & (along_x > span[0] - reach) & (along_x < span[1] + reach)
    d = x[near, None, :] - g[None, :, :]  # [i, g, 2]
    with jax.enable_x64(True):
        factor = np.asarray(kernel.grad_factor(jnp.asarray(np.sqrt(np.sum(d**2, axis=-1))), eps))
    push = vol[near, None] * ws.dx**2 * factor * (d @ normal)  # -∇_i W · n V_i V_g, [i, g]
    return float(2.0 * np.sum(push) / (span[1] - span[0]))
