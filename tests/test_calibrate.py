"""Calibration: the forward model's derivatives, traces, the analytic first guess."""

import json
import math
import os
import subprocess
import sys

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jsph import calibrate as cal
from jsph import runner, scenes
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
    fixed = {"a": 0.03, "h": 0.1, "t0": 0.0, "offset": 0.0}
    # reverse mode as the fit does it: chunks and steps checkpointed
    residual = cal.residual_fn(fm, trace, ("a", "h", "t0", "offset"), fixed, checkpoint=True)
    z0 = jnp.stack([cal.to_free({"a": 0.03, "h": 0.1})[k] for k in ("a", "h")] + [jnp.asarray(0.005), 1e-4])

    def loss(z):
        return 1e6 * jnp.sum(residual(z)[0] ** 2)  # (mm)²

    # forward mode as the fit does it: tangents through the run for (a, h) only
    r, J, _ = jax.jit(cal.forward_jacobian_fn(fm, trace, ("a", "h", "t0", "offset"), fixed))(z0)
    g_fwd = 2e6 * J.T @ r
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


@pytest.mark.slow
def test_forward_and_reverse_modes_agree(derivatives):
    g_fwd, g_rev, _ = derivatives
    np.testing.assert_allclose(g_rev, g_fwd, rtol=1e-9)


@pytest.mark.parametrize("i, name", [(0, "a"), (1, "h"), (2, "t0"), (3, "offset")])
@pytest.mark.slow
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


@pytest.mark.parametrize("width", ["kdv", "rayleigh"])
def test_analytic_guess_of_an_exact_soliton_trace(width):
    a, h, g, x = 0.03, 0.1, 9.81, 2.0
    kappa = np.sqrt(3 * a / (4 * h**3)) / (np.sqrt(1 + a / h) if width == "rayleigh" else 1.0)
    c = np.sqrt(g * (h + a))
    t = np.linspace(0.0, 5.0, 2001)
    eta = a / np.cosh(kappa * (x + 3.8 / kappa - c * t)) ** 2
    guess = cal.analytic_guess(cal.Trace(t, eta), x, g, width=width)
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
    with pytest.raises(ConfigError, match="needs a Goring piston .* or a recorded paddle .*; it has regular"):
        cal.forward_model("regular-waves", 1.0, 0.1, {"a": 0.01, "h": 0.3}, {"dx": 0.05})
    with pytest.raises(ConfigError, match="--gauge-x 20.0: gauge at x = 20.0 m is outside the flume"):
        cal.forward_model("impact", 20.0, 0.1, {"a": 0.0864, "h": 0.713}, {"dx": 0.08})


# The impact flume shrunk: 0.4 m flat, a 1:14.85 beach over the last 0.6 m (0.04 m high at the
# end wall), h = 0.1 m, 8 particles over the depth, float64.
BEACH = {"dx": 0.0125, "length": 1.0, "beach_length": 0.6, "h": 0.1, "dtype": "float64", "cfl": 1.0}


def test_a_flume_with_a_beach_is_calibratable_its_still_water_stretched_to_each_h():
    """The forward model of a flume with a beach stretches each column between the bed and
    the surface: at h₀ ± 2 % with a still piston the gauge over the beach (0.5 m, the bed
    6.7 mm up) reads under 0.15 mm in 0.3 s (measured 0.07 / 0.08 / 0.11 mm at 0.98, 1, 1.02 h₀;
    the flat flume's y h/h₀ scaling moved the water into the beach: 0.23 / 0.25 mm); and the
    derivatives of the gauge's record in a and h by forward mode match central differences
    (steps 10⁻⁵ of the free coordinates) to 10⁻⁴."""
    fm = cal.forward_model("impact", 0.5, 0.3, {"a": 1e-6, "h": 0.1}, BEACH, chunk_steps=20)
    last_column = (0.6 - 0.0125 / 2) / 14.85  # the bed under the last column's centre
    assert float(fm.bed.max()) == pytest.approx(last_column) and float(fm.bed.min()) == 0.0
    run = jax.jit(lambda a, h: cal.simulate(fm, a, h))
    for h in (0.098, 0.1, 0.102):
        eta, bad = run(1e-6, h)
        assert not bool(bad) and float(jnp.max(jnp.abs(eta))) < 1.5e-4, h
    t = np.asarray(fm.t[::4])
    trace = cal.Trace(t, np.zeros(len(t)))
    theta = {"a": 0.02, "h": 0.1, "t0": 0.0, "offset": 0.0}
    z0 = jnp.stack([cal.to_free({"a": 0.02, "h": 0.1})[k] for k in ("a", "h")])
    r, J, _ = jax.jit(cal.forward_jacobian_fn(fm, trace, ("a", "h"), theta))(z0)
    residual = jax.jit(cal.residual_fn(fm, trace, ("a", "h"), theta))
    for i in range(2):
        d = 1e-5 * max(1.0, abs(float(z0[i])))
        e = jnp.zeros(2).at[i].set(d)
        fd = (residual(z0 + e)[0] - residual(z0 - e)[0]) / (2 * d)
        scale = float(jnp.max(jnp.abs(fd)))
        np.testing.assert_allclose(np.asarray(J[:, i]), np.asarray(fd), rtol=1e-4, atol=1e-4 * scale)


