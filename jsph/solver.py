"""The SPH model: right-hand side, one RK4 step and its checks (chunks of steps: :mod:`jsph.driver`).

Points are laid out as ``[fluid (N) | ghosts (G) | mirror points (G)]`` in one neighbour
list. One right-hand-side evaluation

1. places walls, ghosts and mirror points at time t (:func:`jsph.walls.wall_state`);
2. interpolates the fluid at the mirror points and gives the ghosts their values;
3. sums the scene's terms over the fluid rows, with fluid and ghost senders, and adds the
   walls' contact force (:func:`jsph.walls.contact_acceleration`).

Everything that sets a shape (N, G, the list's capacity, the terms) is static in
:class:`Model`; everything a calibration may move (c0, g, the wall motion's parameters,
masses, δt) is a traced array in :class:`Params`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple, Optional

import jax.numpy as jnp
import numpy as np

from jsph import eos as tait
from jsph import walls as wl
from jsph.integrate import rk4_step
from jsph.kernels import Kernel
from jsph.neighbours import NeighbourSpec, outside_box, pairs_of
from jsph.observables import Observers, observe
from jsph.observables.probes import reaction_reading
from jsph.terms import Fields, Physics, sum_rates
from jsph.wavemaker import damping_factor

Array = jnp.ndarray

# Failure codes of a step, in the order they are tested.
OK, NON_FINITE, DENSITY_OUT_OF_BAND, LEFT_DOMAIN = 0, 1, 2, 3
FAILURES = {
    NON_FINITE: "state turned non-finite",
    DENSITY_OUT_OF_BAND: "density left the allowed band",
    LEFT_DOMAIN: "a particle left the domain",
}


class State(NamedTuple):
    """Fluid particles: ``x`` [N, 2] (m), ``u`` [N, 2] (m/s), ``rho`` [N] (kg/m³)."""

    x: Array
    u: Array
    rho: Array


class Params(NamedTuple):
    """Traced inputs of a run.

    Attributes:
      physics: :class:`jsph.terms.Physics`.
      mass: [N] particle masses (kg/m, per metre of span).
      dt: time step (s).
      walls: parameters passed to the walls' motion functions (any pytree).
    """

    physics: Physics
    mass: Array
    dt: Array
    walls: Any = None


@dataclass(frozen=True)
class Model:
    """The static structure of a simulation.

    Attributes:
      kernel: the smoothing kernel.
      terms: the right-hand-side terms, in order (see :mod:`jsph.terms`).
      walls: walls and ghost lattice.
      n_fluid: number of fluid particles N.
      neighbours: how the neighbour list is built.
      gravity: True when gravity acts (adds the ghosts' hydrostatic correction).
      rho_band: allowed range of ρ/ρ0; a density outside it stops the run.
      damping: (end x (m), length L_t (m)) of a damping zone whose factor
        A(x) = sin²((end - x) π / (2 L_t)) multiplies the accelerations, or None.
      observers: what to record at every step (see :mod:`jsph.observables`), or None.
    """

    kernel: Kernel
    terms: tuple
    walls: wl.WallSet
    n_fluid: int
    neighbours: NeighbourSpec
    gravity: bool
    rho_band: tuple[float, float] = (0.8, 1.25)
    damping: Optional[tuple[float, float]] = None
    observers: Optional[Observers] = None

    @property
    def n_ghosts(self) -> int:
        return self.walls.n_ghosts

    @property
    def n_points(self) -> int:
        return self.n_fluid + 2 * self.n_ghosts


def all_points(model: Model, ws_t: wl.WallState, x: Array) -> Array:
    """[N + 2G, 2] positions of fluid particles, ghosts and mirror points (m)."""
    return jnp.concatenate([x, ws_t.x_ghost, ws_t.x_mirror], axis=0)


def point_positions(model: Model, t: Array, x: Array, params: Params) -> Array:
    """All point positions at time ``t`` for fluid positions ``x``."""
    return all_points(model, wl.wall_state(model.walls, t, params.walls, x.dtype), x)


def fields(
    model: Model, t: Array, state: State, params: Params, idx: Array, ws_t: Optional[wl.WallState] = None
) -> tuple[Fields, Array]:
    """Values on fluid and ghost points, and all point positions, at time ``t``; ``ws_t``
    the walls at ``t`` where the caller has them (:func:`jsph.walls.wall_state`)."""
    n, g = model.n_fluid, model.n_ghosts
    phys = params.physics
    eos = tait.Tait(phys.rho0, phys.c0, phys.gamma)
    if ws_t is None:
        ws_t = wl.wall_state(model.walls, t, params.walls, state.x.dtype)
    x_all = all_points(model, ws_t, state.x)
    p = tait.pressure(eos, state.rho)
    vol = params.mass / state.rho
    u, rho, pres, vols = state.u, state.rho, p, vol
    if g > 0:
        pairs_m = pairs_of(model.neighbours, idx, n + g, n + 2 * g, n)
        g_acc = phys.g if model.gravity else None
        u_g, rho_g, p_g, wet_g = wl.ghost_values(
            pairs_m, state.x, ws_t, state.u, p, vol, model.walls.dx, eos, g_acc, model.kernel, phys.eps
        )
        u = jnp.concatenate([state.u, u_g])
        rho = jnp.concatenate([state.rho, rho_g])
        pres = jnp.concatenate([p, p_g])
        vols = jnp.concatenate([vol, wet_g * model.walls.dx**2])
    f = Fields(x_all[: n + g], u, rho, pres, tait.sound_speed(eos, rho), vols)
    return f, x_all


def reaction_walls(model: Model) -> tuple[int, ...]:
    """The walls whose reaction the scene records (see :func:`rhs_and_reaction`)."""
    return () if model.observers is None else tuple(model.observers.reaction_walls)


def wall_pivots(model: Model, walls: tuple[int, ...], t: Array, params: Params, dtype) -> Array:
    """[K, 2] the foot of each wall of ``walls`` at time ``t`` (m): its lowest vertex (the
    first of those as low), about which its moment is taken."""
    offset, _ = wl.wall_motion(model.walls.walls, t, params.walls, dtype)
    feet = [min(model.walls.walls[k].vertices, key=lambda v: v[1]) for k in walls]
    return jnp.asarray(np.array(feet, float), dtype) + offset[np.asarray(walls, np.int32)]


class WallSplit(NamedTuple):
    """The ghost groups the recorded walls need (see :class:`jsph.walls.GhostGroups`):
    ``group`` [G] each ghost's group, ``ids`` the Q groups that touch a recorded wall, and
    ``parts`` [Q, K, 2, 2], the part of group q's force that recorded wall k takes (zero for
    a wall not in the group)."""

    group: np.ndarray
    ids: tuple[int, ...]
    parts: np.ndarray


def wall_split(model: Model, walls: tuple[int, ...]) -> WallSplit:
    """The :class:`WallSplit` of the recorded ``walls`` (static, host side)."""
    gg = wl.ghost_groups(model.walls)
    ids = tuple(q for q, ws in enumerate(gg.walls) if set(ws) & set(walls))
    parts = np.zeros((len(ids), len(walls), 2, 2))
    for a, q in enumerate(ids):
        for b, w in enumerate(gg.walls[q]):
            if w in walls:
                parts[a, walls.index(w)] = gg.parts[q][b]
    return WallSplit(gg.group, ids, parts)


def rhs_and_reaction(model: Model, t: Array, state: State, args: tuple[Params, Array]) -> tuple[State, Array]:
    """Time derivative of the fluid state and the reaction of the recorded walls.

    ``args = (params, neighbour idx)``. The reaction, a dict (:func:`reaction_zeros`):
    ``reaction`` [K, 3], of wall k the force the fluid exerts on it (N/m, x and y) and that
    force's moment about the wall's foot (N m/m, anticlockwise positive): minus the force its
    ghosts and its contact force exert on the fluid, -Σ_i m_i a_i(wall k). It is what changes
    the fluid's momentum: summed over all the walls, with the fluid's weight, it is dΣ m u/dt
    exactly (to round-off; outside a damping zone, whose factor scales the accelerations
    after). [0, 3] when none is recorded. With the probes' wall among them,
    ``reaction_probes`` [P] (Pa): each probe's share of that wall's normal reaction
    (:func:`jsph.observables.probes.reaction_reading`).
    """
    params, idx = args
    n, g = model.n_fluid, model.n_ghosts
    walls = reaction_walls(model)
    dtype = state.x.dtype
    ws_t = wl.wall_state(model.walls, t, params.walls, dtype)
    f, x_all = fields(model, t, state, params, idx, ws_t)
    pairs_f = pairs_of(model.neighbours, idx, 0, n, n + g)
    groups, split = None, None
    if walls:
        split = wall_split(model, walls)
        groups = (jnp.asarray(np.concatenate([np.full(n, -1), split.group]), dtype), split.ids)
    rates = sum_rates(model.terms, pairs_f, f, params.physics, model.kernel, groups)
    du = rates.du + wl.contact_acceleration(model.walls, ws_t, state.x, params.physics.c0)
    reaction = jnp.zeros((0, 3), dtype)
    if walls:
        by_wall = jnp.einsum("nqc,qkdc->nkd", rates.groups, jnp.asarray(split.parts, dtype))
        on_fluid = params.mass[:, None, None] * (
            by_wall + wl.contact_by_wall(model.walls, ws_t, state.x, params.physics.c0, walls)
        )
        # every pair force acts along x_ij, so its moment is the same taken at the receiver
        # as anywhere on the pair's line; the contact force acts at the particle
        arm = state.x[:, None, :] - wall_pivots(model, walls, t, params, dtype)[None, :, :]
        moment = jnp.sum(arm[..., 0] * on_fluid[..., 1] - arm[..., 1] * on_fluid[..., 0], axis=0)
        reaction = -jnp.concatenate([jnp.sum(on_fluid, axis=0), moment[:, None]], axis=-1)
    out = {"reaction": reaction}
    obs = model.observers
    if obs is not None and obs.reads_reaction:
        k = walls.index(obs.probe_wall)
        load = -on_fluid[:, k, :] @ jnp.asarray(obs.wall_normal, dtype)
        offset, _ = wl.wall_motion(model.walls.walls, t, params.walls, dtype)
        out["reaction_probes"] = reaction_reading(obs, state.x, load, params.physics.eps, offset[obs.probe_wall])
    if model.damping is not None:
        end, length = model.damping
        du = du * damping_factor(state.x[:, 0], end, length)[:, None]
    velocity = state.u if rates.shift is None else state.u + rates.shift
    return State(velocity, du, rates.drho), out


def reaction_zeros(model: Model, dtype) -> dict:
    """The reaction :func:`rhs_and_reaction` returns, zero: ``reaction`` [K, 3] and, when the
    probes read it, ``reaction_probes`` [P]."""
    out = {"reaction": jnp.zeros((len(reaction_walls(model)), 3), dtype)}
    if model.observers is not None and model.observers.reads_reaction:
        out["reaction_probes"] = jnp.zeros((len(model.observers.probes),), dtype)
    return out


def rhs(model: Model, t: Array, state: State, args: tuple[Params, Array]) -> State:
    """Time derivative of the fluid state. ``args = (params, neighbour idx)``."""
    return rhs_and_reaction(model, t, state, args)[0]


def observables(model: Model, t: Array, state: State, params: Params) -> dict:
    """The scene's observables of ``state`` at time ``t`` (see :mod:`jsph.observables`)."""
    if model.observers is None:
        return {}
    phys = params.physics
    p = tait.pressure(tait.Tait(phys.rho0, phys.c0, phys.gamma), state.rho)
    points = wl.wall_points(model.walls.walls, t, params.walls, state.x.dtype)
    return observe(model.observers, model.kernel, points, state.x, params.mass / state.rho, p, phys.eps, state.u)


