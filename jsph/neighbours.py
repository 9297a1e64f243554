"""Neighbour lists from jax-md, over fluid particles, ghosts and mirror points together.

The list is allocated outside jit (its capacity is a static shape), updated inside the
time loop (jax-md rebuilds it only when some point moved more than half the skin), and its
overflow flag is read in Python between chunks of steps: an overflowing chunk is redone
from its first state with a larger list (see :mod:`jsph.runner`).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax_md import partition, space

from jsph.pairs import Pairs, dense_pairs, sparse_pairs

FORMATS = {"dense": partition.Dense, "sparse": partition.Sparse}


class NeighbourSpec(NamedTuple):
    """How to build a neighbour list (all static).

    Attributes:
      format: "dense" ([M, K] table) or "sparse" ([2, P] pairs).
      cutoff: interaction radius (m), the kernel's support.
      skin: extra radius (m); the list is rebuilt when a point moved skin/2.
      lower: lower corner of the box that holds every point (m).
      size: side lengths of that box (m).
      capacity_multiplier: head-room of the allocated list over the current occupancy.
    """

    format: str
    cutoff: float
    skin: float
    lower: tuple[float, float]
    size: tuple[float, float]
    capacity_multiplier: float = 1.25


def pair_mask(n_fluid: int, n_ghosts: int):
    """jax-md ``custom_mask_function`` keeping only the pairs a right-hand side reads.

    Fluid and mirror-point rows keep fluid and ghost senders; ghost rows keep none.
    Dropped slots get the empty index M, as jax-md expects.
    """
    n_points = n_fluid + 2 * n_ghosts

    def mask(idx):
        rows = jnp.arange(idx.shape[0])[:, None]
        fluid_row = (rows < n_fluid) & (idx < n_fluid + n_ghosts)
        mirror_row = (rows >= n_fluid + n_ghosts) & (idx < n_fluid + n_ghosts)
        return jnp.where(fluid_row | mirror_row, idx, n_points)

    return mask


def neighbour_fns(spec: NeighbourSpec, n_fluid: int, n_ghosts: int) -> partition.NeighborListFns:
    """jax-md allocate/update functions for positions shifted into the box (see :func:`to_box`)."""
    displacement, _ = space.free()
    return partition.neighbor_list(
        displacement,
        jnp.asarray(spec.size),
        r_cutoff=spec.cutoff,
        dr_threshold=spec.skin,
        capacity_multiplier=spec.capacity_multiplier,
        format=FORMATS[spec.format],
        custom_mask_function=pair_mask(n_fluid, n_ghosts),
    )


def allocate(fns: partition.NeighborListFns, x_box):
    """Allocates a list for box positions ``x_box`` (outside jit).

    jax-md's cell lists broadcast arrays of different ranks, so its calls run with rank
    promotion allowed, whatever the caller's setting.
    """
    with jax.numpy_rank_promotion("allow"):
        return fns.allocate(x_box)


def update(nbrs, x_box):
    """Updates ``nbrs`` for box positions ``x_box`` (inside jit; rebuilds past half the skin)."""
    with jax.numpy_rank_promotion("allow"):
        return nbrs.update(x_box)


def to_box(spec: NeighbourSpec, x):
    """Positions relative to the box's lower corner, as the list expects them."""
    return x - jnp.asarray(spec.lower, x.dtype)[None, :]


def outside_box(spec: NeighbourSpec, x):
    """[n] True for points outside the neighbour box (the list cannot see them)."""
    y = to_box(spec, x)
    return jnp.any((y < 0.0) | (y >= jnp.asarray(spec.size, x.dtype)[None, :]), axis=-1)


def pairs_of(spec: NeighbourSpec, idx, row_start: int, row_stop: int, n_senders: int) -> Pairs:
    """The :class:`Pairs` of receivers ``row_start:row_stop`` and senders below ``n_senders``."""
    if spec.format == "dense":
        return dense_pairs(idx, row_start, row_stop, n_senders)
    return sparse_pairs(idx, row_start, row_stop, n_senders)
