"""Pair sets and the one loop that sums over them.

Every SPH sum in jsph is a :func:`pair_sum`: for each receiver row, Σ_j fn(pair i–j), where
``fn`` sees a :class:`PairView` (the pair's geometry, kernel values and the named values of
both of its points) and returns any pytree of per-pair arrays. ``i`` and ``j`` of a
:class:`Pairs` index the points, ``mask`` says which slots hold a real pair. Three layouts
produce a :class:`Pairs`:

- *dense*: a ``[rows, K]`` table (jax-md's ``Dense`` format, or jsph's cell list), summed
  column by column: one ``lax.scan`` step handles the k-th slot of every row at once, so
  every intermediate is a ``[rows]`` vector that stays in cache and the gathered sender
  values are never stored as ``[rows, K]`` arrays (on the CPU this is 6–7× faster than
  forming the ``[rows, K]`` arrays and reducing them, see ``docs/performance.md``);
- *sparse*: jax-md's ``Sparse`` format, ``[P]`` pairs, reduced with ``segment_sum``;
- *all pairs*: every receiver with every sender (a dense table; an O(N²) check).

A dense table's rows may be split over several devices (``Pairs.devices``): each sums its
share of the rows, reading every sender, and the sums are gathered back on all of them
(:func:`split_rows`). On the CPU this is how a pass uses more than one core: XLA runs the
column loop over a few ten thousand rows on one core, and one host device per core (see
:mod:`jsph`) gives each core its share (``docs/performance.md``, commit 096101e).

Positions and fields are passed as dictionaries of 1-D arrays (``"x"``, ``"y"`` and any
others): a structure of arrays, so a pair's values are scalar gathers and a dot product is
two multiplies, never a reduction over a length-2 axis.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from typing import Any, NamedTuple, Optional

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import Mesh, NamedSharding
from jax.sharding import PartitionSpec as P

from jsph.kernels import Kernel

Array = jnp.ndarray

# Slots of the dense table handled per scan iteration. Measured on the 10⁵-particle block
# (pair terms, 2-core Xeon): unroll 1: 77–102 ms, 2: 142 ms, 3: 111–114 ms, 6: 108 ms.
DENSE_UNROLL = 1

# A table whose first rows alone have pairs (the mirror points with fluid in reach, see
# jsph.neighbours.CellTable) is summed over the first 1/4, 2/4, 3/4 or all of its rows; a
# table of fewer than ROW_BLOCKS × MIN_BLOCK_ROWS rows in fewer blocks, of at least
# MIN_BLOCK_ROWS rows each: each block is compiled apart, and on a small table (a test's,
# a short calibration flume's) the blocks cost compilation and save no time.
ROW_BLOCKS = 4
MIN_BLOCK_ROWS = 512


class Pairs(NamedTuple):
    """Index arrays of a set of pairs.

    Attributes:
      i: receiver point index, shape ``S`` (``[rows, K]`` dense, ``[P]`` sparse).
      j: sender point index, shape ``S``.
      row: receiver row of each pair in the reduced output, shape ``S``.
      mask: True where the slot holds a real pair, shape ``S``.
      n_rows: number of receiver rows (static).
      dense: True when the pair axis is the last axis of ``[rows, K]`` (static).
      n_senders: senders have indices below it; in a dense table a slot holds a pair
        exactly when ``j < n_senders`` (static).
      width: for a dense table, None or an int32 scalar: slots from ``width`` on are empty
        in every row, and :func:`pair_sum` skips them.
      rows: for a dense table, None (row r is receiver r of the block) or ``[rows]`` int32,
        a permutation: row r belongs to receiver ``rows[r]`` of the block. See
        :func:`sorted_pairs`.
      used: None, or an int32 scalar: rows from ``used`` on have no pairs, and
        :func:`pair_sum` leaves out all but a few of them.
      devices: a dense table's rows are summed split over the first ``devices`` of
        ``jax.local_devices()`` (static; 1: on the default device, see :func:`split_rows`).
    """

    i: Array
    j: Array
    row: Array
    mask: Array
    n_rows: int
    dense: bool
    n_senders: int
    width: Optional[Array] = None
    rows: Optional[Array] = None
    used: Optional[Array] = None
    devices: int = 1


def cpu_row_devices() -> int:
    """How many devices a pass splits its rows over by default: every device when JAX's
    default backend is the CPU (one per core, see :mod:`jsph`), else 1 (a GPU's pass
    already fills it)."""
    return len(jax.local_devices()) if jax.default_backend() == "cpu" else 1


def dense_pairs(
    idx: Array,
    row_start: int,
    row_stop: int,
    n_senders: int,
    first_row: int = 0,
    width: Optional[Array] = None,
    devices: int = 1,
) -> Pairs:
    """Pairs of the receivers ``row_start:row_stop`` of a dense ``[rows, K]`` neighbour table
    whose row 0 is point ``first_row``; ``width``, ``devices``: see :class:`Pairs`.

    Only senders with index below ``n_senders`` count; jax-md's empty slots hold M.
    """
    j = idx[row_start - first_row : row_stop - first_row]
    rows = jnp.arange(row_stop - row_start)[:, None]
    i = jnp.broadcast_to(rows + row_start, j.shape)
    n = row_stop - row_start
    return Pairs(i, j, jnp.broadcast_to(rows, j.shape), j < n_senders, n, True, n_senders, width, devices=devices)


def sorted_pairs(
    idx: Array, rows: Array, used: Array, first_row: int, n_senders: int, width: Optional[Array] = None
) -> Pairs:
    """Pairs of a dense ``[R, K]`` table whose row r belongs to receiver ``rows[r]`` of the
    block that starts at point ``first_row`` (``rows`` a permutation), and whose rows from
    ``used`` on are empty.

    :func:`pair_sum` returns the sums in the table's row order; the caller puts them back
    in the block's (``.at[rows].set``). ``width``: see :class:`Pairs`. Its rows stay on one
    device: the mirror points' pass is too short to gain from a split (``docs/performance.md``).
    """
    i = jnp.broadcast_to(rows[:, None] + first_row, idx.shape)
    row = jnp.broadcast_to(jnp.arange(idx.shape[0])[:, None], idx.shape)
    return Pairs(i, idx, row, idx < n_senders, idx.shape[0], True, n_senders, width, rows, used)


def sparse_pairs(idx: Array, row_start: int, row_stop: int, n_senders: int) -> Pairs:
    """Pairs of the receivers ``row_start:row_stop`` of a sparse ``[2, P]`` neighbour list.

    jax-md stores a sparse pair as (neighbour, row): ``idx[1]`` is the row of the dense
    candidate table the pair came from (our receiver), ``idx[0]`` its neighbour.
    """
    j, i = idx[0], idx[1]
    mask = (i >= row_start) & (i < row_stop) & (j < n_senders)
    row = jnp.clip(i - row_start, 0, row_stop - row_start - 1)
    return Pairs(i, j, row, mask, row_stop - row_start, False, n_senders)


def all_pairs(row_start: int, row_stop: int, n_senders: int) -> Pairs:
    """Every receiver of ``row_start:row_stop`` with every sender below ``n_senders``
    (a dense table whose slot of the receiver itself is empty)."""
    rows = jnp.arange(row_stop - row_start)[:, None]
    i = jnp.broadcast_to(rows + row_start, (row_stop - row_start, n_senders))
    j = jnp.where(i == jnp.arange(n_senders)[None, :], n_senders, jnp.arange(n_senders)[None, :])
    return Pairs(i, j, jnp.broadcast_to(rows, i.shape), j < n_senders, row_stop - row_start, True, n_senders)


class PairView(NamedTuple):
    """One batch of pairs as a pair function sees it; every array has the batch's shape S.

    Attributes:
      dx, dy: components of x_ij = x_j - x_i (m).
      r: |x_ij| (m); 1 on inactive slots, so that dividing by it is safe.
      w: W(r) (1/m²), zero on inactive slots.
      grad: F(r) with ∇_i W_ij = F(r) x_ij (1/m⁴), zero on inactive slots.
      active: 1.0 on real pairs inside the support, else 0.0.
      i: the receivers' values, a dict of arrays named as the ``receivers`` of :func:`pair_sum`.
      j: the senders' values, likewise.
    """

    dx: Array
    dy: Array
    r: Array
    w: Array
    grad: Array
    active: Array
    i: dict
    j: dict


def pair_view(
    mask: Array, receivers: dict, senders: dict, j: Array, kernel: Kernel, eps: Array, coincident: bool
) -> PairView:
    """The :class:`PairView` of slots whose receivers' values are ``receivers`` (already
    aligned with the slots) and whose senders are ``j`` (indices into ``senders``)."""
    jj = jnp.where(mask, j, 0)
    vj = {k: v[jj] for k, v in senders.items()}
    dx = vj["x"] - receivers["x"]
    dy = vj["y"] - receivers["y"]
    r2 = dx * dx + dy * dy
    active = mask & (r2 < (kernel.support * eps) ** 2)
    if not coincident:
        active = active & (r2 > 0.0)
    positive = active & (r2 > 0.0)
    on = active.astype(dx.dtype)
    r = jnp.where(positive, jnp.sqrt(jnp.where(positive, r2, 1.0)), 1.0 - on)  # r = 1 (not 0) on empty slots
    return PairView(dx, dy, r, kernel.w(r, eps) * on, kernel.grad_factor(r, eps) * on, on, receivers, vj)


def pair_sum(
    pairs: Pairs,
    receivers: dict,
    senders: dict,
    kernel: Kernel,
    eps: Array,
    fn: Callable[[PairView], Any],
    *,
    coincident: bool = False,
) -> Any:
    """Σ over each receiver's pairs of ``fn(view)``: a pytree of ``[n_rows, ...]`` sums.

    Args:
      pairs: the pair set (its rows are the receivers, in order).
      receivers: dict of ``[n_rows]`` arrays, at least ``"x"`` and ``"y"`` (m).
      senders: dict of ``[M]`` arrays indexed by ``pairs.j``, at least ``"x"`` and ``"y"``.
      kernel, eps: the smoothing kernel and length (m).
      fn: ``fn(PairView) -> pytree`` of arrays shaped like the view's (leading) batch shape;
        a pair outside the support must contribute zero (every kernel value in the view is
        zero there; a term that divides by ``r`` is safe, ``r`` is 1 there).
      coincident: keep pairs at zero distance (a mirror point on a fluid particle must see
        its W(0)); two fluid particles on top of each other have no direction and are left out.
    """
    if not pairs.dense:
        rec = {k: v[pairs.row] for k, v in receivers.items()}
        out = fn(pair_view(pairs.mask, rec, senders, pairs.j, kernel, eps, coincident))
        return jax.tree_util.tree_map(lambda a: jax.ops.segment_sum(a, pairs.row, num_segments=pairs.n_rows), out)

    def table_sum(rec: dict, table: Array, snd: dict):  # the sums of the rows of `table` ([rows, K])
        def view(j):
            return pair_view(j < pairs.n_senders, rec, snd, j, kernel, eps, coincident)

        def add(carry, j):
            return jax.tree_util.tree_map(jnp.add, carry, fn(view(j)))

        def column(carry, kj):
            k, j = kj
            if pairs.width is None:
                return add(carry, j), None
            return jax.lax.cond(k < pairs.width, add, lambda c, _: c, carry, j), None

        shapes = jax.eval_shape(lambda: fn(view(table[:, 0])))
        zeros = jax.tree_util.tree_map(lambda s: jnp.zeros(s.shape, s.dtype), shapes)
        slots = jnp.arange(table.shape[1], dtype=jnp.int32)
        total, _ = jax.lax.scan(column, zeros, (slots, table.T), unroll=DENSE_UNROLL)
        return total

    def rows_sum(n: int):  # the sums of the table's first n rows
        rec = {k: v[:n] for k, v in receivers.items()}
        if pairs.devices == 1:
            return table_sum(rec, pairs.j[:n], senders)
        fill = (0, pairs.n_senders)  # padding rows: zero values, empty slots
        return split_rows(lambda r, snd: table_sum(*r, snd), (rec, pairs.j[:n]), senders, pairs.devices, fill=fill)

    blocks = min(ROW_BLOCKS, pairs.n_rows // MIN_BLOCK_ROWS)
    if pairs.used is None or blocks <= 1:
        return rows_sum(pairs.n_rows)
    # Only the first `used` rows have pairs: sum the smallest of `blocks` static row counts
    # that holds them, and give the rows past it zero.
    sizes = sorted({max(1, math.ceil(pairs.n_rows * q / blocks)) for q in range(1, blocks + 1)})

    def padded(n):
        pad = pairs.n_rows - n
        return jax.tree_util.tree_map(lambda a: jnp.pad(a, [(0, pad)] + [(0, 0)] * (a.ndim - 1)), rows_sum(n))

    which = jnp.searchsorted(jnp.asarray(sizes, jnp.int32), pairs.used.astype(jnp.int32))
    return jax.lax.switch(jnp.minimum(which, len(sizes) - 1), [partial(padded, n) for n in sizes])


def row_mesh(devices: int) -> Mesh:
    """The one-axis mesh (axis ``"rows"``) of this process's first ``devices`` devices (in an
    ensemble over processes, :mod:`jsph.ensemble`, each member splits its rows over its own)."""
    return Mesh(np.asarray(jax.local_devices()[:devices]), ("rows",))


def replicated(devices: int) -> Optional[NamedSharding]:
    """Every array whole on each of the first ``devices`` devices (None for one device): the
    layout :func:`split_rows` takes and gives, for a jit around it to declare."""
    return None if devices == 1 else NamedSharding(row_mesh(devices), P())


def split_rows(fn: Callable, rows: Any, shared: Any, devices: int, *, fill: Any = 0) -> Any:
    """``fn(rows, shared)`` computed on the first ``devices`` of ``jax.local_devices()``, each
    device its share of the rows, the results gathered back.

    Args:
      fn: ``fn(rows, shared) -> pytree`` of arrays with one entry per row along their
        leading axis; row r's entry depends on row r of ``rows`` alone.
      rows: pytree of arrays, rows along the leading axis (R of them).
      shared: pytree every device reads whole.
      devices: how many devices share the rows.
      fill: value of the padding rows (a pytree prefix of ``rows``): the rows are padded to
        a multiple of ``devices`` with rows whose results are cut off again.

    Everything goes in and comes out replicated (every device holds all of it), so nothing
    around the call is partitioned: each device takes its share by its own index. Forward
    and reverse mode differentiate through it (an all-gather's transpose is a reduce-scatter).
    """
    n = jax.tree_util.tree_leaves(rows)[0].shape[0]
    share = -(-n // devices)

    def pad(value, subtree):
        def one(a):
            return jnp.pad(a, [(0, share * devices - n)] + [(0, 0)] * (a.ndim - 1), constant_values=value)

        return jax.tree_util.tree_map(one, subtree)

    def local(rows, shared):
        start = jax.lax.axis_index("rows") * share
        out = fn(jax.tree_util.tree_map(lambda a: jax.lax.dynamic_slice_in_dim(a, start, share), rows), shared)
        return jax.tree_util.tree_map(lambda a: jax.lax.all_gather(a, "rows", tiled=True), out)

    split = jax.shard_map(local, mesh=row_mesh(devices), in_specs=P(), out_specs=P(), check_vma=False)
    out = split(jax.tree_util.tree_map(pad, fill, rows), shared)
    return jax.tree_util.tree_map(lambda a: a[:n], out)