def step(model: Model, t: Array, state: State, params: Params, idx: Array) -> tuple[State, Array]:
    """One RK4 step of size ``params.dt`` from time ``t``.

    Returns the new state and the number of particles that had to be put back into the
    domain (see :func:`jsph.walls.reflect_into_domain`).
    """
    return step_with_walls(model, t, state, params, idx)[:2]


def step_with_walls(
    model: Model, t: Array, state: State, params: Params, idx: Array
) -> tuple[State, Array, Array, wl.WallState]:
    """:func:`step`, the recorded walls' reaction, and the walls at the step's end (which
    :func:`check` then reads instead of computing them again).

    The reaction (:func:`rhs_and_reaction`, a dict) is averaged over the step with the
    step's own weights: times δt it is the impulse that the step's momentum update holds, so
    the fluid's momentum changes by exactly what the walls and gravity give it.
    """

    def with_impulse(tt, y, a):  # y = (state, the reaction's impulse so far)
        return rhs_and_reaction(model, tt, y[0], a)

    y0 = (state, reaction_zeros(model, state.x.dtype))
    new, impulse = rk4_step(with_impulse, t, y0, params.dt, (params, idx))
    reaction = {k: v / params.dt for k, v in impulse.items()}
    ws_t = wl.wall_state(model.walls, t + params.dt, params.walls, state.x.dtype)
    x, u, hit = wl.reflect_into_domain(model.walls, ws_t, new.x, new.u)
    return State(x, u, new.rho), jnp.sum(hit).astype(jnp.int32), reaction, ws_t