# A flat flume 1 m long, h = 0.1 m, whose paddle follows a recorded motion: Goring's stroke for
# a = 0.03 m sampled at 200 Hz on a "laboratory clock" that starts at 100 s; the run starts at
# 100.4 s, the paddle already moving (0.04 m/s), so that a short run sees the wave.
PADDLE_FLUME = """
name = "paddle-flume"
description = "a flat flume whose paddle follows a recorded motion (calibration tests)"

[parameters.length]
default = 1.0
unit = "m"
doc = "flume length"
min = 0.0
min_open = true

[parameters.h]
default = 0.1
unit = "m"
doc = "still water depth"
min = 0.0
min_open = true

[defaults]
dx = 0.0125
t_end = 0.2
stroke_file = "{stroke}"
stroke_t0 = 100.4
gauges = [0.3]

[terms.continuity]
[terms.rusanov]
[terms.pressure]
[terms.gravity]

[[walls]]
name = "bottom"
points = [[0.0, 0.0], ["length", 0.0]]

[[walls]]
name = "piston"
points = [[0.0, "3 * h"], [0.0, 0.0]]

[[walls]]
name = "end"
points = [["length", 0.0], ["length", "3 * h"]]

[[fluid]]
below = "h"
x = [0.0, "length"]

[domain]
top = "4 * h"
ghost_top = "3 * h"
lattice = {{ x = [0.0, "length"], y = [0.0, "h"] }}
depth = "1.5 * h"

[wave_maker]
kind = "series"
wall = "piston"

[gauges]
x = "gauges"
"""


@pytest.fixture(scope="module")
def paddle_flume(tmp_path_factory):
    """The path of the recorded-paddle flume's scene file (its stroke CSV beside it)."""
    folder = tmp_path_factory.mktemp("paddle")
    t = np.arange(0.0, 2.0, 0.005)
    x, _ = wm_stroke(t)
    np.savetxt(folder / "paddle.csv", np.stack([t + 100.0, x], 1), delimiter=",", header="t,x", comments="")
    path = folder / "paddle.toml"
    path.write_text(PADDLE_FLUME.format(stroke=folder / "paddle.csv"))
    return str(path)


def wm_stroke(t):
    from jsph import wavemaker as wm

    x, u = wm.solitary_stroke(jnp.asarray(t), 0.03, 0.1)
    return np.asarray(x), np.asarray(u)


def test_a_recorded_paddle_is_calibratable_in_its_gain_and_h(paddle_flume):
    """A paddle driven by its recorded motion: the gain on its stroke and the still level h
    enter the run (each column stretched to h, the stroke times the gain), and the forward-mode
    derivatives of the gauge's record in both match central differences (steps 10⁻⁵ of
    the free coordinates log gain, log h) to 10⁻⁴ of the column's largest value, with t0
    fitted beside them (it acts after the run). The model starts on the paddle's clock:
    the run's t = 0 is its file's 100.4 s."""
    fm = cal.forward_model(paddle_flume, 0.3, 0.2, {"gain": 1.0, "h": 0.1}, {"dtype": "float64"}, chunk_steps=20)
    assert fm.maker == "series" and np.isnan(fm.a0)
    # samples off the run's step times (a step time is a kink of the interpolated record)
    t = np.asarray(fm.t[::4]) + 100.4 + 0.3 * fm.setup.dt
    trace = cal.Trace(t, np.zeros(len(t)))
    names = ("gain", "h", "t0")
    theta = {"gain": 1.0, "h": 0.1, "t0": 100.4, "offset": 0.0}
    z0 = jnp.stack([cal.to_free(theta)[k] for k in names])
    jacobian = jax.jit(cal.forward_jacobian_fn(fm, trace, names, theta))
    r, J, bad = jacobian(z0)
    assert not bool(bad) and float(jnp.max(jnp.abs(r))) > 1e-3  # the wave reached the gauge (1.2 mm)
    for i in range(2):  # the residuals from the program just compiled (its tangents do not touch them)
        e = jnp.zeros(3).at[i].set(1e-5)
        fd = (jacobian(z0 + e)[0] - jacobian(z0 - e)[0]) / 2e-5
        scale = float(jnp.max(jnp.abs(fd)))
        assert scale > 1e-3, names[i]  # measured: 1.9 mm (gain), 3.3 mm (h) per unit of log
        np.testing.assert_allclose(np.asarray(J[:, i]), np.asarray(fd), rtol=0, atol=1e-4 * scale)


def test_a_recorded_paddle_names_what_it_can_fit(paddle_flume, tmp_path):
    """With a recorded paddle there is no a to fit (a one-line error naming what is allowed);
    a Goring flume has no gain; a nested window is not calibrated; a scene without either
    wave maker is refused, its wave maker named."""
    trace = cal.Trace(np.linspace(100.5, 101.0, 20), np.zeros(20))
    with pytest.raises(
        ConfigError, match=r"\['a'\] not fittable with a recorded paddle; allowed gain, h, alpha, t0, offset"
    ):
        cal.fit(trace, paddle_flume, gauge_x=0.3, fit_params=("a", "h"))
    with pytest.raises(ConfigError, match=r"--init: \['a'\] not a parameter of this scene's wave"):
        cal.fit(trace, paddle_flume, gauge_x=0.3, fit_params=("gain",), init={"a": 0.03})
    with pytest.raises(
        ConfigError, match=r"\['gain'\] not fittable with a Goring piston; allowed a, h, alpha, t0, offset"
    ):
        cal.fit(trace, "soliton", gauge_x=0.3, fit_params=("gain", "h"))
    with pytest.raises(ConfigError, match="calibrate: window_start"):
        cal.forward_model("impact", 13.5, 0.1, {"a": 0.0864, "h": 0.713}, {"window_start": 11.0})
    with pytest.raises(ConfigError, match="it has regular"):
        cal.fit(trace, "regular-waves", gauge_x=0.3)


