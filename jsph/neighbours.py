"""Neighbour lists from jax-md, over fluid particles, ghosts and mirror points together.

The list is allocated outside jit (its capacity is a static shape), updated inside the
time loop (jax-md's lists rebuild only when some point moved more than half the skin;
jsph's cell list when two points may have come nearer to each other by more than the skin,
:func:`displacement_spread`), and its overflow flag is read in Python between chunks of
steps: an overflowing chunk is redone from its first state with a larger list (see
:mod:`jsph.runner`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from typing import NamedTuple

import jax
import jax.numpy as jnp

from jsph.pairs import Pairs, dense_pairs, sorted_pairs, sparse_pairs

# List formats: jax-md's "dense" and "sparse", and "cells", jsph's own dense table from
# senders sorted by cell (see :class:`CellList`). jax-md is imported only where one of its
# lists is asked for: its import takes seconds (7 s on 2 cores), and the default is "cells".


class NeighbourSpec(NamedTuple):
    """How to build a neighbour list (all static).

    Attributes:
      format: "dense" ([M, K] table) or "sparse" ([2, P] pairs).
      cutoff: interaction radius (m), the kernel's support.
      skin: extra radius (m); the list is rebuilt once two points may have neared each
        other by the skin (jax-md's lists: once a point moved skin/2).
      lower: lower corner of the box that holds every point (m).
      size: side lengths of that box (m).
      capacity_multiplier: head-room of the allocated list over the current occupancy.
      row_devices: the pair pass over the fluid rows splits them over this many of
        ``jax.local_devices()`` (see :func:`jsph.pairs.split_rows`); 1 keeps them on one.
    """

    format: str
    cutoff: float
    skin: float
    lower: tuple[float, float]
    size: tuple[float, float]
    capacity_multiplier: float = 1.25
    row_devices: int = 1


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


def neighbour_fns(spec: NeighbourSpec, n_fluid: int, n_ghosts: int):
    """Allocate/update functions for positions shifted into the box (see :func:`to_box`):
    jsph's :class:`CellList` for format "cells", jax-md's lists for "dense" and "sparse"."""
    if spec.format == "cells":
        return cell_list_fns(spec, n_fluid, n_ghosts)
    from jax_md import partition, space

    displacement, _ = space.free()
    return partition.neighbor_list(
        displacement,
        jnp.asarray(spec.size),
        r_cutoff=spec.cutoff,
        dr_threshold=spec.skin,
        capacity_multiplier=spec.capacity_multiplier,
        format={"dense": partition.Dense, "sparse": partition.Sparse}[spec.format],
        custom_mask_function=pair_mask(n_fluid, n_ghosts),
    )


def allocate(fns, x_box):
    """Allocates a list for box positions ``x_box`` (outside jit) with ``fns`` from
    :func:`neighbour_fns`.

    jax-md's cell lists broadcast arrays of different ranks, so its calls run with rank
    promotion allowed, whatever the caller's setting.
    """
    with jax.numpy_rank_promotion("allow"):
        return fns.allocate(x_box)


def update(nbrs, x_box):
    """Updates ``nbrs`` for box positions ``x_box`` (inside jit; rebuilds once the list may
    miss a pair within the cut-off)."""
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
    """The :class:`Pairs` of receivers ``row_start:row_stop`` and senders below ``n_senders``.

    ``idx`` is a list's ``idx``: a :class:`CellTable` for format "cells" (the rows must lie
    within the fluid block or within the mirror block), jax-md's array otherwise.
    """
    if spec.format == "cells":
        n_fluid = idx.fluid.shape[1]
        if row_start < n_fluid:
            return dense_pairs(
                idx.fluid.T, row_start, row_stop, n_senders, width=idx.fluid_width, devices=spec.row_devices
            )
        if row_start != n_fluid + (row_stop - row_start):
            raise ValueError("a cell list hands out the mirror rows as one block (all G of them)")
        return sorted_pairs(idx.mirror.T, idx.mirror_rows, idx.mirror_wet, row_start, n_senders, idx.mirror_width)
    if spec.format == "dense":
        return dense_pairs(idx, row_start, row_stop, n_senders, devices=spec.row_devices)
    return sparse_pairs(idx, row_start, row_stop, n_senders)


def capacity(idx) -> int:
    """Slots per fluid row of a dense list (pairs of a sparse one): its allocated size."""
    return int(idx.fluid.shape[0]) if isinstance(idx, CellTable) else int(idx.shape[-1])


# ---------------------------------------------------------------------------------------
# jsph's own list: senders sorted by cell, candidates read from three contiguous ranges.


class CellTable(NamedTuple):
    """The tables of a :class:`CellList`, slot-major: entry ``[k, r]`` is row r's k-th sender,
    M (the number of points) where empty.

    Slot-major because both the build and the pair pass (:func:`jsph.pairs.pair_sum`) go
    slot by slot over all rows at once: the k-th slots of every row are contiguous.
    :func:`pairs_of` hands them out as the usual ``[rows, K]`` tables (a transpose that
    XLA cancels against the pair pass's own).

    Attributes:
      fluid: [K, N] senders (fluid and ghosts) of the fluid particles.
      mirror: [K_m, G] fluid senders of the mirror points (ghosts have no row), the points
        with any first. Mirror points mostly lie near or outside the water (15 senders on
        average in the dam break, against 67 for a fluid particle), so their own capacity
        K_m keeps their pass short; and half or more of them have no fluid in reach at all
        (the walls above the water), so the pass stops after the ``mirror_wet`` first
        columns (to the next quarter of G, see :data:`jsph.pairs.ROW_BLOCKS`).
      mirror_rows: [G] int32, the mirror point (0 … G-1) of each column of ``mirror``: those
        with fluid in reach in ascending order, then the others.
      mirror_wet: int32 scalar, the number of mirror points with fluid in reach.
      fluid_width, mirror_width: int32 scalars, the most senders any row of that table has
        now: slots from there on are empty in every row, and the pair pass skips them
        (the capacity has head-room for the flow to come, 25 % by default).
    """

    fluid: jnp.ndarray
    mirror: jnp.ndarray
    fluid_width: jnp.ndarray
    mirror_width: jnp.ndarray
    mirror_rows: jnp.ndarray
    mirror_wet: jnp.ndarray


@jax.tree_util.register_pytree_node_class
class CellList:
    """Dense neighbour tables (a :class:`CellTable`) built from senders sorted by cell.

    Rows are the fluid particles and the mirror points, entries the senders within
    ``cutoff + skin`` (fluid and ghosts for a fluid row, fluid for a mirror row), empty
    slots hold M, as in jax-md's ``Dense`` format. With cells at least ``cutoff + skin``
    wide and numbered row by row, the senders of the three cells left of, at and right of
    a point's cell are contiguous in cell order, so a point's candidates are three ranges
    of the sorted senders: no cell capacity, no per-cell padding. The build walks the
    ranges slot by slot, every row at once, and appends each sender in reach to its row.

    Attributes:
      idx: the :class:`CellTable`.
      reference_position: [M, 2] positions at the last build (box frame, m).
      did_buffer_overflow: True when some row had more senders than its table's capacity
        since the list was allocated: the results computed with it are wrong and the
        caller must allocate a larger list and redo them.
      rebuilds: number of builds since the list was allocated (int32; the allocation's own
        build counts 1).
      spec: static :class:`_CellGrid`.
    """

    def __init__(self, idx, reference_position, did_buffer_overflow, rebuilds, spec):
        self.idx = idx
        self.reference_position = reference_position
        self.did_buffer_overflow = did_buffer_overflow
        self.rebuilds = rebuilds
        self.spec = spec

    def tree_flatten(self):
        return (self.idx, self.reference_position, self.did_buffer_overflow, self.rebuilds), self.spec

    @classmethod
    def tree_unflatten(cls, spec, children):
        return cls(*children, spec)

    def update(self, x_box):
        """The list for box positions ``x_box``, rebuilt only when two points may have come
        nearer to each other than at the build by more than the skin
        (:func:`displacement_spread`): until then every pair within the cut-off is in it."""
        return jax.lax.cond(
            displacement_spread(x_box - self.reference_position) > self.spec.skin,
            lambda: _cell_build(self.spec, x_box, self.did_buffer_overflow, self.rebuilds),
            lambda: self,
        )


SPREAD_DIRECTIONS = 8  # directions over a half turn along which the displacements' width is taken


def displacement_spread(d):
    """An upper bound (m) on the largest relative displacement max_ij |d_i - d_j| of points
    displaced by ``d`` [M, 2] (m) since a list was built.

    A pair farther apart than ``cutoff + skin`` at the build comes within the cut-off only
    once its relative displacement exceeds the skin, so a list stays complete while this
    bound is at most the skin. The bound is the smaller of 2 max_i |d_i| (the usual "a point
    moved half the skin") and the widest extent of the displacements along
    :data:`SPREAD_DIRECTIONS` directions, divided by cos(π / 2K) (any d_i - d_j lies within
    π / 2K of one of the K directions or their opposites). Points that move together — a
    flow's bulk translation, a moving wall with the water beside it — keep the list as long
    as they keep their distances; a point that moves alone keeps it for a whole skin, not
    half of one.
    """
    k = SPREAD_DIRECTIONS
    angles = jnp.arange(k, dtype=d.dtype) * (jnp.pi / k)
    along = d @ jnp.stack([jnp.cos(angles), jnp.sin(angles)])  # [M, K]
    width = jnp.max(jnp.max(along, axis=0) - jnp.min(along, axis=0)) / math.cos(math.pi / (2 * k))
    return jnp.minimum(width, 2.0 * jnp.sqrt(jnp.max(jnp.sum(d * d, axis=-1))))


class _CellGrid(NamedTuple):
    """Static shape of a :class:`CellList` (hashable): cells, reach (m), capacities (slots)."""

    n_fluid: int
    n_ghosts: int
    shape: tuple[int, int]
    cell: tuple[float, float]
    radius: float
    skin: float
    capacity: int
    mirror_capacity: int


def _cells_of(grid: _CellGrid, x_box):
    nx, ny = grid.shape
    cx = jnp.clip(jnp.floor(x_box[:, 0] / grid.cell[0]).astype(jnp.int32), 0, nx - 1)
    cy = jnp.clip(jnp.floor(x_box[:, 1] / grid.cell[1]).astype(jnp.int32), 0, ny - 1)
    return cx, cy


def _candidate_ranges(grid: _CellGrid, x_box):
    """Sender order by cell, and each receiver's three candidate ranges [start, stop) in it."""
    n, g = grid.n_fluid, grid.n_ghosts
    nx, ny = grid.shape
    cx, cy = _cells_of(grid, x_box[: n + g])
    order = jnp.argsort(cy * nx + cx).astype(jnp.int32)
    cell_ids = (cy * nx + cx)[order]
    starts = jnp.searchsorted(cell_ids, jnp.arange(nx * ny + 1, dtype=jnp.int32)).astype(jnp.int32)
    recv = jnp.concatenate([x_box[:n], x_box[n + g :]])
    rx, ry = _cells_of(grid, recv)
    rows = ry[:, None] + jnp.arange(-1, 2, dtype=jnp.int32)[None, :]  # [R, 3]
    inside = (rows >= 0) & (rows < ny)
    rows = jnp.clip(rows, 0, ny - 1) * nx
    start = starts[rows + jnp.maximum(rx - 1, 0)[:, None]]
    stop = jnp.where(inside, starts[rows + jnp.minimum(rx + 2, nx)[:, None]], start)
    return order, recv, start, stop


def _fill(grid: _CellGrid, x_box, cap: int):
    """A slot-major table [cap, R] of every receiver row's senders in reach, and the number
    of senders each row has [R] (more than ``cap`` where the row did not fit).

    Receivers are the fluid rows, then the mirror rows. One loop iteration takes the s-th
    candidate of each of a row's three ranges, for every row at once; a sender in reach is
    written at its row's count, and a row that is full writes past the table, into a
    spare slot that is cut off. The loop runs as far as the widest range, found now.
    """
    n, g = grid.n_fluid, grid.n_ghosts
    m = n + 2 * g
    order, recv, start, stop = _candidate_ranges(grid, x_box)
    xs, ys = x_box[: n + g, 0][order], x_box[: n + g, 1][order]  # senders in cell order
    rx, ry = recv[:, 0], recv[:, 1]
    n_rows = recv.shape[0]
    recv_id = jnp.concatenate([jnp.arange(n, dtype=jnp.int32), jnp.arange(n + g, m, dtype=jnp.int32)])
    fluid_row = recv_id < n
    cols = jnp.arange(n_rows, dtype=jnp.int32)

    def append(s, carry):
        table, count = carry
        for k in range(3):
            at = start[:, k] + s
            pc = jnp.minimum(at, n + g - 1)
            dx, dy = xs[pc] - rx, ys[pc] - ry
            cand = order[pc]
            near = (at < stop[:, k]) & (dx * dx + dy * dy < grid.radius**2) & (cand != recv_id)
            near = near & (fluid_row | (cand < n))  # mirror rows read fluid senders only
            slot = jnp.where(near, jnp.minimum(count, cap), cap)
            table = table.at[slot, cols].set(cand, mode="promise_in_bounds")
            count = count + near.astype(jnp.int32)
        return table, count

    table = jnp.full((cap + 1, n_rows), m, dtype=jnp.int32)
    widest = jnp.max(stop - start)
    return jax.lax.fori_loop(0, widest, append, (table, jnp.zeros((n_rows,), jnp.int32)))


def _cell_build(grid: _CellGrid, x_box, overflow_before, rebuilds_before):
    n = grid.n_fluid
    table, count = _fill(grid, x_box, max(grid.capacity, grid.mirror_capacity))
    fluid_width, mirror_width = jnp.max(count[:n], initial=0), jnp.max(count[n:], initial=0)
    wet = count[n:] > 0  # a mirror point with no sender in reach now has none until the next build
    rows = jnp.argsort(~wet, stable=True).astype(jnp.int32)
    mirror = table[: grid.mirror_capacity, n:][:, rows]
    idx = CellTable(table[: grid.capacity, :n], mirror, fluid_width, mirror_width, rows, jnp.sum(wet, dtype=jnp.int32))
    overflow = (fluid_width > grid.capacity) | (mirror_width > grid.mirror_capacity)
    return CellList(idx, x_box, overflow_before | overflow, rebuilds_before + 1, grid)


@partial(jax.jit, static_argnums=0)
def _max_occupancy(grid: _CellGrid, x_box):
    """Most senders of a fluid row, and of a mirror row: counted with a table of no slots
    (every sender goes to the spare one), so counting costs no table."""
    _, count = _fill(grid, x_box, 0)
    n = grid.n_fluid
    return jnp.max(count[:n], initial=0), jnp.max(count[n:], initial=0)


_cell_build_jit = jax.jit(_cell_build, static_argnums=0)


class CellListFns(NamedTuple):
    """``allocate(x_box) -> CellList`` (outside jit), like jax-md's ``NeighborListFns``."""

    allocate: Callable


def cell_list_fns(spec: NeighbourSpec, n_fluid: int, n_ghosts: int) -> CellListFns:
    """Allocate function of a :class:`CellList` for the points of ``spec``'s box."""
    radius = spec.cutoff + spec.skin
    nx = max(1, int(spec.size[0] // radius))
    ny = max(1, int(spec.size[1] // radius))
    cell = (spec.size[0] / nx, spec.size[1] / ny)

    def allocate(x_box):
        x_box = jnp.asarray(x_box)
        grid = _CellGrid(n_fluid, n_ghosts, (nx, ny), cell, radius, spec.skin, 1, 1)
        fluid, mirror = (int(k) for k in _max_occupancy(grid, x_box))
        mult = spec.capacity_multiplier
        grid = grid._replace(capacity=max(1, math.ceil(fluid * mult)), mirror_capacity=max(1, math.ceil(mirror * mult)))
        return _cell_build_jit(grid, x_box, jnp.asarray(False), jnp.asarray(0, jnp.int32))

    return CellListFns(allocate)
