import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jsph import scenes
from jsph import wavemaker as wm
from jsph.config import ConfigError


def test_regular_stroke_and_velocity():
    a, f = 0.01, 1.5
    t = jnp.linspace(0.0, 4.0, 4001)
    x, u = wm.regular_stroke(t, a, f)
    w = 2 * np.pi * f
    ramp = np.asarray(t) < 2 / f
    want = np.where(ramp, a * np.sin(w * np.asarray(t) / 8) * np.sin(w * np.asarray(t)), a * np.sin(w * np.asarray(t)))
    np.testing.assert_allclose(x, want, atol=1e-14)
    du = jax.vmap(jax.grad(lambda s: wm.regular_stroke(s, a, f)[0]))(t)
    np.testing.assert_allclose(u, du, atol=1e-12)
    # continuous at the end of the ramp
    x0, _ = wm.regular_stroke(jnp.asarray([2 / f - 1e-9, 2 / f + 1e-9]), a, f)
    assert abs(float(x0[1] - x0[0])) < 1e-9


@pytest.mark.parametrize("width", wm.GORING_WIDTHS)
@pytest.mark.parametrize("a, h", [(0.025, 0.1), (0.0864, 0.713), (0.06, 0.1)])
def test_goring_solves_its_equation(a, h, width):
    t = jnp.linspace(0.0, 6.0, 601)
    x, u = wm.goring_stroke(t, a, h, width=width)
    kappa, lam, c, amp = wm.goring_constants(a, h, width=width)
    res = x - amp * (jnp.tanh(kappa * (c * t - x) - kappa * lam) + jnp.tanh(kappa * lam))
    assert float(jnp.max(jnp.abs(res))) < 1e-10
    # total stroke: A (1 + tanh 3.8) exactly, which is 2A = 2a/(κh) to 0.05 %
    x_end, _ = wm.goring_stroke(jnp.asarray(200.0), a, h, width=width)
    np.testing.assert_allclose(float(x_end), float(amp) * (1 + np.tanh(3.8)), rtol=1e-10)
    np.testing.assert_allclose(float(x_end), 2 * a / (float(kappa) * h), rtol=1e-3)
    # velocity against a central difference of the stroke
    dt = 1e-5
    xp, _ = wm.goring_stroke(t + dt, a, h, width=width)
    xm, _ = wm.goring_stroke(t - dt, a, h, width=width)
    np.testing.assert_allclose(u, (xp - xm) / (2 * dt), atol=1e-8 * float(jnp.max(u)) + 1e-9)
    # the piston moves with the depth-averaged velocity c η/(h + η) of the sech² it is built
    # for, η taken at the piston: η = a sech²(κ(ct - x_b) - κλ)
    eta = a / np.cosh(float(kappa) * (float(c) * np.asarray(t) - np.asarray(x)) - float(kappa * lam)) ** 2
    np.testing.assert_allclose(u, float(c) * eta / (h + eta), rtol=1e-10, atol=1e-14)


def test_rayleigh_width_is_wider_by_sqrt_one_plus_a_over_h():
    a, h = 0.025, 0.1
    ratio = float(wm.goring_kappa(a, h, "kdv") / wm.goring_kappa(a, h, "rayleigh"))
    np.testing.assert_allclose(ratio, np.sqrt(1 + a / h), rtol=1e-14)
    # its stroke is longer by as much (2a/(κh)), and its crest starts further back (3.8/κ)
    x_k, _ = wm.goring_stroke(jnp.asarray(100.0), a, h)
    x_r, _ = wm.goring_stroke(jnp.asarray(100.0), a, h, width="rayleigh")
    np.testing.assert_allclose(float(x_r / x_k), np.sqrt(1 + a / h), rtol=1e-12)
    lag = wm.goring_crest_time(0.0, a, h, width="rayleigh") - wm.goring_crest_time(0.0, a, h)
    np.testing.assert_allclose(
        lag, 3.8 / float(wm.goring_kappa(a, h, "kdv")) * (np.sqrt(1 + a / h) - 1) / np.sqrt(9.81 * (h + a)), rtol=1e-12
    )
    with pytest.raises(ValueError, match="width = 'exact': allowed one of kdv, rayleigh"):
        wm.goring_kappa(a, h, "exact")  # the exact wave is no sech²: it has no κ


def test_the_soliton_scene_names_a_bad_width():
    with pytest.raises(ConfigError, match="'soliton_width' = 'stokes': allowed one of kdv, rayleigh, exact"):
        scenes.build("soliton", {"dx": 0.0125, "soliton_width": "stokes"})
    with pytest.raises(ConfigError, match=r"config key 'a' = 0.005: .*a/h = 0.05: allowed a in \[0.01, 0.07\] m"):
        scenes.build("soliton", {"dx": 0.0125, "a": 0.005, "soliton_width": "exact"})


@pytest.mark.parametrize("a, h", [(0.025, 0.1), (0.06, 0.1)])
def test_the_permanent_form_stroke_of_a_sech2_is_gorings(a, h):
    """Two constructions of one stroke: Newton's method on Goring's closed form, and the
    trapezoid integral x_b(θ) = ∫ η dθ / h of the profile on a grid (what the exact wave uses)."""
    kappa, lam, c, amp = wm.goring_constants(a, h)
    xi = jnp.linspace(-float(lam), float(lam) + 2.0, 20001)
    t = jnp.linspace(0.0, 6.0, 301)
    x, u = wm.permanent_form_stroke(t, xi, a / jnp.cosh(kappa * xi) ** 2, c, h)
    x_g, u_g = wm.goring_stroke(t, a, h)
    assert float(jnp.max(jnp.abs(x - x_g))) < 1e-6 * float(amp)
    assert float(jnp.max(jnp.abs(u - u_g))) < 1e-6 * float(jnp.max(u_g))


