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
    """One explicit Runge–Kutta step of size ``dt`` from ``(t, y)``."""
    ks: list[PyTree] = []
    for a_s, c_s in zip(tableau.a, tableau.c):
        y_s = _axpy(y, dt, a_s, ks)
        ks.append(rhs(t + c_s * dt, y_s, args))
    return _axpy(y, dt, tableau.b, ks)


def rk4_step(rhs, t, y, dt, args=None):
    """One classical fourth-order Runge–Kutta step (see :func:`rk_step`)."""
    return rk_step(RK4, rhs, t, y, dt, args)


def time_step(cfl: float, eps: float, c0: Any) -> Any:
    """Fixed time step (s) from CFL = δt c0 / eps."""
    return cfl * eps / jnp.asarray(c0)
