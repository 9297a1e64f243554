import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jsph.kernels import truncated_gaussian, wendland_c2


@pytest.mark.parametrize("make", [truncated_gaussian, wendland_c2])
def test_kernel_integrates_to_one(make):
    k = make()
    eps = 0.1
    h = eps / 40  # fine lattice
    n = int(np.ceil(k.support * eps / h)) + 2
    g = (np.arange(-n, n + 1)) * h
    xx, yy = np.meshgrid(g, g)
    r = jnp.asarray(np.sqrt(xx**2 + yy**2))
    total = float(jnp.sum(k.w(r, eps)) * h * h)
    assert abs(total - 1.0) < 1e-6


@pytest.mark.parametrize("make", [truncated_gaussian, wendland_c2])
def test_gradient_matches_autodiff(make):
    k = make()
    eps = 0.05
    r = jnp.linspace(0.01, 0.99, 37) * k.support * eps
    dw = jax.vmap(jax.grad(lambda rr: k.w(rr, eps)))(r)
    np.testing.assert_allclose(k.grad_factor(r, eps), -dw / r, rtol=1e-10, atol=1e-6 * float(jnp.max(jnp.abs(dw / r))))


def test_gaussian_vanishes_at_cut_off():
    k = truncated_gaussian()
    assert float(k.w(jnp.asarray(3.0 * 0.1), 0.1)) == 0.0
    # continuous at the cut-off: a millionth inside it, W is a millionth of W(0) at most
    assert float(k.w(jnp.asarray(2.999999 * 0.1), 0.1)) < 1e-6 * float(k.w(jnp.asarray(0.0), 0.1))


def test_gaussian_is_twice_continuously_differentiable_at_the_cut():
    """W, W' and W'' → 0 as r → 3ε from inside (the calibration's derivatives need a
    continuous force Jacobian). Checked against autodiff of the kernel just inside."""
    k = truncated_gaussian()
    eps = 0.1
    w = lambda r: k.w(r, eps)  # noqa: E731
    r = jnp.asarray(3.0 * eps * (1 - 1e-6))
    w0 = float(k.w(jnp.asarray(0.0), eps))
    d1, d2 = jax.grad(w)(r), jax.grad(jax.grad(w))(r)
    # a Taylor expansion about the cut: W ~ δ³, W' ~ δ², W'' ~ δ with δ = 3e-7 (relative)
    assert abs(float(w(r))) < 1e-15 * w0
    assert abs(float(d1)) * eps < 1e-10 * w0
    assert abs(float(d2)) * eps**2 < 1e-4 * w0  # the C¹ form has 4.4e-3 w0 here
