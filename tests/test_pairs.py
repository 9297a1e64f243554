"""jsph.pairs: every pair set's sum equals a direct double loop over the points."""

import jax.numpy as jnp
import numpy as np
import pytest

from jsph.kernels import truncated_gaussian
from jsph.pairs import all_pairs, dense_pairs, pair_sum, sorted_pairs, sparse_pairs

EPS = 0.12


def _points(n=40, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(0, 1, (n, 2))


def _loop_sums(x, kernel, eps):
    """Σ_j W(|x_j - x_i|) and Σ_j F(r) (x_j - x_i)_x by a Python double loop (i ≠ j)."""
    w = np.zeros(len(x))
    gx = np.zeros(len(x))
    for i in range(len(x)):
        for j in range(len(x)):
            if i == j:
                continue
            d = x[j] - x[i]
            r = float(np.hypot(*d))
            if r < kernel.support * eps:
                w[i] += float(kernel.w(jnp.asarray(r), eps))
                gx[i] += float(kernel.grad_factor(jnp.asarray(r), eps)) * d[0]
    return w, gx


def _fields(x):
    return {"x": jnp.asarray(x[:, 0]), "y": jnp.asarray(x[:, 1])}


def _sum(pairs, x, kernel):
    f = _fields(x)
    return pair_sum(pairs, f, f, kernel, EPS, lambda v: (v.w, v.grad * v.dx))


def _table(x):
    """A dense [N, N] candidate table: each row lists every other point, empty slots hold N."""
    n = len(x)
    j = np.tile(np.arange(n), (n, 1))
    return np.where(j == np.arange(n)[:, None], n, j)


@pytest.mark.parametrize("layout", ["all", "dense", "sorted", "sparse"])
def test_pair_sum_equals_a_double_loop(layout):
    x = _points()
    n = len(x)
    kernel = truncated_gaussian()
    want_w, want_g = _loop_sums(x, kernel, EPS)
    table = _table(x)
    if layout == "all":
        pairs = all_pairs(0, n, n)
    elif layout == "dense":
        pairs = dense_pairs(jnp.asarray(table), 0, n, n)
    elif layout == "sorted":  # rows in a permuted order: the sums come back in the table's order
        perm = np.random.default_rng(3).permutation(n)
        pairs = sorted_pairs(jnp.asarray(table[perm]), jnp.asarray(perm), None, 0, n)
    else:
        i, j = np.nonzero(table < n)
        pairs = sparse_pairs(jnp.asarray(np.stack([table[i, j], i])), 0, n, n)
    if layout == "sorted":  # the receivers in the table's row order; row r of the sums is point perm[r]
        f = _fields(x)
        w, g = pair_sum(pairs, {k: v[perm] for k, v in f.items()}, f, kernel, EPS, lambda v: (v.w, v.grad * v.dx))
        w, g = np.asarray(w)[np.argsort(perm)], np.asarray(g)[np.argsort(perm)]
    else:
        w, g = _sum(pairs, x, kernel)
    np.testing.assert_allclose(np.asarray(w), want_w, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.asarray(g), want_g, rtol=1e-12, atol=1e-9)
    assert np.all(want_w > 0)  # every point has neighbours: the test compares real sums


def test_pairs_outside_the_support_and_coincident_points_add_nothing():
    """Two points on top of each other are no pair (no direction) unless ``coincident``;
    a point beyond the support adds zero."""
    x = np.array([[0.0, 0.0], [0.0, 0.0], [10.0, 0.0]])
    kernel = truncated_gaussian()
    pairs = all_pairs(0, 3, 3)
    f = _fields(x)
    w = np.asarray(pair_sum(pairs, f, f, kernel, EPS, lambda v: v.w))
    assert np.all(w == 0.0)
    w0 = np.asarray(pair_sum(pairs, f, f, kernel, EPS, lambda v: v.w, coincident=True))
    np.testing.assert_allclose(w0[:2], float(kernel.w(jnp.asarray(0.0), EPS)), rtol=1e-14)
    assert w0[2] == 0.0