@pytest.mark.slow
def test_twin_experiment_recovers_a_paddle_gain_and_h(paddle_flume):
    """A trace made by jsph's runner in the recorded-paddle flume, 2 m long, from the paddle
    at rest, with its stroke × 1.1 (``stroke_gain``), read at 0.5 and 1.5 m with noise of
    2 % of the crest, on the paddle's clock: gain and h fitted back from gain 1 and h 3 % off, both within 1 %, the
    residual down to the noise. Two gauges 1 m apart: the crest's height is the gain's and
    its travel time between them the depth's (at one gauge 0.3 m from the paddle, the run
    started with the paddle moving, the two traded off: 1.113 / 0.0989 m with the residual
    at the noise)."""
    truth = {"gain": 1.1, "h": 0.1}
    # from the paddle at rest (100 s); the crest passes 1.5 m at 2.1 s, the end wall's
    # reflection comes back there at 3 s
    cfg = {"dx": 0.012, "length": 2.0, "stroke_t0": 100.0, "dtype": "float32", "cfl": 1.2, "c0_factor": 6.0}
    cfg["t_end"] = 2.4
    xs = [0.5, 1.5]
    made = runner.run(scenes.build(paddle_flume, {**cfg, **{"stroke_gain": 1.1, "h": 0.1}, "gauges": xs}))
    t = np.asarray(made.observables["t"])[::5] + 100.0
    rng = np.random.default_rng(2028)
    traces, levels = [], []
    for k in range(2):
        eta = np.asarray(made.observables["eta"][:, k])[::5]
        levels.append(0.02 * float(eta.max()))
        traces.append(cal.Trace(t, eta + rng.normal(0.0, levels[-1], eta.shape)))
    res = cal.fit(
        traces,
        paddle_flume,
        gauge_x=xs,
        noise=levels,
        init={"gain": 1.0, "h": 0.097},
        fit_params=("gain", "h"),
        overrides=cfg,
        max_iterations=3,
        rebuilds=1,
    )
    for k in truth:
        assert abs(res.params[k] / truth[k] - 1.0) < 0.01, (k, res.params, res.stderr, res.loss_history)
        assert res.stderr[k] < 0.01 * truth[k], (k, res.stderr)
    for g, level in zip(res.gauges, levels):
        assert g["rms_residual"] == pytest.approx(level, rel=0.2)


@pytest.mark.slow
def test_twin_experiment_recovers_a_and_h():
    """A trace made by jsph's runner at a = 0.05 m, h = 0.1 m, with noise of 2 % of a,
    fitted back from a start 10 % off in a and 3 % off in h: both within 1 % in at most
    four Gauss–Newton iterations (two in the flume built at the start, two in the flume built
    again at their result).

    Small size: 0.6 m flume, 8 particles over the depth, gauge 0.3 m from the piston,
    c0 = 6 √(g(h + a)) (Mach ≈ 0.08 under the crest), float32 like the product. The model is
    built at the start (its lattice scaled to each h, its c0 and δt those of the start), the
    trace at the truth: the model is not the trace's maker, as with a real measurement.
    """
    truth, start = {"a": 0.05, "h": 0.1}, {"a": 0.055, "h": 0.097}
    cfg = {"dx": 0.012, "length": 0.6, "cfl": 1.2, "c0_factor": 6.0, "dtype": "float32"}
    gauge_x, t_end = 0.3, 1.0
    made = runner.run(scenes.build("soliton", {**cfg, **truth, "gauges": [gauge_x], "probes": [], "t_end": t_end}))
    t = np.asarray(made.observables["t"])[::5]
    eta = np.asarray(made.observables["eta"][:, 0])[::5]
    noisy = eta + np.random.default_rng(2026).normal(0.0, 0.02 * truth["a"], eta.shape)
    res = cal.fit(
        cal.Trace(t, noisy),
        "soliton",
        gauge_x=gauge_x,
        init=start,
        overrides=cfg,
        window=(0.5, None),
        max_iterations=2,
        rebuilds=1,
    )
    # two flumes: the second built at the first's result, its loss re-evaluated there
    first, second = res.builds
    assert all(second["start"][k] == first["fitted"][k] for k in truth)
    assert res.iterations == first["iterations"] + second["iterations"]
    assert len(res.loss_history) == res.iterations + 2
    assert res.loss_history[first["iterations"] + 1] == second["first_loss"]
    assert res.init == {**start, "t0": 0.0, "offset": 0.0}
    for k in truth:
        assert abs(res.params[k] / truth[k] - 1.0) < 0.01, (k, res.params, res.loss_history)
        # the standard error is inside the 1 % tolerance too: the recovery is not luck
        assert res.stderr[k] < 0.01 * truth[k], (k, res.stderr)
    assert res.iterations <= 4
    assert res.rms_residual == pytest.approx(0.02 * truth["a"], rel=0.2)  # down to the noise
    # each of a and h acts on the gauge in its own way: constrained, not confounded
    assert res.unconstrained == []
    assert all(res.correlation[k][k] == pytest.approx(1.0) for k in truth)
    assert all(1.0 <= res.variance_inflation[k] < cal.UNCONSTRAINED_VIF for k in truth), res.variance_inflation


