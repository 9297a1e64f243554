import jax
import jax.numpy as jnp
import numpy as np

from jsph.integrate import rk4_step, time_step


def test_rk4_is_fourth_order():
    a = jnp.asarray([[0.0, 1.0], [-4.0, -0.3]])
    y0 = jnp.asarray([1.0, 0.5])
    t_end = 2.0
    exact = jax.scipy.linalg.expm(a * t_end) @ y0

    def rhs(t, y, args):
        return a @ y

    errs, dts = [], []
    for n in (20, 40, 80, 160):
        dt = t_end / n
        y = y0
        for k in range(n):
            y = rk4_step(rhs, k * dt, y, dt)
        errs.append(float(jnp.linalg.norm(y - exact)))
        dts.append(dt)
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert abs(slope - 4.0) < 0.3


def test_rk4_on_a_pytree_and_time_dependence():
    # dy/dt = t: y(1) = 1/2 exactly for RK4 (a polynomial of degree < 4).
    def rhs(t, y, args):
        return {"a": jnp.ones(2) * t, "b": -y["b"]}

    y = {"a": jnp.zeros(2), "b": jnp.ones(())}
    for k in range(10):
        y = rk4_step(rhs, k * 0.1, y, 0.1)
    np.testing.assert_allclose(y["a"], 0.5, rtol=1e-13)
    np.testing.assert_allclose(y["b"], np.exp(-1.0), rtol=1e-6)


def test_time_step_from_cfl():
    assert abs(float(time_step(0.5, 0.0133, 10.0)) - 0.5 * 0.0133 / 10.0) < 1e-15
