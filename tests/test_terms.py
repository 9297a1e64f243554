"""Every neighbour-list term equals its all-pairs oracle (jsph.oracle), dense and sparse."""

import jax.numpy as jnp
import numpy as np
import pytest
from helpers import allocate, perturbed_tank

from jsph import oracle, scenes, solver, terms
from jsph.neighbours import pairs_of
from jsph.pairs import all_pairs, pair_sum


def _setup(fmt):
    s = perturbed_tank(fmt)
    nbrs = allocate(s)
    m = s.model
    f, _ = solver.fields(m, 0.0, s.state, s.params, nbrs.idx)
    n, g = m.n_fluid, m.n_ghosts
    return s, f, pairs_of(m.neighbours, nbrs.idx, 0, n, n + g)


def _rates(term, s, f, pairs):
    return terms.sum_rates((term,), pairs, f, s.params.physics, s.model.kernel)


@pytest.mark.parametrize("fmt", ["dense", "sparse"])
def test_terms_match_all_pairs(fmt):
    s, f, pairs = _setup(fmt)
    m, ph = s.model, s.params.physics
    n = m.n_fluid
    k, eps = m.kernel, ph.eps
    xi, xj = f.x[:n], f.x
    assert m.n_ghosts > 0
    assert float(jnp.sum(f.vol[n:])) > 0.5 * m.n_ghosts * s.dx**2 * 0.5  # many ghosts are wet

    got = _rates(terms.Continuity(), s, f, pairs).drho
    want = oracle.continuity(k, eps, xi, f.u[:n], f.rho[:n], xj, f.u, f.vol)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * float(jnp.max(jnp.abs(want))))

    for hydro, beta in ((True, 1.0), (False, 1.0), (True, 0.3)):
        got = terms.sum_rates((terms.RusanovDiffusion(hydro),), pairs, f, ph._replace(beta=beta), k).drho
        want = oracle.rusanov(
            k, eps, xi, f.rho[:n], f.c[:n], xj, f.rho, f.c, f.vol,
            rho0=ph.rho0, c0=ph.c0, g=ph.g if hydro else None, level=ph.level, beta=beta,
        )  # fmt: skip
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * float(jnp.max(jnp.abs(want))))

    grad = oracle.density_gradient(k, eps, xi, f.rho[:n], xj, f.rho, f.vol)
    points = terms.point_values(f)
    receivers = {key: a[:n] for key, a in points.items()}
    got = terms.renormalised_density_gradient(lambda fn: pair_sum(pairs, receivers, points, k, eps, fn), points)
    np.testing.assert_allclose(jnp.stack(got, axis=-1), grad, rtol=1e-8, atol=1e-6)
    got = _rates(terms.DeltaSPHDiffusion(), s, f, pairs).drho
    want = oracle.delta_sph(k, eps, xi, f.rho[:n], grad, xj, f.rho, grad, f.vol, ph.delta, ph.c0)
    np.testing.assert_allclose(got, want, rtol=1e-8, atol=1e-8 * float(jnp.max(jnp.abs(want))))

    got = _rates(terms.PressureForce(), s, f, pairs).du
    want = oracle.pressure_force(k, eps, xi, f.p[:n], f.rho[:n], xj, f.p, f.vol)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * float(jnp.max(jnp.abs(want))))

    got = _rates(terms.ArtificialViscosity(), s, f, pairs).du
    want = oracle.viscosity(k, eps, xi, f.u[:n], f.rho[:n], xj, f.u, f.vol, ph.alpha, ph.c0, ph.rho0)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * float(jnp.max(jnp.abs(want))))

    np.testing.assert_allclose(_rates(terms.Gravity(), s, f, pairs).du, np.tile([0.0, -9.81], (n, 1)))

    got = _rates(terms.Shifting(1.0 / 1.33, k), s, f, pairs).shift
    want = oracle.shifting(k, eps, xi, f.u[:n], xj, f.vol, ph.shift, float(eps) / 1.33)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9 * float(jnp.max(jnp.abs(want))))
    # with the ALE terms: the same shift, and the fields' gradients along it as rates
    ale = _rates(terms.Shifting(1.0 / 1.33, k, ale=True), s, f, pairs)
    np.testing.assert_allclose(ale.shift, want, rtol=1e-10, atol=1e-9 * float(jnp.max(jnp.abs(want))))
    drho = jnp.sum(oracle.gradient(k, eps, xi, f.rho[:n], xj, f.rho, f.vol) * want, axis=1)
    np.testing.assert_allclose(ale.drho, drho, rtol=1e-8, atol=1e-8 * float(jnp.max(jnp.abs(drho))))
    du = jnp.stack(
        [jnp.sum(oracle.gradient(k, eps, xi, f.u[:n, c], xj, f.u[:, c], f.vol) * want, 1) for c in (0, 1)], -1
    )
    np.testing.assert_allclose(ale.du, du, rtol=1e-8, atol=1e-8 * float(jnp.max(jnp.abs(du))))