def test_several_gauges_give_each_gauge_its_residuals_weighted(small):
    """A forward model with gauges at 0.3 and 0.5 m: its first gauge's weighted residual is
    η_sim - η_meas there (weight 1), the second's w (η_sim - η_meas) at its own gauge, and
    the forward-mode Jacobian of both equals central differences of the residual."""
    fm = cal.forward_model("soliton", [0.3, 0.5], 0.1, {"a": 0.03, "h": 0.1}, SMALL, chunk_steps=20)
    assert fm.gauge_x == (0.3, 0.5)
    t = np.asarray(fm.t[::4])
    one, two = cal.Trace(t, np.zeros(len(t))), cal.Trace(t[5:], 0.002 * np.ones(len(t) - 5))
    theta = {"a": 0.03, "h": 0.1, "t0": 0.001, "offset": 0.0}
    z0 = jnp.stack([cal.to_free(theta)[k] for k in ("a", "h")] + [jnp.asarray(0.001)])
    names = ("a", "h", "t0")
    both = cal.residual_fn(fm, [one, two], names, theta, weights=[1.0, 0.5])
    residual = jax.jit(both)
    r2, bad = residual(z0)
    assert not bool(bad) and r2.shape == (len(t) + len(t) - 5,)
    eta, _ = cal.simulate_gauges(fm, theta["a"], theta["h"])
    np.testing.assert_allclose(r2[: len(t)], cal.at_times(fm, eta[:, 0], one.t, theta["t0"]), rtol=0, atol=1e-14)
    want = 0.5 * (cal.at_times(fm, eta[:, 1], two.t, theta["t0"]) - two.eta)
    np.testing.assert_allclose(r2[len(t) :], want, rtol=0, atol=1e-14)
    _, J, _ = jax.jit(cal.forward_jacobian_fn(fm, [one, two], names, theta, weights=[1.0, 0.5]))(z0)
    # against central differences of the residual just compiled (float64, a short smooth run)
    step = 1e-6
    fd = jnp.stack([(residual(z0 + step * e)[0] - residual(z0 - step * e)[0]) / (2 * step) for e in jnp.eye(3)], axis=1)
    np.testing.assert_allclose(J, fd, rtol=1e-4, atol=1e-6 * float(jnp.max(jnp.abs(J))))
    with pytest.raises(ConfigError, match="2 traces for 1 gauges"):
        cal.residual_fn(small, [one, two], names, theta)
    with pytest.raises(ConfigError, match="--gauge-x: 1 positions for 2 traces"):
        cal.fit([one, two], "soliton", gauge_x=0.3, overrides=SMALL)


def test_noise_level_of_a_noisy_crest():
    """A sech² crest 20 mm high sampled at 50 Hz with white noise of 0.5 mm: estimated to
    10 % (the crest's curvature, 0.18 mm in a second difference at its top against the
    noise's 1.2 mm there, does not count)."""
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 6.0, 0.02)
    eta = 0.02 / np.cosh((t - 3.0) / 0.3) ** 2 + rng.normal(0.0, 5e-4, len(t))
    assert cal.noise_level(cal.Trace(t, eta)) == pytest.approx(5e-4, rel=0.10)


def _ar1(rng, n, phi, sigma=1.0):
    e = rng.normal(0.0, sigma, n)
    out = np.empty(n)
    out[0] = e[0] / np.sqrt(1.0 - phi**2)
    for k in range(1, n):
        out[k] = phi * out[k - 1] + e[k]
    return out


def test_effective_samples_of_white_and_correlated_noise():
    """White noise: n; an AR(1) series of coefficient φ: n (1 - φ)/(1 + φ), to 10 %: the
    estimate's own standard deviation, summed to a lag M of about 100, is √(2 (2M + 1) / n)
    ≈ 4.5 % at n = 2·10⁵ (Sokal's estimate for the integrated autocorrelation time), so
    10 % is two of them."""
    rng = np.random.default_rng(7)
    n = 200000
    assert cal.effective_samples(rng.normal(size=n)) == pytest.approx(n, rel=0.05)
    for phi in (0.5, 0.9):
        assert cal.effective_samples(_ar1(rng, n, phi)) == pytest.approx(n * (1 - phi) / (1 + phi), rel=0.10)


