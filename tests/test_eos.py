import jax.numpy as jnp
import numpy as np

from jsph import eos


def test_round_trip():
    e = eos.Tait(1000.0, 15.0, 7.0)
    rho = jnp.linspace(950.0, 1050.0, 101)
    np.testing.assert_allclose(eos.density(e, eos.pressure(e, rho)), rho, rtol=1e-13)
    p = jnp.linspace(-1e4, 5e4, 61)
    np.testing.assert_allclose(eos.pressure(e, eos.density(e, p)), p, atol=1e-8)


def test_sound_speed_is_sqrt_dp_drho():
    e = eos.Tait(1000.0, 12.0, 7.0)
    rho = jnp.linspace(980.0, 1020.0, 9)
    h = 1e-4
    dpdrho = (eos.pressure(e, rho + h) - eos.pressure(e, rho - h)) / (2 * h)
    np.testing.assert_allclose(eos.sound_speed(e, rho), jnp.sqrt(dpdrho), rtol=1e-8)
    np.testing.assert_allclose(eos.sound_speed(e, rho), 12.0 * (rho / 1000.0) ** 3, rtol=1e-13)


def test_hydrostatic_density():
    e = eos.Tait(1000.0, 20.0, 7.0)
    d = jnp.asarray([0.0, 0.5, 1.0])
    np.testing.assert_allclose(eos.pressure(e, eos.hydrostatic_density(e, 9.81, d)), 1000.0 * 9.81 * d, rtol=1e-12)


def test_internal_energy_is_the_work_of_compression():
    """de/dρ = p/ρ² (by autodiff), e(ρ0) = 0, and e ≈ p²/(2 ρ0² c0²) for small compression."""
    import jax

    e = eos.Tait(1000.0, 15.0, 7.0)
    rho = jnp.linspace(990.0, 1010.0, 11)
    dedrho = jax.vmap(jax.grad(lambda r: eos.internal_energy(e, r)))(rho)
    np.testing.assert_allclose(dedrho, eos.pressure(e, rho) / rho**2, rtol=1e-10, atol=1e-14)
    assert float(eos.internal_energy(e, jnp.asarray(1000.0))) == 0.0
    small = jnp.asarray(1000.1)
    p = eos.pressure(e, small)
    np.testing.assert_allclose(eos.internal_energy(e, small), p**2 / (2 * 1000.0**2 * 15.0**2), rtol=1e-3)
