"""jsph.solver: the step's checks name the first thing that went wrong, and where."""

import jax.numpy as jnp
import numpy as np
import pytest

from jsph import scenes, solver


@pytest.fixture(scope="module")
def tank():
    return scenes.build("still-water", {"length": 0.3, "h": 0.2, "dx": 0.025, "dtype": "float64"})


def _check(s, x=None, u=None, rho=None):
    st = s.state
    state = solver.State(
        jnp.asarray(st.x if x is None else x),
        jnp.asarray(st.u if u is None else u),
        jnp.asarray(st.rho if rho is None else rho),
    )
    return solver.check(s.model, jnp.asarray(0.0), state, s.params)


def test_a_state_at_rest_passes(tank):
    assert int(_check(tank).code) == solver.OK


@pytest.mark.parametrize(
    "change, code",
    [("nan", solver.NON_FINITE), ("dense", solver.DENSITY_OUT_OF_BAND), ("out", solver.LEFT_DOMAIN)],
)
def test_each_failure_is_named_with_its_particle(tank, change, code):
    x, u, rho = (np.array(a) for a in (tank.state.x, tank.state.u, tank.state.rho))
    k = 5
    if change == "nan":
        u[k, 0] = np.nan
    elif change == "dense":
        rho[k] = 1.3 * 1000.0  # above the band's 1.25 ρ0
    else:
        x[k] = [-0.5, 0.1]  # behind the left wall
    f = _check(tank, x, u, rho)
    assert int(f.code) == code and int(f.particle) == k
    assert code in solver.FAILURES