def test_one_pass_over_all_terms_equals_the_sum_of_each_term_alone():
    s, f, pairs = _setup("cells")
    m, ph = s.model, s.params.physics
    every = (terms.Continuity(), terms.RusanovDiffusion(), terms.PressureForce(), terms.ArtificialViscosity())
    every += (terms.Gravity(),)
    together = terms.sum_rates(every, pairs, f, ph, m.kernel)
    alone = [_rates(t, s, f, pairs) for t in every]
    np.testing.assert_allclose(together.drho, sum(r.drho for r in alone), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(together.du, sum(r.du for r in alone), rtol=1e-12, atol=1e-9)


def test_all_pairs_layout_equals_the_neighbour_list():
    s, f, pairs = _setup("cells")
    m, ph = s.model, s.params.physics
    n, g = m.n_fluid, m.n_ghosts
    every = (terms.Continuity(), terms.RusanovDiffusion(), terms.PressureForce())
    listed = terms.sum_rates(every, pairs, f, ph, m.kernel)
    full = terms.sum_rates(every, all_pairs(0, n, n + g), f, ph, m.kernel)
    np.testing.assert_allclose(listed.drho, full.drho, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(listed.du, full.du, rtol=1e-10, atol=1e-9)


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


def test_shifting_moves_a_displaced_particle_back_and_no_surface_particle_out():
    """On the still-water lattice one particle pushed off its site by (0.2, 0.1) δx is moved
    back towards it, the shift scales with the largest speed, and the top row, whose
    concentration falls off by the surface alone, is not moved out of the water; with the ALE
    terms it carries linear fields to where it is moved (below)."""
    s = scenes.build("still-water", {"dtype": "float64", "length": 0.3, "h": 0.2, "dx": 0.02})
    x = np.asarray(s.state.x).copy()
    centre = np.argmin(np.sum((x - [0.15, 0.1]) ** 2, axis=1))
    push = np.array([0.2, 0.1]) * s.dx
    x[centre] += push
    u = np.zeros_like(x)
    u[0] = [0.5, 0.0]  # the speed scale U = 0.5 m/s, from one particle
    s.state = solver.State(jnp.asarray(x), jnp.asarray(u), s.state.rho)
    nbrs = allocate(s)
    m, n, g = s.model, s.model.n_fluid, s.model.n_ghosts
    f, _ = solver.fields(m, 0.0, s.state, s.params, nbrs.idx)
    pairs = pairs_of(m.neighbours, nbrs.idx, 0, n, n + g)
    shift = np.asarray(_rates(terms.Shifting(1.0 / 1.33, m.kernel), s, f, pairs).shift)
    back = -shift[centre] @ push / np.linalg.norm(push)
    assert back > 0.9 * np.linalg.norm(shift[centre])  # towards the site, within 26°
    top = x[:, 1] > x[:, 1].max() - 0.5 * s.dx
    assert top.sum() > 10 and np.all(shift[top, 1] < 1e-9)
    u[0] = [1.0, 0.0]
    s.state = solver.State(jnp.asarray(x), jnp.asarray(u), s.state.rho)
    f, _ = solver.fields(m, 0.0, s.state, s.params, nbrs.idx)
    twice = np.asarray(_rates(terms.Shifting(1.0 / 1.33, m.kernel), s, f, pairs).shift)
    np.testing.assert_allclose(twice, 2.0 * shift, rtol=1e-12, atol=1e-15)

    # the ALE terms on the same lattice, its density and velocity made linear in x and y about
    # the pushed particle's site (ρ = ρ0 (1 + 10⁻⁴ (x - x_c + 2 (y - y_c))/δx), so that the
    # volumes m/ρ about it stay within 10⁻³ of δx²; u = (y, -x) 10⁻² s⁻¹, U = 0.5 m/s): with
    # ``ale`` its density and velocity change at δu·∇ρ and (δu·∇)u, the exact gradients, to
    # within what the lattice about it lets an SPH gradient be exact, |δu| |∇f| ‖M - I‖ (M =
    # Σ_j x_ij ⊗ ∇_i W_ij V_j, the kernel's first moment, itself within 1 % of I there);
    # without, not at all: the particle takes the value of the place it is moved to.
    site = x[centre] - push
    rho0 = float(s.params.physics.rho0)
    rho = rho0 * (1.0 + 1e-4 * (x[:, 0] - site[0] + 2.0 * (x[:, 1] - site[1])) / s.dx)
    u = 1e-2 * np.stack([x[:, 1], -x[:, 0]], axis=1)
    u[0] = [0.5, 0.0]
    s.state = solver.State(jnp.asarray(x), jnp.asarray(u), jnp.asarray(rho))
    f, _ = solver.fields(m, 0.0, s.state, s.params, nbrs.idx)
    plain = _rates(terms.Shifting(1.0 / 1.33, m.kernel), s, f, pairs)
    ale = _rates(terms.Shifting(1.0 / 1.33, m.kernel, ale=True), s, f, pairs)
    du = np.asarray(ale.shift[centre])
    assert np.linalg.norm(du) > 0.0 and float(plain.drho[centre]) == 0.0
    np.testing.assert_allclose(np.asarray(plain.du[centre]), 0.0, atol=1e-15)
    xi, k, eps = f.x[centre : centre + 1], m.kernel, s.params.physics.eps
    moment = np.concatenate([np.asarray(oracle.gradient(k, eps, xi, xi[:, c], f.x, f.x[:, c], f.vol)) for c in (0, 1)])
    slack = np.linalg.norm(moment - np.eye(2), 2)
    assert slack < 0.01
    grad_rho = rho0 * 1e-4 * np.array([1.0, 2.0]) / s.dx
    bound = 1.001 * slack * np.linalg.norm(du) * np.linalg.norm(grad_rho)
    assert abs(float(ale.drho[centre]) - du @ grad_rho) <= bound
    want_u = np.array([du[1], -du[0]]) * 1e-2  # (δu·∇)u for u = (y, -x) 10⁻²: |∇u| = 10⁻² per component
    assert np.all(np.abs(np.asarray(ale.du[centre]) - want_u) <= 1.001 * slack * np.linalg.norm(du) * 1e-2)


def test_the_shift_is_differentiable_from_rest():
    """At rest the shift's velocity scale max|u| is 0, where √ has an infinite derivative:
    the tangent of a run started from rest must be finite (it was NaN), and away from rest
    equal central differences."""
    import jax

    s, f, pairs = _setup("cells")
    k = s.model.kernel
    u = jnp.asarray(np.random.default_rng(3).normal(0.0, 0.1, f.u.shape), f.u.dtype)
    term = terms.Shifting(1.0 / 1.33, k)

    def shift(scale):
        return _rates(term, s, f._replace(u=scale * u), pairs).shift

    _, at_rest = jax.jvp(shift, (jnp.asarray(0.0, f.u.dtype),), (jnp.asarray(1.0, f.u.dtype),))
    assert bool(jnp.all(jnp.isfinite(at_rest)))
    _, moving = jax.jvp(shift, (jnp.asarray(1.0, f.u.dtype),), (jnp.asarray(1.0, f.u.dtype),))
    step = 1e-6
    fd = (shift(jnp.asarray(1.0 + step, f.u.dtype)) - shift(jnp.asarray(1.0 - step, f.u.dtype))) / (2 * step)
    np.testing.assert_allclose(moving, fd, rtol=1e-6, atol=1e-6 * float(jnp.max(jnp.abs(fd))))