def test_variance_inflation_says_which_parameters_the_trace_constrains_only_together():
    """Two responses at cosine c to each other: each one's VIF is 1 / (1 - c²), the ratio of
    its variance with the other free to its variance with the other known, [(JᵀJ)⁻¹]_ii
    (JᵀJ)_ii; whatever the parameters' units; a response the others reproduce exactly, or
    none at all, is infinite — said unconstrained."""
    t = np.arange(400) / 400.0  # one whole period
    u = np.sin(2 * np.pi * t)
    v = np.cos(2 * np.pi * t)  # orthogonal to u, as long
    for c in (0.0, 0.9, 0.999):
        J = np.stack([u, c * u + np.sqrt(1 - c**2) * v], axis=1) * np.array([1.0, 1e3])  # a unit of 10³ on the second
        vif = cal.variance_inflation(J, ("p", "q"))
        M = J.T @ J
        for i, k in enumerate("pq"):
            assert vif[k] == pytest.approx(1.0 / (1.0 - c**2), rel=1e-6)
            assert vif[k] == pytest.approx(np.linalg.inv(M)[i, i] * M[i, i], rel=1e-6)
    assert (vif["p"] >= cal.UNCONSTRAINED_VIF) and (vif["q"] >= cal.UNCONSTRAINED_VIF)  # c = 0.999: 500
    J = np.stack([u, v, 2.0 * u - v, np.zeros_like(t)], axis=1)
    vif = cal.variance_inflation(J, ("a", "b", "c", "d"))
    assert all(math.isinf(vif[k]) for k in "abcd")


def test_correlated_error_bars_cover_the_spread_of_fits_to_correlated_noise():
    """A straight line fitted to 2000 samples with AR(1) noise (φ = 0.9, about 100 effective
    samples), 300 times over: the spread of the fitted slope is over three times what the
    independent-residual error says, and that error times √(n / n_eff) gives it to 10 %."""
    rng = np.random.default_rng(11)
    n, phi = 2000, 0.9
    t = np.linspace(0.0, 1.0, n)
    J = np.stack([np.ones(n), t], axis=1)
    slopes, naive, corrected = [], [], []
    for _ in range(300):
        y = 0.3 + 2.0 * t + _ar1(rng, n, phi, 0.1)
        beta = np.linalg.lstsq(J, y, rcond=None)[0]
        r = J @ beta - y
        slopes.append(beta[1])
        naive.append(np.sqrt(np.sum(r**2) / (n - 2) * np.linalg.inv(J.T @ J)[1, 1]))
        corrected.append(naive[-1] * np.sqrt(n / cal.effective_samples(r)))
    spread = np.std(slopes)
    assert spread > 3.0 * np.median(naive)
    assert np.median(corrected) == pytest.approx(spread, rel=0.10)


@pytest.mark.slow
def test_twin_experiment_with_two_gauges_recovers_a_and_h():
    """The twin of :func:`test_twin_experiment_recovers_a_and_h` read at two gauges, 0.3 and
    0.45 m, the second twice as noisy (the noise levels given, so the second's weight is 1/2;
    estimated from the 38 samples of each window they scatter by about 20 %): a and h back
    within 1 % from a start 10 % / 3 % off, each gauge's residual down to its noise."""
    truth, start = {"a": 0.05, "h": 0.1}, {"a": 0.055, "h": 0.097}
    cfg = {"dx": 0.012, "length": 0.6, "cfl": 1.2, "c0_factor": 6.0, "dtype": "float32"}
    xs, t_end = [0.3, 0.45], 1.0
    made = runner.run(scenes.build("soliton", {**cfg, **truth, "gauges": xs, "probes": [], "t_end": t_end}))
    t = np.asarray(made.observables["t"])[::5]
    rng = np.random.default_rng(2027)
    traces = []
    for k, noise in enumerate((0.01, 0.02)):
        eta = np.asarray(made.observables["eta"][:, k])[::5]
        traces.append(cal.Trace(t, eta + rng.normal(0.0, noise * truth["a"], eta.shape)))
    levels = [0.01 * truth["a"], 0.02 * truth["a"]]
    res = cal.fit(
        traces, "soliton", gauge_x=xs, noise=levels, init=start, overrides=cfg, window=(0.5, None), max_iterations=4
    )
    assert [g["x"] for g in res.gauges] == xs
    assert [g["weight"] for g in res.gauges] == [1.0, 0.5]
    for k in truth:
        assert abs(res.params[k] / truth[k] - 1.0) < 0.01, (k, res.params, res.loss_history)
    for g, noise in zip(res.gauges, (0.01, 0.02)):
        assert g["rms_residual"] == pytest.approx(noise * truth["a"], rel=0.3)