class Failure(NamedTuple):
    """Where and when a run went unstable: code (see FAILURES), time (s), particle, position."""

    code: Array
    t: Array
    particle: Array
    x: Array


def check(model: Model, t: Array, state: State, params: Params, ws_t: Optional[wl.WallState] = None) -> Failure:
    """Tests a state for non-finite values, density out of band and particles out of the
    domain; ``ws_t`` the walls at ``t`` where the caller has them."""
    rho0 = params.physics.rho0
    if ws_t is None:
        ws_t = wl.wall_state(model.walls, t, params.walls, state.x.dtype)
    nonfinite = ~(
        jnp.all(jnp.isfinite(state.x), axis=1) & jnp.all(jnp.isfinite(state.u), axis=1) & jnp.isfinite(state.rho)
    )
    lo, hi = model.rho_band
    band = (state.rho < lo * rho0) | (state.rho > hi * rho0)
    left = wl.outside_domain(model.walls, ws_t, state.x) | outside_box(model.neighbours, state.x)
    flags = [nonfinite, band, left]
    code = jnp.int32(OK)
    particle = jnp.int32(0)
    for c, flag in zip((NON_FINITE, DENSITY_OUT_OF_BAND, LEFT_DOMAIN), flags):
        hit = jnp.any(flag) & (code == OK)
        code = jnp.where(hit, jnp.int32(c), code)
        particle = jnp.where(hit, jnp.argmax(flag).astype(jnp.int32), particle)
    return Failure(code, t, particle, state.x[particle])
