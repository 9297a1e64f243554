"""Explicit Runge–Kutta steps over any right-hand side, by Butcher tableau.

The integrator knows nothing of SPH: ``rhs(t, y, args) -> dy/dt`` where ``y`` is any pytree
of arrays. A step is a pure function and is differentiable.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp

PyTree = Any


class ButcherTableau(NamedTuple):
    """Coefficients of an explicit Runge–Kutta method.

    Attributes:
      a: lower-triangular stage coefficients, ``a[s]`` has ``s`` entries.
      b: weights of the stages in the step.
      c: stage times as fractions of the step.
      order: the method's order of accuracy.
    """

    a: tuple[tuple[float, ...], ...]
    b: tuple[float, ...]
    c: tuple[float, ...]
    order: int


RK4 = ButcherTableau(
    a=((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)),
    b=(1 / 6, 1 / 3, 1 / 3, 1 / 6),
    c=(0.0, 0.5, 0.5, 1.0),
    order=4,
)

EULER = ButcherTableau(a=((),), b=(1.0,), c=(0.0,), order=1)


def _axpy(y: PyTree, dt: Any, coeffs: tuple[float, ...], ks: list[PyTree]) -> PyTree:
    """y + dt Σ coeffs[s] ks[s], skipping zero coefficients."""
    terms = [(c, k) for c, k in zip(coeffs, ks) if c != 0.0]
    if not terms:
        return y

    def combine(y_leaf, *k_leaves):
        acc = sum(c * k for (c, _), k in zip(terms, k_leaves))
        return y_leaf + (dt * acc).astype(y_leaf.dtype)

    return jax.tree_util.tree_map(combine, y, *[k for _, k in terms])


def rk_step(
    tableau: ButcherTableau,
    rhs: Callable[[Any, PyTree, Any], PyTree],
    t: Any,
    y: PyTree,
    dt: Any,
    args: Any = None,
) -> PyTree:
    """One explicit Runge–Kutta step of size ``dt`` from ``(t, y)``.

    A tableau whose stages each use only the one before (RK4, Euler) runs its stages in a
    ``lax.scan``, so the right-hand side is compiled once, not once per stage.
    """
    if _chained(tableau):
        return _chained_step(tableau, rhs, t, y, dt, args)
    ks: list[PyTree] = []
    for a_s, c_s in zip(tableau.a, tableau.c):
        y_s = _axpy(y, dt, a_s, ks)
        ks.append(rhs(t + c_s * dt, y_s, args))
    return _axpy(y, dt, tableau.b, ks)


def _chained(tableau: ButcherTableau) -> bool:
    return len(tableau.b) > 1 and all(all(c == 0.0 for c in a_s[:-1]) for a_s in tableau.a)


def _chained_step(tableau: ButcherTableau, rhs, t, y, dt, args) -> PyTree:
    """The step of a tableau where stage s reads only stage s - 1: y_s = y + δt a_s k_{s-1}."""
    dt = jnp.asarray(dt)
    c = jnp.asarray(tableau.c, dt.dtype)
    b = jnp.asarray(tableau.b, dt.dtype)
    a_next = jnp.asarray([a_s[-1] for a_s in tableau.a[1:]] + [0.0], dt.dtype)
    tmap = jax.tree_util.tree_map

    def stage(carry, s):
        y_s, acc = carry
        k = rhs(t + c[s] * dt, y_s, args)
        acc = tmap(lambda a, kk: a + b[s] * kk, acc, k)
        y_next = tmap(lambda y0, kk: y0 + (dt * a_next[s] * kk).astype(y0.dtype), y, k)
        return (y_next, acc), None

    acc0 = tmap(lambda leaf: jnp.zeros(leaf.shape, jnp.result_type(leaf, dt)), y)
    (_, acc), _ = jax.lax.scan(stage, (y, acc0), jnp.arange(len(tableau.b)))
    return tmap(lambda y0, a: y0 + (dt * a).astype(y0.dtype), y, acc)


def rk4_step(rhs, t, y, dt, args=None):
    """One classical fourth-order Runge–Kutta step (see :func:`rk_step`)."""
    return rk_step(RK4, rhs, t, y, dt, args)


def time_step(cfl: float, eps: float, c0: Any) -> Any:
    """Fixed time step (s) from CFL = δt c0 / eps."""
    return cfl * eps / jnp.asarray(c0)