SHARDED = """
import json, sys
import jax, numpy as np
jax.config.update("jax_enable_x64", True)
from jsph import calibrate as cal
fm = cal.forward_model("soliton", 0.05, 0.05, {"a": 0.03, "h": 0.1},
                       {"dx": 0.0125, "length": 0.6, "dtype": "float64", "cfl": 1.0}, chunk_steps=10)
a, h = np.array([0.03, 0.027, 0.033]), np.array([0.1, 0.103, 0.098])
eta2, bad2 = cal.simulate_batch(fm, a, h)
eta1, bad1 = cal.simulate_batch(fm, a, h, devices=jax.devices()[:1])
single = np.stack([np.asarray(jax.jit(lambda a, h: cal.simulate(fm, a, h))(ai, hi)[0]) for ai, hi in zip(a, h)])
trace = cal.Trace(np.asarray(fm.t[::3]), np.zeros(len(fm.t[::3])))
fixed = {"a": 0.03, "h": 0.1, "t0": 0.0, "offset": 0.0}
Z = np.stack([[float(cal.to_free({"a": ai, "h": hi})[k]) for k in ("a", "h")] for ai, hi in zip(a, h)])
from jax.sharding import Mesh, NamedSharding, PartitionSpec
# placed as a fit's candidates are: replicated over a mesh of the rows' devices
Z = jax.device_put(Z, NamedSharding(Mesh(np.asarray(jax.devices()), ("rows",)), PartitionSpec()))
R, badR = cal.residual_batch_fn(fm, trace, ("a", "h"), fixed)(Z)
each = jax.jit(cal.residual_fn(fm, trace, ("a", "h"), fixed))
R1 = np.stack([np.asarray(each(z)[0]) for z in Z])
print(json.dumps({"devices": len(jax.devices()), "shards": len(eta2.sharding.device_set),
                  "residual_batch_vs_single": float(np.max(np.abs(np.asarray(R) - R1))),
                  "residual_rows": int(R.shape[0]),
                  "sharded_vs_single": float(np.max(np.abs(np.asarray(eta2) - single))),
                  "batch_vs_single": float(np.max(np.abs(np.asarray(eta1) - single))),
                  "spread": float(np.max(np.abs(single[0] - single[1]))),
                  "bad": bool(np.any(bad1) or np.any(bad2))}))
"""


