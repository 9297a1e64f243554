"""jsph.diagnostics: the global sums of a state whose answers are known by hand."""

import jax.numpy as jnp
import numpy as np

from jsph import scenes
from jsph.diagnostics import diagnostics
from jsph.solver import State


def test_mass_energies_and_extremes_of_a_known_state():
    s = scenes.build("still-water", {"length": 0.3, "h": 0.2, "dx": 0.025, "dtype": "float64"})
    n = s.model.n_fluid
    m = np.asarray(s.params.mass)
    x = np.asarray(s.state.x)
    u = np.zeros((n, 2))
    u[3] = [3.0, 4.0]  # one particle at 5 m/s
    rho = np.full(n, 1000.0)
    rho[7] = 990.0
    d = diagnostics(State(jnp.asarray(x), jnp.asarray(u), jnp.asarray(rho)), 0.5, s.params, True, jnp.int32(2))
    np.testing.assert_allclose(float(d.mass), np.sum(m), rtol=1e-14)  # summation order
    np.testing.assert_allclose(float(d.kinetic_energy), 0.5 * m[3] * 25.0, rtol=1e-14)
    np.testing.assert_allclose(float(d.potential_energy), np.sum(m * 9.81 * x[:, 1]), rtol=1e-14)
    assert float(d.max_speed) == 5.0 and float(d.min_rho) == 990.0 and float(d.max_rho) == 1000.0
    assert int(d.wall_reflections) == 2
    no_g = diagnostics(State(jnp.asarray(x), jnp.asarray(u), jnp.asarray(rho)), 0.5, s.params, False, jnp.int32(0))
    assert float(no_g.potential_energy) == 0.0
