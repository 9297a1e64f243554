"""jsph.mls: the linear fit is exact for a linear field whatever the sampling, and falls back
to the Shepard average where the samples cannot carry a plane."""

import jax.numpy as jnp
import numpy as np

from jsph import mls
from jsph.kernels import truncated_gaussian


def _fit(x0, xs, fields, eps=0.1, valid=True):
    kernel = truncated_gaussian()
    d = xs - x0
    r = np.hypot(d[:, 0], d[:, 1])
    w = np.asarray(kernel.w(jnp.asarray(r), eps)) * 0.01  # V_j = δx²
    terms = mls.moment_terms(jnp.asarray(w), jnp.asarray(d[:, 0] / eps), jnp.asarray(d[:, 1] / eps), fields)
    sums = tuple(jnp.sum(t)[None] for t in terms)
    return mls.solve(sums, jnp.asarray([valid]))


def test_linear_field_is_exact_on_one_side_of_a_wall():
    """Samples only above y = 0 (a wall cuts the support) of f = 3 + 2x - 5y: the fit at the
    wall point gives f there exactly, where the Shepard average is off by the gradient."""
    rng = np.random.default_rng(0)
    xs = np.stack([rng.uniform(-0.25, 0.25, 200), rng.uniform(0.0, 0.25, 200)], axis=1)
    x0 = np.array([0.01, 0.0])
    f = 3.0 + 2.0 * xs[:, 0] - 5.0 * xs[:, 1]
    g = 7.0 * xs[:, 1]  # a second field at once (hydrostatic-like: linear in depth)
    values, good = _fit(x0, xs, (jnp.asarray(f), jnp.asarray(g)))
    assert bool(good[0])
    np.testing.assert_allclose(np.asarray(values[0]), [3.0 + 2.0 * 0.01, 0.0], rtol=0, atol=1e-10)
    kernel_avg = _fit(x0, xs, (jnp.asarray(f), jnp.asarray(g)), valid=False)[0]
    assert abs(float(kernel_avg[0, 0]) - 3.02) > 0.05  # Shepard: biased by the one-sided samples


def test_collinear_samples_fall_back_to_the_shepard_average():
    xs = np.stack([np.linspace(-0.2, 0.2, 21), np.zeros(21)], axis=1)
    f = 1.0 + xs[:, 0]
    values, good = _fit(np.array([0.0, 0.05]), xs, (jnp.asarray(f),))
    assert not bool(good[0])
    np.testing.assert_allclose(float(values[0, 0]), 1.0, atol=1e-12)  # symmetric samples: their mean
    none, _ = _fit(np.array([5.0, 5.0]), xs, (jnp.asarray(f),))  # no sample in reach
    assert float(none[0, 0]) == 0.0
