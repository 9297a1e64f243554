"""Still water (δx = H/20, 2 s): hydrostatic pressure, spurious speed, mass, no particle lost
(also with the particle shifting on, and with the Wendland kernel as wide as the Gaussian).

The frictionless scheme grows a slow mode near the free surface where it meets the walls
(max speed 1.4 % of sqrt(gH) at 2 s in float64 without viscosity); these runs use the
artificial viscosity alpha = 0.02, which keeps it under 1 %.
"""

import numpy as np
import pytest

from jsph import eos, runner, scenes

H = 0.5


@pytest.fixture(
    scope="module",
    params=[
        pytest.param("float64", marks=pytest.mark.slow),
        "float32",
        pytest.param("float32+shifting", marks=pytest.mark.slow),
        "float32+wendland",
    ],
)
def still(request):
    """The tank run 2 s; "+shifting": with the particle shifting on, which must leave still
    water as hydrostatic and as still as without; "+wendland": the Wendland C2 kernel at
    ε = 1.8 δx (the Gaussian's rms reach, the speed option of docs/performance.md), CFL 1.0."""
    dtype, _, extra = request.param.partition("+")
    kernel = {"kernel": "wendland", "eps_over_dx": 1.8, "cfl": 1.0} if extra == "wendland" else {}
    cfg = {
        **kernel,
        "dtype": dtype,
        "shifting": extra == "shifting",
        "length": 0.5,
        "h": H,
        "dx": H / 20,
        "t_end": 2.0,
        "snapshot_every": 1.0,
        "viscosity": True,
    }
    s = scenes.build("still-water", cfg)
    return dtype, s, runner.run(s)


def test_hydrostatic_pressure(still):
    dtype, s, r = still
    assert r.status == "completed"
    x = np.asarray(r.state.x, dtype=float)
    p = np.asarray(eos.pressure(eos.Tait(1000.0, s.c0, 7.0), r.state.rho.astype(float)))
    below = x[:, 1] < H - 3 * s.dx
    err = np.max(np.abs(p[below] - 1000.0 * 9.81 * (H - x[below, 1]))) / (1000.0 * 9.81 * H)
    assert err < 0.02


def test_spurious_speed(still):
    dtype, s, r = still
    bound = 0.01 if dtype == "float64" else 0.02
    assert np.max(r.diagnostics["max_speed"]) < bound * np.sqrt(9.81 * H)


def test_mass_and_particles(still):
    dtype, s, r = still
    m = r.diagnostics["mass"]
    assert np.all(m == m[0])
    assert len(np.asarray(r.state.x)) == s.model.n_fluid
    x = np.asarray(r.state.x)
    assert np.all(x[:, 1] >= 0) and np.all(x[:, 0] >= 0) and np.all(x[:, 0] <= 0.5)
    assert np.sum(r.diagnostics["wall_reflections"]) == 0
