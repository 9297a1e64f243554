"""Linear moving least squares: the value at a point of a field sampled at scattered points.

Around a point x₀ the field is fitted as f ≈ b₀ + b₁ r_x + b₂ r_y, r = (x_j - x₀)/ε, by
weighted least squares with weights w_j = W(|x_j - x₀|) V_j. The fit is exact for a linear
field whatever the sampling, so a wall or a free surface that cuts the kernel's support does
not bias it (a Shepard average Σ w f / Σ w would be off by the field's gradient times the
offset of the weights' centroid). Its value at x₀ is b₀, the first row of A⁻¹ B with
A = Σ w p pᵀ and B = Σ w p fᵀ, p = [1, r_x, r_y].

The two functions split the work so that the caller does the summation over neighbours in
whatever layout it has (a neighbour list, a dense block): :func:`moment_terms` gives the
per-sample terms, the caller sums them over the samples of each point, and :func:`solve`
turns the sums into values.
"""

from __future__ import annotations

import jax.numpy as jnp

Array = jnp.ndarray


def moment_terms(w: Array, rx: Array, ry: Array, f: tuple) -> tuple:
    """Per-sample terms: a tuple of the 6 entries of w p pᵀ and the 3k of w p fᵀ, each shaped like ``w``.

    ``w``, ``rx``, ``ry``: [...] weights and scaled offsets; ``f``: a tuple of k sampled
    fields, each [...]. A tuple of arrays rather than one [..., 6 + 3k] array: summed slot by
    slot (:func:`jsph.pairs.pair_sum`) each term stays a vector, which on the CPU is twice as
    fast as accumulating a stacked array (``docs/performance.md``, commit d13aa75).
    """
    wx, wy = w * rx, w * ry
    mom = (w, wx, wy, wx * rx, wx * ry, wy * ry)
    return mom + tuple(w * q for q in f) + tuple(wx * q for q in f) + tuple(wy * q for q in f)


def solve(sums: Array, valid: Array) -> tuple[Array, Array]:
    """Values [M, k] at the points from the summed terms of :func:`moment_terms` (a tuple of
    6 + 3k arrays [M]).

    Where ``valid`` [M] is False or the fit is ill-conditioned (det A ≤ 10⁻³ (Σ w)³, too
    few or collinear samples), the Shepard average Σ w f / Σ w is returned instead, and 0
    where Σ w = 0. Returns (values, True where the linear fit was used).
    """
    k = (len(sums) - 6) // 3
    a00, a01, a02, a11, a12, a22 = sums[:6]
    b0, b1, b2 = (jnp.stack(sums[6 + q * k : 6 + (q + 1) * k], axis=-1) for q in range(3))
    c0 = a11 * a22 - a12 * a12
    c1 = a02 * a12 - a01 * a22
    c2 = a01 * a12 - a02 * a11
    det = a00 * c0 + a01 * c1 + a02 * c2
    good = valid & (a00 > 0) & (det > 1e-3 * a00**3)
    det_safe = jnp.where(good, det, 1.0)
    fit = (c0[:, None] * b0 + c1[:, None] * b1 + c2[:, None] * b2) / det_safe[:, None]
    shepard = b0 / jnp.where(a00 > 0, a00, 1.0)[:, None]
    return jnp.where(good[:, None], fit, shepard), good