@pytest.mark.slow
def test_batch_is_vmapped_and_sharded_over_two_host_devices():
    """simulate_batch over three candidates, on two host devices (padded to four) and on one,
    equals one simulate per candidate (XLA_FLAGS=--xla_force_host_platform_device_count=2);
    so do the fit's batched residuals (its line search's candidates) to residual_fn's."""
    env = {**os.environ, "XLA_FLAGS": "--xla_force_host_platform_device_count=2", "JAX_PLATFORMS": "cpu"}
    out = subprocess.run([sys.executable, "-c", SHARDED], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["devices"] == 2 and got["shards"] == 2
    assert not got["bad"]
    assert got["spread"] > 1e-5  # the candidates differ (the gauge is 5 cm from the piston)
    assert got["sharded_vs_single"] < 1e-12 and got["batch_vs_single"] < 1e-12
    assert got["residual_rows"] == 3 and got["residual_batch_vs_single"] < 1e-12


def test_the_line_searchs_batch_gives_each_candidates_residuals(small):
    """residual_batch_fn (the line search's candidates, one vmapped program without tangents)
    gives each candidate the residuals residual_fn gives it alone."""
    trace = cal.Trace(np.asarray(small.t[::4]), np.zeros(len(small.t[::4])))
    fixed = {"a": 0.03, "h": 0.1, "t0": 0.0, "offset": 0.0}
    candidates = ((0.03, 0.1), (0.033, 0.098))
    Z = jnp.asarray([[float(cal.to_free({"a": a, "h": h})[k]) for k in ("a", "h")] for a, h in candidates])
    R, bad = cal.residual_batch_fn(small, trace, ("a", "h"), fixed, devices=jax.devices()[:1])(Z)
    each = jax.jit(cal.residual_fn(small, trace, ("a", "h"), fixed))
    for z, row in zip(Z, np.asarray(R)):
        np.testing.assert_allclose(row, np.asarray(each(z)[0]), rtol=0, atol=1e-12)
    # the candidates differ (by about 1 µm: the gauge is 0.3 m from the piston, the run 0.1 s)
    assert not np.any(np.asarray(bad)) and np.max(np.abs(np.asarray(R[0]) - np.asarray(R[1]))) > 1e-7


def _atan_problem():
    """r(z) = arctan(z) from z = 2: the Gauss–Newton step (-5.53) overshoots to z = -3.5,
    where |r| is larger; with damping λ the step is -5.535 / (1 + λ), so λ = 1 and 10 (z = -0.77,
    1.50) lower the loss and λ ≤ 0.1 do not."""

    def residual(z):
        return jnp.arctan(z)

    def step_fn(z):
        return residual(z), jax.jacfwd(residual)(z), False

    z0 = jnp.asarray([2.0], jnp.float64 if jax.config.jax_enable_x64 else jnp.float32)
    r0, J0, _ = step_fn(z0)
    return residual, step_fn, z0, r0, J0, 0.5 * float(r0 @ r0)


def test_a_rejected_step_tries_its_stronger_dampings_as_one_batch():
    """After a rejected step, the line search runs the dampings λ × 10 … × 10⁴ in one batch
    beside the point they step from, takes the lowest (here λ = 1, as the one-by-one search's
    first success), and runs only that one with its tangents; where no candidate is below the
    point, nothing moves and the fit is told so."""
    residual, step_fn, z0, r0, J0, loss0 = _atan_problem()
    batches, tangent_runs = [], []

    def values(Z):
        batches.append(Z.shape[0])
        return jax.vmap(residual)(Z), np.zeros(Z.shape[0], bool)

    def counted(z):
        tangent_runs.append(float(z[0]))
        return step_fn(z)

    ok, z, r, J, lam, losses = cal.damped_step(counted, values, z0, r0, J0, 1e-3, loss0, line_search="batch")
    assert ok and batches == [5] and len(tangent_runs) == 2  # the rejected step, then the chosen one
    assert losses[0] == pytest.approx(loss0, rel=1e-6)
    assert cal.best_of_batch(losses) == 3 and losses[3] < losses[4] < losses[0] < losses[2]
    assert float(z[0]) == pytest.approx(2.0 - 5.535 / 2.0, abs=2e-3) and lam == pytest.approx(1.0 / 3.0)
    assert 0.5 * float(r @ r) < loss0 and float(J[0, 0]) == pytest.approx(1.0 / (1.0 + float(z[0]) ** 2), rel=1e-5)

    tangent_runs.clear()
    ok_s, z_s, *_ = cal.damped_step(counted, None, z0, r0, J0, 1e-3, loss0, line_search="sequential")
    assert ok_s and float(z_s[0]) == pytest.approx(float(z[0]), rel=1e-6) and len(tangent_runs) == 4

    def worse(Z):  # every candidate above the point stepped from
        return jnp.ones((Z.shape[0], 1)) * jnp.arange(1.0, Z.shape[0] + 1.0)[:, None], np.zeros(Z.shape[0], bool)

    ok_w, z_w, r_w, _, lam_w, losses_w = cal.damped_step(step_fn, worse, z0, r0, J0, 1e-3, loss0, line_search="batch")
    assert not ok_w and float(z_w[0]) == 2.0 and lam_w == 1e-3 and cal.best_of_batch(losses_w) is None
    assert cal.best_of_batch([1.0, float("nan"), 2.0]) is None and cal.best_of_batch([1.0, float("nan"), 0.5]) == 2
    with pytest.raises(ConfigError, match="--line-search"):
        cal.fit_once(cal.Trace(np.arange(3.0), np.zeros(3)), gauge_x=0.3, line_search="golden")


CALIBRATE_TABLE = """
[calibrate]
fit = ["a"]
init = { h = 0.1 }
bounds = { a = [0.02, 0.028] }
"""


def test_a_scenes_calibrate_table_gives_the_fits_defaults_and_bounds(tmp_path):
    """A scene file's [calibrate] table names what a fit fits, where it starts and what it
    keeps within, unless the call says otherwise; it survives the scene's round trip
    through its text; a malformed one, bounds the wrong way round, a start outside given
    bounds and a bound on a name the wave does not have get one-line errors. The shipped
    composite beach fits its paddle's gain and h."""
    from jsph import scene_file

    text = scenes.load("soliton").to_toml() + CALIBRATE_TABLE
    sc = scene_file.scene_from_toml(text, "cal.toml")
    assert sc.calibrate == {"fit": ["a"], "init": {"h": 0.1}, "bounds": {"a": [0.02, 0.028]}}
    assert scene_file.scene_from_toml(sc.to_toml()).calibrate == sc.calibrate
    assert cal.fit_settings(sc) == (("a",), {"h": 0.1}, {"a": (0.02, 0.028)})
    assert cal.fit_settings(sc, ("a", "h"), {"h": 0.11}, {"h": (0.09, 0.12)}) == (
        ("a", "h"),
        {"h": 0.11},
        {"a": (0.02, 0.028), "h": (0.09, 0.12)},
    )
    assert cal.fit_settings(scenes.load("soliton"))[0] == ("a", "h")
    assert cal.fit_settings(scenes.load("composite-beach"))[0] == ("gain", "h")
    with pytest.raises(ConfigError, match=r"\[calibrate\] fit = 'a': a list of parameter names"):
        scene_file.scene_from_toml(text.replace('fit = ["a"]', 'fit = "a"'))
    with pytest.raises(ConfigError, match=r"\[calibrate\] bounds.a = \[0.03, 0.02\]: needs \[lo, hi\] with lo < hi"):
        scene_file.scene_from_toml(text.replace("[0.02, 0.028]", "[0.03, 0.02]"))
    with pytest.raises(ConfigError, match=r"--bounds h=0:0.2: h is positive; needs 0 < lo < hi"):
        cal.fit_settings(sc, bounds={"h": (0.0, 0.2)})
    path = tmp_path / "cal.toml"
    path.write_text(text)
    t = np.linspace(0.05, 1.0, 40)
    trace = cal.Trace(t, 0.02 * np.exp(-(((t - 0.5) / 0.1) ** 2)))
    with pytest.raises(ConfigError, match=r"--init a=0.03: outside --bounds a=0.02:0.028"):
        cal.fit(trace, str(path), gauge_x=0.3, init={"a": 0.03}, overrides=SMALL)
    with pytest.raises(ConfigError, match=r"--bounds: \['gain'\] not a parameter of this scene's wave"):
        cal.fit(trace, str(path), gauge_x=0.3, init={"a": 0.025}, bounds={"gain": (0.5, 2.0)}, overrides=SMALL)


def test_a_fit_stops_on_its_bound_and_says_so(tmp_path):
    """A twin made at a = 0.03 m, fitted in a from 0.026 m with a kept below 0.028 m: the
    fit ends on the bound, and the result names a as bounded (its standard error is then
    no error bar)."""
    coarse = {**SMALL, "length": 0.4}
    fm = cal.forward_model("soliton", 0.1, 0.8, {"a": 0.03, "h": 0.1}, coarse, chunk_steps=20)
    eta, bad = cal.simulate(fm, 0.03, 0.1)
    assert not bool(bad) and float(jnp.max(eta)) > 0.01  # the crest reached the gauge
    trace = cal.Trace(fm.t[::4], np.asarray(eta)[::4])
    res = cal.fit(
        trace, "soliton", gauge_x=0.1, init={"a": 0.026, "h": 0.1}, fit_params=("a",),
        bounds={"a": (0.02, 0.028)}, overrides=coarse, max_iterations=4,
    )  # fmt: skip
    assert res.params["a"] == pytest.approx(0.028, abs=1e-9)
    assert res.at_bounds == ["a"] and res.to_json()["bounds"] == {"a": [0.02, 0.028]}
    assert res.loss_history[-1] < res.loss_history[0]
    # one free parameter: nothing to confound it with
    assert res.variance_inflation == {"a": pytest.approx(1.0)} and res.unconstrained == []
    assert res.to_json()["correlation"] == {"a": {"a": pytest.approx(1.0)}}


def test_calibrate_cli_reads_bounds(tmp_path, capsys):
    """--bounds NAME=LO:HI, repeated; a malformed one is named in a one-line error."""
    from jsph.cli import main

    csv = tmp_path / "g.csv"
    csv.write_text("t,eta\n" + "".join(f"{t},0\n" for t in np.linspace(0.05, 0.1, 10)))
    command = ["calibrate", "--trace", str(csv), "--gauge-x", "0.3", "--scene", "soliton", "--bounds"]
    for bad, says in (("h=0.2", "allowed NAME=LO:HI"), ("h=a:b", "allowed NAME=LO:HI"), ("h=0.3:0.2", "needs lo < hi")):
        assert main(command + [bad]) == 2
        assert f"--bounds {bad}: {says}" in capsys.readouterr().err


def test_the_viscositys_alpha_is_fitted_by_its_tangent_through_the_run():
    """With the artificial viscosity on, alpha is a parameter of the run: its forward-mode
    column of the Jacobian (pushed through the SPH steps, as a and h are) equals central
    differences of the residual, and it changes the gauge (the column is not zero).
    Fitting it where the run has no viscosity is refused in one line, before any run."""
    viscous = {**SMALL, "length": 0.6, "viscosity": True, "alpha": 0.05}
    fm = cal.forward_model("soliton", 0.3, 0.1, {"a": 0.03, "h": 0.1}, viscous, chunk_steps=20)
    t = np.asarray(fm.t[::4])
    trace = cal.Trace(t, np.zeros(len(t)))
    theta = {"a": 0.03, "h": 0.1, "alpha": 0.05, "t0": 0.0, "offset": 0.0}
    z0 = jnp.log(jnp.asarray([0.05]))
    assert float(cal.to_free(theta)["alpha"]) == pytest.approx(float(z0[0]))
    r, J, bad = jax.jit(cal.forward_jacobian_fn(fm, trace, ("alpha",), theta))(z0)
    assert not bool(bad) and float(jnp.max(jnp.abs(J))) > 1e-8  # m per unit log alpha
    residual = jax.jit(cal.residual_fn(fm, trace, ("alpha",), theta))
    # step 1e-4 in log alpha: the column is 1e-7 m, the run's round-off 1e-15 m (at 1e-6
    # the differences carried 1e-3 of round-off); truncation at 1e-4 is O(1e-8) relative
    step = 1e-4
    fd = (residual(z0 + step)[0] - residual(z0 - step)[0]) / (2 * step)
    np.testing.assert_allclose(J[:, 0], fd, rtol=1e-4, atol=1e-4 * float(jnp.max(jnp.abs(fd))))
    crest = cal.Trace(t, 0.02 * np.exp(-(((t - 0.05) / 0.02) ** 2)))
    with pytest.raises(
        ConfigError, match=r"--fit alpha: the run has no viscosity; switch it on \(--set viscosity=true\)"
    ):
        cal.fit(crest, "soliton", gauge_x=0.3, init={"a": 0.03, "h": 0.1}, fit_params=("a", "alpha"), overrides=SMALL)
    with pytest.raises(ConfigError, match=r"--bounds alpha=0:0.1: alpha is positive"):
        cal.fit_settings(scenes.load("soliton"), ("alpha",), None, {"alpha": (0.0, 0.1)})


def test_the_prediction_flume_is_the_laboratorys_downstream_of_its_piston():
    """calibration/composite_beach/prediction_flume.toml (a model-flume fit's Goring piston at
    the laboratory's x = piston_x) has the shipped composite-beach flume's bed and wall at every
    laboratory x downstream of the piston, for each case's piston position."""
    root = os.path.join(os.path.dirname(__file__), "..")
    lab = scenes.build("composite-beach", {"dx": 0.02725, "t_end": 0.01})
    for piston_x in (8.64, 10.06, 10.40):  # G4 - 4 m of cases a, b, c
        cfg = {"dx": 0.02725, "t_end": 0.01, "piston_x": piston_x}
        model = scenes.build(os.path.join(root, "calibration/composite_beach/prediction_flume.toml"), cfg)
        for x in np.linspace(piston_x + 0.01, 23.22, 60):
            expected = scenes.bed_at(lab.model.walls.walls, x, 1.0)
            assert scenes.bed_at(model.model.walls.walls, x - piston_x, 1.0) == pytest.approx(expected, abs=1e-9)
        assert float(np.max(model.state.x[:, 0])) < 23.23 - piston_x
        assert model.config.c0_factor == 6.0 and model.config.cfl == 1.2  # flume.toml's, as the fit ran
