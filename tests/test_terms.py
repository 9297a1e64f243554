"""Every neighbour-list term equals its all-pairs oracle (jsph.oracle), dense and sparse."""

import jax.numpy as jnp
import numpy as np
import pytest
from helpers import allocate, perturbed_tank

from jsph import oracle, solver, terms
from jsph.neighbours import pairs_of
from jsph.pairs import pair_geometry


def _setup(fmt):
    s = perturbed_tank(fmt)
    nbrs = allocate(s)
    m = s.model
    f, x_all = solver.fields(m, 0.0, s.state, s.params, nbrs.idx)
    n, g = m.n_fluid, m.n_ghosts
    geom = pair_geometry(pairs_of(m.neighbours, nbrs.idx, 0, n, n + g), x_all, m.kernel, s.params.physics.eps)
    return s, f, geom


@pytest.mark.parametrize("fmt", ["dense", "sparse"])
def test_terms_match_all_pairs(fmt):
    s, f, geom = _setup(fmt)
    m, ph = s.model, s.params.physics
    n = m.n_fluid
    k, eps = m.kernel, ph.eps
    xi, xj = f.x[:n], f.x
    assert m.n_ghosts > 0
    assert float(jnp.sum(f.vol[n:])) > 0.5 * m.n_ghosts * s.dx**2 * 0.5  # many ghosts are wet

    got = terms.Continuity()(geom, f, ph).drho
    want = oracle.continuity(k, eps, xi, f.u[:n], f.rho[:n], xj, f.u, f.vol)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * float(jnp.max(jnp.abs(want))))

    for hydro in (True, False):
        got = terms.RusanovDiffusion(hydro)(geom, f, ph).drho
        want = oracle.rusanov(
            k, eps, xi, f.rho[:n], f.c[:n], xj, f.rho, f.c, f.vol,
            rho0=ph.rho0, c0=ph.c0, g=ph.g if hydro else None, level=ph.level,
        )  # fmt: skip
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * float(jnp.max(jnp.abs(want))))

    grad = oracle.density_gradient(k, eps, xi, f.rho[:n], xj, f.rho, f.vol)
    np.testing.assert_allclose(terms.renormalised_density_gradient(geom, f), grad, rtol=1e-8, atol=1e-6)
    got = terms.DeltaSPHDiffusion()(geom, f, ph).drho
    want = oracle.delta_sph(k, eps, xi, f.rho[:n], grad, xj, f.rho, grad, f.vol, ph.delta, ph.c0)
    np.testing.assert_allclose(got, want, rtol=1e-8, atol=1e-8 * float(jnp.max(jnp.abs(want))))

    got = terms.PressureForce()(geom, f, ph).du
    want = oracle.pressure_force(k, eps, xi, f.p[:n], f.rho[:n], xj, f.p, f.vol)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * float(jnp.max(jnp.abs(want))))

    got = terms.ArtificialViscosity()(geom, f, ph).du
    want = oracle.viscosity(k, eps, xi, f.u[:n], f.rho[:n], xj, f.u, f.vol, ph.alpha, ph.c0, ph.rho0)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * float(jnp.max(jnp.abs(want))))

    np.testing.assert_allclose(terms.Gravity()(geom, f, ph).du, np.tile([0.0, -9.81], (n, 1)))


def test_dense_and_sparse_rhs_agree():
    rates = []
    for fmt in ("dense", "sparse"):
        s = perturbed_tank(fmt)
        nbrs = allocate(s)
        rates.append(solver.rhs(s.model, 0.0, s.state, (s.params, nbrs.idx)))
    np.testing.assert_allclose(rates[0].u, rates[1].u, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(rates[0].rho, rates[1].rho, rtol=1e-10, atol=1e-8)


def test_a_term_left_out_is_not_in_the_step():
    s = perturbed_tank(diffusion="none")
    names = [t.__class__.__name__ for t in s.model.terms]
    assert "RusanovDiffusion" not in names and "DeltaSPHDiffusion" not in names
    s2 = perturbed_tank(viscosity=True)
    assert "ArtificialViscosity" in [t.__class__.__name__ for t in s2.model.terms]