@pytest.mark.parametrize("e", [0.1, 0.25, 0.3, 0.45, 0.7])
def test_the_exact_stroke_carries_the_tabulated_wave(e):
    """The exact wave's stroke moves the tabulated mass (a column of the table the stroke is not
    built from: (1/h) ∫ η dx; the front ahead of sech²(3.8) a is left out, < 0.2 %), at the
    tabulated celerity; between tabulated profiles (a/h = 0.25, 0.45) too; the piston moves
    with c η/(h + η) of the profile at its place."""
    h = 0.1
    table = np.genfromtxt(wm_data("exact_solitary_wave_euler_table.csv"), delimiter=",", names=True)
    row = int(np.argmin(np.abs(table["a_over_h"] - e)))
    lam, c, stroke = wm.exact_constants(e * h, h)
    np.testing.assert_allclose(stroke, table["mass_exact"][row] * h, rtol=2e-3)
    np.testing.assert_allclose(c, table["Fr_exact_Euler"][row] * np.sqrt(9.81 * h), rtol=1e-12)
    t = jnp.linspace(0.0, 2.0 * lam / c + 1.0, 2001)
    x, u = wm.solitary_stroke(t, e * h, h, width="exact")
    assert float(x[0]) == 0.0 and bool(jnp.all(jnp.diff(x) >= 0))
    np.testing.assert_allclose(float(x[-1]), stroke, rtol=1e-12)
    xi, eta, _ = wm.exact_profile(jnp.asarray(e * h), jnp.asarray(h))
    at = jnp.interp(c * t - x + xi[0], xi, eta)  # η at the piston, θ = ct − x_b + ξ_front
    np.testing.assert_allclose(u, c * at / (h + at), atol=2e-3 * float(jnp.max(u)))
    assert wm.solitary_crest_time(1.0, e * h, h, width="exact") == pytest.approx((1.0 + lam) / c)


def wm_data(name):
    from jsph import data

    return data.path(f"solitary_wave_exact/{name}")


def test_exact_stroke_derivatives_in_a_and_h():
    """Forward and reverse mode against central differences, at an a/h between the table's rows
    (its half-widths and celerities are linear between rows 0.05 apart in a/h: on a row the
    derivative is one-sided)."""
    t = jnp.linspace(0.5, 3.0, 11)
    front = wm.exact_front(0.027, 0.1)

    def stroke(p):
        return wm.exact_stroke(t, p[0], p[1], front=front)[0]

    p = jnp.asarray([0.027, 0.1])
    jac_f = jax.jacfwd(stroke)(p)
    eps = 1e-7
    fd = jnp.stack([(stroke(p + eps * e) - stroke(p - eps * e)) / (2 * eps) for e in jnp.eye(2)], axis=1)
    np.testing.assert_allclose(jac_f, fd, rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(jax.jacrev(stroke)(p), jac_f, rtol=1e-10, atol=1e-14)


def test_goring_derivatives_in_a_and_h():
    t = jnp.linspace(0.5, 3.0, 11)

    def stroke(p):
        return wm.goring_stroke(t, p[0], p[1])[0]

    p = jnp.asarray([0.025, 0.1])
    jac_f = jax.jacfwd(stroke)(p)
    jac_r = jax.jacrev(stroke)(p)
    eps = 1e-7
    fd = jnp.stack([(stroke(p + eps * e) - stroke(p - eps * e)) / (2 * eps) for e in jnp.eye(2)], axis=1)
    np.testing.assert_allclose(jac_f, fd, rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(jac_r, jac_f, rtol=1e-10, atol=1e-14)


def test_series_stroke():
    ts = np.linspace(0, 1, 101)
    st = wm.series_stroke(ts, 0.3 + 0.1 * ts**2)
    x, u = st(jnp.asarray([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(x, [0.0, 0.025, 0.1], atol=1e-12)
    np.testing.assert_allclose(u[1], 0.1, rtol=1e-9)
    with pytest.raises(ValueError, match="strictly increasing"):
        wm.series_stroke([0.0, 0.1, 0.1], [0, 0, 0])


def test_damping_factor():
    x = jnp.asarray([0.0, 2.0, 2.5, 3.0])
    np.testing.assert_allclose(wm.damping_factor(x, 3.0, 1.0), [1.0, 1.0, 0.5, 0.0], atol=1e-12)


def test_dispersion_against_the_papers_theory():
    # Lu et al. (2021), Table 1: linear theory at H = 0.3 m
    for f, want in [(1.25, 0.962), (1.5, 0.689), (1.75, 0.509), (2.0, 0.390)]:
        assert abs(wm.linear_wavelength(1 / f, 0.3) - want) < 0.0015
    wl = wm.linear_wavelength(0.8, 0.3)
    assert abs(wl - 9.81 * 0.8**2 / (2 * np.pi) * np.tanh(2 * np.pi * 0.3 / wl)) < 1e-12
    assert wm.third_order_wavelength(0.8, 0.3, 0.02) > wl
    assert abs(wm.third_order_wavelength(0.8, 0.3, 1e-6) - wl) < 1e-9


def test_piston_transfer_has_its_shallow_and_deep_limits():
    """H/S → kh in shallow water (the piston pushes the whole column: H/S = kh) and → 2 in
    deep water; at 1.25 Hz in 0.3 m, 1.66 (the regular-waves flume)."""
    assert abs(wm.piston_transfer(2 * np.pi / 1e-3, 1.0) / 1e-3 - 1) < 1e-5
    assert abs(wm.piston_transfer(0.1, 10.0) - 2.0) < 1e-12
    assert abs(wm.piston_transfer(wm.linear_wavelength(0.8, 0.3), 0.3) - 1.664) < 2e-3
