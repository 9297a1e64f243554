"""Smoothing kernels in 2D.

A kernel is a pair of pure functions of the pair distance ``r`` (m) and the smoothing
length ``eps`` (m): ``w(r, eps)`` (1/m²), normalised so that its integral over the plane
is 1, and ``grad_factor(r, eps)`` = -(1/r) dW/dr (1/m⁴), so that
``∇_i W(|x_i - x_j|) = grad_factor · (x_j - x_i)``. The support radius is
``support * eps``.

References:
  Colagrossi & Landrini (2003), J. Comput. Phys. 191: the truncated Gaussian.
  Wendland (1995), Adv. Comput. Math. 4: the C2 function (here with support 2 eps).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import jax.numpy as jnp

Array = jnp.ndarray


class Kernel(NamedTuple):
    """A 2D smoothing kernel.

    Attributes:
      name: the kernel's name in a configuration.
      support: support radius in units of eps (W = 0 for r >= support * eps).
      w: ``w(r, eps) -> W`` (1/m²).
      grad_factor: ``grad_factor(r, eps) -> -(1/r) dW/dr`` (1/m⁴), finite at r = 0.
      stable_cfl: the largest CFL = δt c0 / eps a run accepts with this kernel (RK4's measured
        limit less a margin; ``allow_unstable_cfl`` overrides it).
    """

    name: str
    support: float
    w: Callable[[Array, float], Array]
    grad_factor: Callable[[Array, float], Array]
    stable_cfl: float


_GAUSS_CUT = 3.0
_EXP_CUT = math.exp(-(_GAUSS_CUT**2))
# W ∝ exp(-s) - exp(-9) (50.5 - 10 s + s²/2), s = q² = (r/ε)²: zero at s = 9 with its first
# and second derivatives. ∫_0^{3ε} 2πr W dr = π ε² ∫_0^9 (...) ds = π ε² (1 - 172 exp(-9)).
_GAUSS_NORM = 1.0 / (math.pi * (1.0 - 172.0 * _EXP_CUT))


def _gaussian_w(r: Array, eps: float) -> Array:
    q2 = (r / eps) ** 2
    inside = q2 < _GAUSS_CUT**2
    return jnp.where(inside, _GAUSS_NORM / eps**2 * (jnp.exp(-q2) - _EXP_CUT * (50.5 - 10.0 * q2 + 0.5 * q2**2)), 0.0)


def _gaussian_grad_factor(r: Array, eps: float) -> Array:
    q2 = (r / eps) ** 2
    inside = q2 < _GAUSS_CUT**2
    return jnp.where(inside, 2.0 * _GAUSS_NORM / eps**4 * (jnp.exp(-q2) - _EXP_CUT * (10.0 - q2)), 0.0)


def truncated_gaussian() -> Kernel:
    """Gaussian cut at 3 eps, corrected to vanish there with its first two derivatives
    (after Colagrossi & Landrini 2003, whose shifted form leaves a jump of 9·10⁻⁴ of the
    peak in ∇W at the cut).

    W(r) = [exp(-s) - exp(-9) (50.5 - 10 s + s²/2)] / (π eps² (1 - 172 exp(-9))),
    s = q² = (r/eps)² < 9.

    W, ∇W and the derivative of ∇W are continuous at 3 eps, so a pair entering or leaving
    the support changes neither a force nor the force's derivative abruptly: the simulation
    is a continuously differentiable map of its inputs (positions, a, h), and the tangent
    dynamics that forward-mode derivatives integrate are continuous too. (With only W and
    ∇W continuous, every pair crossing the cut put a kink in the step map; in still water,
    where pairs creep across the cut by 10⁻⁸ m a step, the kinks lie 10⁻⁸ m apart in h and
    central differences in h never converged to the derivative.) The correction is
    exp(-9) (50.5 - 10 s + s²/2) ≤ 6.2·10⁻³ of the peak.
    """
    return Kernel("gaussian", _GAUSS_CUT, _gaussian_w, _gaussian_grad_factor, stable_cfl=1.2)


_WENDLAND_NORM = 7.0 / (4.0 * math.pi)


def _wendland_w(r: Array, eps: float) -> Array:
    q = r / eps
    t = jnp.clip(1.0 - 0.5 * q, 0.0, None)
    return _WENDLAND_NORM / eps**2 * t**4 * (2.0 * q + 1.0)


def _wendland_grad_factor(r: Array, eps: float) -> Array:
    # dW/dr = norm/eps³ · (-5 q) (1 - q/2)³  =>  -(1/r) dW/dr = 5 norm/eps⁴ (1 - q/2)³
    q = r / eps
    t = jnp.clip(1.0 - 0.5 * q, 0.0, None)
    return 5.0 * _WENDLAND_NORM / eps**4 * t**3


def wendland_c2() -> Kernel:
    """Wendland C2 in 2D with support 2 eps: W = 7/(4π eps²) (1 - q/2)⁴ (2q + 1), q = r/eps."""
    return Kernel("wendland", 2.0, _wendland_w, _wendland_grad_factor, stable_cfl=1.0)


KERNELS = {"gaussian": truncated_gaussian, "wendland": wendland_c2}
