"""Calibration: the forward model's derivatives, traces, the analytic first guess."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jsph import calibrate as cal
from jsph.config import ConfigError

SMALL = {"dx": 0.0125, "length": 1.0, "dtype": "float64", "cfl": 1.0}


@pytest.fixture(scope="module")
def small():
    """h = 0.1 m, a = 0.03 m, 8 particles over the depth, gauge 0.3 m from the piston, 0.1 s."""
    return cal.forward_model("soliton", 0.3, 0.1, {"a": 0.03, "h": 0.1}, SMALL, chunk_steps=20)


def _derivatives(fm):
    """(forward-mode gradient, reverse-mode gradient, central differences) of a loss of all
    four fitted coordinates (z_a, z_h, t0, offset) over the small run."""
    t = jnp.asarray(fm.t[::4])
    trace = cal.Trace(np.asarray(t), np.zeros(len(t)))
    residual = cal.residual_fn(fm, trace, ("a", "h", "t0", "offset"), {"a": 0.03, "h": 0.1, "t0": 0.0, "offset": 0.0})
    z0 = jnp.stack([cal.to_free({"a": 0.03, "h": 0.1})[k] for k in ("a", "h")] + [jnp.asarray(0.005), 1e-4])

    def loss(z):
        return 1e6 * jnp.sum(residual(z)[0] ** 2)  # (mm)²

    g_fwd = jax.jit(jax.jacfwd(loss))(z0)
    g_rev = jax.jit(jax.grad(loss))(z0)
    f = jax.jit(loss)
    fd = []
    for i in range(4):
        # step 1e-5: truncation error O(d²) and the run's round-off (~1e-13 in the loss,
        # divided by d) both stay under 1e-5 of each component; measured over steps
        # 1e-3..1e-7: relative errors 3e-8..2e-4 in z_a (round-off below 1e-5),
        # 9e-4..3e-5 in z_h (truncation above 1e-4), 8e-3..1e-9 in t0
        d = 1e-5 * max(1.0, abs(float(z0[i])))
        e = jnp.zeros(4).at[i].set(d)
        fd.append((float(f(z0 + e)) - float(f(z0 - e))) / (2 * d))
    return np.asarray(g_fwd), np.asarray(g_rev), np.asarray(fd)


@pytest.fixture(scope="module")
def derivatives(small):
    return _derivatives(small)


def test_forward_and_reverse_modes_agree(derivatives):
    g_fwd, g_rev, _ = derivatives
    np.testing.assert_allclose(g_rev, g_fwd, rtol=1e-9)


@pytest.mark.parametrize("i, name", [(0, "a"), (1, "h"), (2, "t0"), (3, "offset")])
def test_derivative_matches_central_differences(derivatives, i, name):
    g_fwd, _, fd = derivatives
    assert abs(g_fwd[i] - fd[i]) <= 1e-4 * abs(fd[i]), (name, g_fwd[i], fd[i])


def test_new_a_and_h_compile_nothing(small):
    fm = small
    run = jax.jit(lambda a, h: cal.simulate(fm, a, h))
    eta1, bad1 = run(0.03, 0.1)
    eta2, bad2 = run(0.029, 0.103)
    assert run._cache_size() == 1
    assert not bool(bad1) and not bool(bad2)
    assert eta1.shape == eta2.shape == (fm.n_steps,)
    assert float(jnp.max(jnp.abs(eta1 - eta2))) > 0.0
    # h scales the still water: the gauge reads the level it was built at, minus the new h
    assert abs(float(eta2[0])) < 1e-3 * 0.1


def test_analytic_guess_of_an_exact_soliton_trace():
    a, h, g, x = 0.03, 0.1, 9.81, 2.0
    kappa = np.sqrt(3 * a / (4 * h**3))
    c = np.sqrt(g * (h + a))
    t = np.linspace(0.0, 5.0, 2001)
    eta = a / np.cosh(kappa * (x + 3.8 / kappa - c * t)) ** 2
    guess = cal.analytic_guess(cal.Trace(t, eta), x, g)
    assert guess["a"] == pytest.approx(a, rel=1e-6)
    assert guess["h"] == pytest.approx(h, rel=1e-5)
    assert guess["t0"] == pytest.approx(0.0, abs=1e-5)


def test_bad_traces_get_clear_errors(tmp_path):
    with pytest.raises(ConfigError, match="strictly increasing"):
        cal.Trace([0.0, 1.0, 1.0, 2.0], [0.0, 0.1, 0.1, 0.0])
    with pytest.raises(ConfigError, match="NaN"):
        cal.Trace([0.0, 1.0, 2.0], [0.0, np.nan, 0.0])
    with pytest.raises(ConfigError, match="window"):
        cal.Trace([0.0, 1.0, 2.0, 3.0], [0.0, 0.1, 0.1, 0.0]).window(5.0, 6.0)
    csv = tmp_path / "bad.csv"
    csv.write_text("time,elevation\n0,0\n1,0\n2,0\n")
    with pytest.raises(ConfigError, match="columns t"):
        cal.read_trace(str(csv))
    with pytest.raises(ConfigError, match="outside the flume"):
        cal.forward_model("soliton", 7.0, 0.1, {"a": 0.03, "h": 0.1}, SMALL)
    with pytest.raises(ConfigError, match="flat flume"):
        cal.forward_model("impact", 2.8, 0.1, {"a": 0.0864, "h": 0.713}, {"dx": 0.08})
