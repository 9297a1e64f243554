"""The driver: the one owner of the neighbour list and of the loop over chunks of steps.

jax-md's pattern (``NeighborListFns``: ``allocate`` outside jit, ``update`` inside it): the
list's capacity is a static shape, so it is allocated in Python (:func:`neighbour_list`),
updated after every step inside a compiled chunk (:func:`make_chunk`, which rebuilds it
only when it may miss a pair within the cut-off, see :func:`jsph.neighbours.update`), and
its overflow flag is read in Python between chunks. A chunk that overflowed computed with
a list too small: its results are dropped and it is redone from its first state with a list
1.5× larger (:meth:`Driver.advance`), so a run never returns a silently wrong result and
never loses state. The runner, ``jsph bench``, the calibration, the validation and the tests all go
through here; nothing else allocates or updates a list.

::

    driver = Driver.start(model, params, dt, state, t0, length=200)
    out = driver.advance(state, step, n)      # n <= length steps from step · δt
    state = out.state                         # driver.nbrs is the list after them
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any, NamedTuple, Optional

import jax
import jax.numpy as jnp
from jax import lax

from jsph.diagnostics import Diagnostics, diagnostics
from jsph.neighbours import allocate, capacity, neighbour_fns, to_box, update
from jsph.pairs import replicated
from jsph.solver import (
    OK,
    Failure,
    Model,
    Params,
    State,
    check,
    observables,
    point_positions,
    reaction_zeros,
    step_with_walls,
)

log = logging.getLogger(__name__)

Array = jnp.ndarray

# A list that overflowed is allocated again with this much more head-room, at most this often
# in one run.
GROWTH = 1.5
MAX_REDOS = 20


def neighbour_list(model: Model, t: float, x: Array, params: Params, multiplier: Optional[float] = None):
    """A neighbour list of the scene's points (fluid ``x`` [N, 2] (m), ghosts and mirror points
    at time ``t`` (s)), allocated outside jit with ``multiplier`` head-room over the current
    occupancy (default: the model's ``capacity_multiplier``)."""
    spec = model.neighbours
    if multiplier is not None:
        spec = spec._replace(capacity_multiplier=multiplier)
    fns = neighbour_fns(spec, model.n_fluid, model.n_ghosts)
    points = jax.jit(partial(point_positions, model))(t, x, params)  # one program, not an eager op per wall
    return allocate(fns, to_box(model.neighbours, points))


def updated_list(model: Model, nbrs, t: Array, x: Array, params: Params):
    """``nbrs`` updated for the scene's points at time ``t`` (s) (inside jit)."""
    return update(nbrs, to_box(model.neighbours, point_positions(model, t, x, params)))


class ChunkOut(NamedTuple):
    """Result of a chunk of steps.

    Attributes:
      state: last good state.
      nbrs: neighbour list after the last step (check its overflow flag).
      t: time of ``state`` (s).
      steps: steps taken.
      failure: :class:`Failure` (code 0 when none).
      diag: per-step :class:`jsph.diagnostics.Diagnostics`, [K] each.
      obs: per-step observables (see :func:`observables`), [K, ...] each.
      valid: [K] True for the steps taken.
    """

    state: State
    nbrs: Any
    t: Array
    steps: Array
    failure: Failure
    diag: Diagnostics
    obs: dict
    valid: Array


def make_chunk(model: Model, length: int, *, remat_steps: bool = False, donate_list: bool = False):
    """Builds ``chunk(state, nbrs, t0, n_active, params) -> ChunkOut`` (jit-compiled).

    ``donate_list=True`` donates ``nbrs`` to the chunk: the list it returns reuses the
    input's buffers (the neighbour table is a third of a run's memory), and the list
    passed in must not be used again. For a caller that goes on from ``ChunkOut.nbrs``,
    as :class:`Driver` does.

    ``remat_steps=True`` wraps each step in ``jax.checkpoint``: reverse-mode differentiation
    of the chunk then stores only each step's state, not its intermediates, and recomputes
    one step at a time (the forward run is unchanged).

    Runs ``n_active <= length`` RK4 steps from time ``t0`` inside one ``lax.scan`` of
    static ``length``; later slots do nothing, so a short last chunk compiles nothing new.
    The time of step k is ``t0 + k δt`` (no summed round-off). The neighbour list is
    updated after each step. A step that fails :func:`check` is not kept: the chunk
    returns the state before it, and the failure.

    With the fluid rows split over several devices (``row_devices``), the chunk's outputs
    lie whole on each of them (:func:`jsph.pairs.replicated`), and its inputs are put there
    first, whatever their layout: a chunk fed the previous chunk's output, a new list or a
    set-up's state compiles once, not once per layout (inside a trace, such as a
    calibration's, the enclosing jit lays the arrays out).
    """

    @partial(jax.jit, donate_argnums=(1,) if donate_list else ())
    def chunk(state, nbrs, t0, n_active, params):
        t0 = jnp.asarray(t0, state.x.dtype)
        dt = jnp.asarray(params.dt, state.x.dtype)

        def advance(carry):
            state, nbrs, steps, _, reflections, _ = carry
            t = t0 + steps * dt
            new, hits, reaction, walls_after = step_with_walls(model, t, state, params, nbrs.idx)
            fail = check(model, t + dt, new, params, walls_after)
            bad = fail.code != OK
            keep = jax.tree_util.tree_map(lambda a, b: jnp.where(bad, a, b), state, new)
            steps = steps + jnp.where(bad, 0, 1).astype(steps.dtype)
            nbrs = updated_list(model, nbrs, t0 + steps * dt, keep.x, params)
            return keep, nbrs, steps, fail, jnp.where(bad, 0, hits), reaction

        def one(carry, k):
            active = (k < n_active) & (carry[3].code == OK)
            carry = lax.cond(active, advance, lambda c: c, carry)
            taken = active & (carry[3].code == OK)
            t = t0 + carry[2] * dt
            d = diagnostics(carry[0], t, params, model.gravity, jnp.where(taken, carry[4], 0))
            obs = observables(model, t, carry[0], params)
            if carry[5]["reaction"].shape[0]:
                obs = {**obs, **carry[5]}  # over the step that ended at t
            return carry, (d, obs, taken)

        fail0 = Failure(jnp.int32(OK), t0, jnp.int32(0), state.x[0])
        reaction0 = reaction_zeros(model, state.x.dtype)
        carry0 = (state, nbrs, jnp.int32(0), fail0, jnp.int32(0), reaction0)
        body = jax.checkpoint(one) if remat_steps else one
        (state, nbrs, steps, fail, _, _), (diag, obs, valid) = lax.scan(
            body, carry0, jnp.arange(length, dtype=jnp.int32)
        )
        return ChunkOut(state, nbrs, t0 + steps * dt, steps, fail, diag, obs, valid)

    rep = replicated(model.neighbours.row_devices)
    if rep is None:
        return chunk

    def placed(*args):
        if any(isinstance(a, jax.core.Tracer) for a in jax.tree_util.tree_leaves(args)):
            return chunk(*args)  # inside a trace: the enclosing jit lays its arrays out
        return chunk(*jax.device_put(args, rep))

    placed.lower = lambda *args: chunk.lower(*jax.device_put(args, rep))
    return placed


@dataclass
class Driver:
    """Chunks of steps of one model with the neighbour list they need.

    Attributes:
      model, params: the scene's static model and traced parameters.
      dt: time step (s); step k is at k δt.
      length: steps per compiled chunk (a shorter chunk runs in the same compilation).
      multiplier: the list's current head-room (grows by :data:`GROWTH` per overflow).
      nbrs: the list, as the last chunk left it.
      redone: chunks redone after an overflow.
      chunk: the compiled chunk (:func:`make_chunk`, the list donated to it).
    """

    model: Model
    params: Params
    dt: float
    length: int
    multiplier: float
    nbrs: Any
    chunk: Callable
    redone: int = 0

    @classmethod
    def start(
        cls,
        model: Model,
        params: Params,
        dt: float,
        state: State,
        t: float = 0.0,
        *,
        length: int,
        multiplier: Optional[float] = None,
        chunk: Optional[Callable] = None,
    ) -> Driver:
        """A driver with a list allocated for ``state`` at time ``t`` (s)."""
        mult = model.neighbours.capacity_multiplier if multiplier is None else multiplier
        nbrs = neighbour_list(model, t, state.x, params, mult)
        chunk = chunk if chunk is not None else make_chunk(model, length, donate_list=True)
        return cls(model, params, dt, length, mult, nbrs, chunk)

    @property
    def capacity(self) -> int:
        """The list's allocated size (slots per fluid row, or pairs)."""
        return capacity(self.nbrs.idx)

    def advance(self, state: State, step: int, n: int) -> ChunkOut:
        """Runs ``n <= length`` steps from step ``step`` (time step · δt); redoes the chunk with
        a larger list while it overflows (at most :data:`MAX_REDOS` times in a run). The list
        it leaves is the chunk's; the returned ``ChunkOut.state`` is where to go on from."""
        while True:
            out = self.chunk(state, self.nbrs, step * self.dt, n, self.params)
            if not bool(out.nbrs.did_buffer_overflow):
                self.nbrs = out.nbrs
                return out
            self.redone += 1
            if self.redone > MAX_REDOS:
                raise RuntimeError("neighbour list kept overflowing; the run is stopped")
            self.multiplier *= GROWTH
            self.nbrs = neighbour_list(self.model, step * self.dt, state.x, self.params, self.multiplier)
            log.info(
                "neighbour list overflowed at t=%.4f s; redoing the chunk with capacity %s",
                step * self.dt,
                self.capacity,
            )
