"""Pair sets: which (receiver i, sender j) pairs a sum runs over, and how it reduces.

Every SPH sum in jsph is written once, over the arrays of a :class:`Pairs`: ``i`` and
``j`` index the points, ``mask`` says which slots hold a real pair, and :func:`reduce`
sums pair values into per-receiver rows. Three layouts produce a :class:`Pairs`:

- *dense*: jax-md's ``Dense`` neighbour format, ``[rows, K]`` slots, reduced along K;
- *sparse*: jax-md's ``Sparse`` format, ``[P]`` pairs, reduced with ``segment_sum``;
- *all pairs*: every receiver with every sender, ``[rows, M]`` (an O(N²) oracle).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from jsph.kernels import Kernel

Array = jnp.ndarray


class Pairs(NamedTuple):
    """Index arrays of a set of pairs.

    Attributes:
      i: receiver point index, shape ``S`` (``[rows, K]`` dense, ``[P]`` sparse).
      j: sender point index, shape ``S``.
      row: receiver row of each pair in the reduced output, shape ``S``.
      mask: True where the slot holds a real pair, shape ``S``.
      n_rows: number of receiver rows (static).
      dense: True when the pair axis is the last axis of ``[rows, K]`` (static).
    """

    i: Array
    j: Array
    row: Array
    mask: Array
    n_rows: int
    dense: bool


def reduce(pairs: Pairs, values: Array) -> Array:
    """Sums pair ``values`` (shape ``S + trailing``) into ``[n_rows, *trailing]``.

    Masked slots must already hold zeros (see :class:`PairGeometry`, whose kernel values
    vanish on them).
    """
    if pairs.dense:
        return jnp.sum(values, axis=1)
    return jax.ops.segment_sum(values, pairs.row, num_segments=pairs.n_rows)


def dense_pairs(idx: Array, row_start: int, row_stop: int, n_senders: int) -> Pairs:
    """Pairs of the receivers ``row_start:row_stop`` of a dense ``[M, K]`` neighbour table.

    Only senders with index below ``n_senders`` count; jax-md's empty slots hold M.
    """
    j = idx[row_start:row_stop]
    rows = jnp.arange(row_stop - row_start)[:, None]
    i = jnp.broadcast_to(rows + row_start, j.shape)
    return Pairs(i, j, jnp.broadcast_to(rows, j.shape), j < n_senders, row_stop - row_start, True)


def sparse_pairs(idx: Array, row_start: int, row_stop: int, n_senders: int) -> Pairs:
    """Pairs of the receivers ``row_start:row_stop`` of a sparse ``[2, P]`` neighbour list.

    jax-md stores a sparse pair as (neighbour, row): ``idx[1]`` is the row of the dense
    candidate table the pair came from (our receiver), ``idx[0]`` its neighbour.
    """
    j, i = idx[0], idx[1]
    mask = (i >= row_start) & (i < row_stop) & (j < n_senders)
    row = jnp.clip(i - row_start, 0, row_stop - row_start - 1)
    return Pairs(i, j, row, mask, row_stop - row_start, False)


def all_pairs(row_start: int, row_stop: int, n_senders: int) -> Pairs:
    """Every receiver of ``row_start:row_stop`` with every sender below ``n_senders``."""
    rows = jnp.arange(row_stop - row_start)[:, None]
    i = jnp.broadcast_to(rows + row_start, (row_stop - row_start, n_senders))
    j = jnp.broadcast_to(jnp.arange(n_senders)[None, :], i.shape)
    return Pairs(i, j, jnp.broadcast_to(rows, i.shape), i != j, row_stop - row_start, True)


class PairGeometry(NamedTuple):
    """Geometry and kernel of every pair, zero on masked slots and beyond the support.

    Attributes:
      pairs: the pair set.
      xij: x_j - x_i (m), shape ``S + (2,)``.
      r: |x_ij| (m), shape ``S``.
      w: W(r) (1/m²), shape ``S``.
      grad_w: ∇_i W_ij (1/m³), shape ``S + (2,)``.
      active: float 1.0 on real pairs inside the support, else 0.0, shape ``S``.
    """

    pairs: Pairs
    xij: Array
    r: Array
    w: Array
    grad_w: Array
    active: Array


def pair_geometry(pairs: Pairs, x: Array, kernel: Kernel, eps: Array, *, coincident: bool = False) -> PairGeometry:
    """Computes the pair geometry of ``pairs`` from point positions ``x`` [M, 2] (m).

    A pair of points at the same place (r = 0) is left out unless ``coincident``: a
    mirror point that sits on a fluid particle must see it (its W(0) weight), while two
    fluid particles on top of each other have no direction n_ij. ``r`` is 1 on masked slots.
    """
    xij = x[pairs.j] - x[pairs.i]
    r2 = jnp.sum(xij**2, axis=-1)
    active = pairs.mask & (r2 < (kernel.support * eps) ** 2)
    if not coincident:
        active = active & (r2 > 0.0)
    positive = active & (r2 > 0.0)
    r = jnp.where(positive, jnp.sqrt(jnp.where(positive, r2, 1.0)), jnp.where(active, 0.0, 1.0))
    on = active.astype(x.dtype)
    w = kernel.w(r, eps) * on
    grad_w = (kernel.grad_factor(r, eps) * on)[..., None] * xij
    return PairGeometry(pairs, xij, r, w, grad_w, on)


def gather_i(geom: PairGeometry, values: Array) -> Array:
    """Values of the receiver of each pair."""
    return values[geom.pairs.i]


def gather_j(geom: PairGeometry, values: Array) -> Array:
    """Values of the sender of each pair."""
    return values[geom.pairs.j]
