"""The pair pass with its rows split over several host devices (jsph.pairs.split_rows)
against the same pass on one device: the same sums, the same derivatives."""

import json
import os
import subprocess
import sys

import pytest

from jsph import scenes
from jsph.config import ConfigError

SPLIT = """
import json, sys
import jax, jax.numpy as jnp, numpy as np
jax.config.update("jax_enable_x64", True)
import jsph
from jsph import scenes
from jsph.driver import make_chunk, neighbour_list
from jsph.solver import State, rhs, step

def tank(devices):
    s = scenes.build("still-water", {"dtype": "float64", "length": 0.3, "h": 0.2, "dx": 0.025, "row_devices": devices})
    rng = np.random.default_rng(0)
    n = s.model.n_fluid
    x = np.clip(np.asarray(s.state.x) + rng.uniform(-0.2, 0.2, (n, 2)) * s.dx, 0.05 * s.dx, None)
    u = rng.normal(0.0, 0.1, (n, 2))
    rho = np.asarray(s.state.rho) * (1.0 + rng.uniform(-0.01, 0.01, n))
    s.state = State(jnp.asarray(x), jnp.asarray(u), jnp.asarray(rho))
    m = s.model
    nb = neighbour_list(m, 0.0, s.state.x, s.params)
    return s, nb

out = {"devices": len(jax.devices())}
res = {}
for d in (1, 5):
    s, nb = tank(d)
    m = s.model
    r = jax.jit(lambda st: rhs(m, 0.0, st, (s.params, nb.idx)))(s.state)
    chunk = make_chunk(m, 5)
    def final(st):  # one RK4 step on the list of the start (the chunk's own steps are run below)
        return step(m, 0.0, st, s.params, nb.idx)[0]
    def loss(u):
        return jnp.sum(final(s.state._replace(u=u)).rho ** 2)
    du = jnp.asarray(np.random.default_rng(1).normal(size=s.state.u.shape))
    _, tangent = jax.jit(lambda u, t: jax.jvp(lambda v: final(s.state._replace(u=v)).x, (u,), (t,)))(s.state.u, du)
    o = chunk(s.state, nb, 0.0, 5, s.params)  # called directly, and fed its own output
    o = chunk(o.state, o.nbrs, 5 * s.dt, 5, s.params)
    res[d] = {"du": r.u, "drho": r.rho, "jvp": tangent, "run": o.state.x}
    if "grad" in sys.argv:
        res[d]["grad"] = jax.jit(jax.grad(loss))(s.state.u)
    out["rows"] = m.n_fluid
for name, a in res[1].items():
    a, b = np.asarray(a), np.asarray(res[5][name])
    out[name] = float(np.max(np.abs(a - b)) / np.max(np.abs(a)))
print(json.dumps(out))
"""


def _split(*what):
    env = {**os.environ, "JSPH_CPU_DEVICES": "5", "JAX_PLATFORMS": "cpu"}
    env.pop("XLA_FLAGS", None)
    out = subprocess.run([sys.executable, "-c", SPLIT, *what], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["devices"] == 5
    assert got["rows"] % 5 != 0  # the padding is exercised
    return got


def test_rows_split_over_five_devices_give_the_sums_and_tangents_of_one():
    """The still-water tank (96 fluid rows, padded to 100 for five devices) perturbed: the
    right-hand side, a forward-mode tangent of an RK4 step (the calibration's mode), and ten
    steps run chunk by chunk, agree to round-off (float64) between row_devices = 1 and 5."""
    got = _split()
    for key in ("du", "drho", "jvp", "run"):
        assert got[key] < 1e-12, (key, got)


@pytest.mark.slow
def test_rows_split_over_five_devices_give_the_gradient_of_one():
    """As above, and a reverse-mode gradient of an RK4 step (the all-gather's transpose, a
    reduce-scatter) agrees to round-off too."""
    got = _split("grad")
    for key in ("du", "drho", "jvp", "grad", "run"):
        assert got[key] < 1e-12, (key, got)


def test_a_scene_names_a_bad_row_device_count():
    with pytest.raises(ConfigError, match="row_devices.*allowed 0"):
        scenes.build("still-water", {"length": 0.3, "h": 0.2, "dx": 0.025, "row_devices": 100})


def test_a_bad_cpu_device_count_in_the_environment_is_named():
    env = {**os.environ, "JSPH_CPU_DEVICES": "two"}
    env.pop("XLA_FLAGS", None)
    out = subprocess.run([sys.executable, "-c", "import jsph"], env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode != 0 and "JSPH_CPU_DEVICES='two'" in out.stderr
