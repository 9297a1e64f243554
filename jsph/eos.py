"""Tait equation of state for a weakly compressible liquid.

P = ρ0 c0² / γ · ((ρ/ρ0)^γ - 1), with local sound speed c = c0 (ρ/ρ0)^((γ-1)/2)
(Lu et al. 2021, eq. 1 and the text under eq. 4). Pressures in Pa, densities in kg/m³,
speeds in m/s.
"""

from __future__ import annotations

from typing import NamedTuple

import jax.numpy as jnp

Array = jnp.ndarray


class Tait(NamedTuple):
    """Parameters of the Tait law. Any field may be a traced array.

    Attributes:
      rho0: reference density at the free surface (kg/m³).
      c0: numerical sound speed (m/s).
      gamma: polytropic exponent (dimensionless, 7 for water).
    """

    rho0: float = 1000.0
    c0: float = 10.0
    gamma: float = 7.0


def pressure(eos: Tait, rho: Array) -> Array:
    """Pressure (Pa) of density ``rho`` (kg/m³)."""
    return eos.rho0 * eos.c0**2 / eos.gamma * ((rho / eos.rho0) ** eos.gamma - 1.0)


def density(eos: Tait, p: Array) -> Array:
    """Density (kg/m³) of pressure ``p`` (Pa): the inverse of :func:`pressure`.

    Pressures below the Tait law's floor -ρ0 c0²/γ (zero density) are clipped to a
    density of 1e-6 ρ0 so the result stays finite.
    """
    base = 1.0 + eos.gamma * p / (eos.rho0 * eos.c0**2)
    return eos.rho0 * jnp.clip(base, 1e-6, None) ** (1.0 / eos.gamma)


def sound_speed(eos: Tait, rho: Array) -> Array:
    """Local sound speed c = sqrt(dP/dρ) = c0 (ρ/ρ0)^((γ-1)/2) (m/s)."""
    return eos.c0 * (rho / eos.rho0) ** (0.5 * (eos.gamma - 1.0))


def internal_energy(eos: Tait, rho: Array) -> Array:
    """Elastic energy per unit mass (J/kg) stored by compressing to ``rho``: e = ∫_{ρ0}^{ρ} p/ρ'² dρ'
    = (B/ρ0) [((ρ/ρ0)^(γ-1) - 1)/(γ - 1) + ρ0/ρ - 1], B = ρ0 c0²/γ. With it, kinetic +
    potential + Σ m e is the energy a weakly compressible inviscid flow conserves."""
    b = eos.rho0 * eos.c0**2 / eos.gamma
    r = rho / eos.rho0
    return b / eos.rho0 * ((r ** (eos.gamma - 1.0) - 1.0) / (eos.gamma - 1.0) + 1.0 / r - 1.0)


def hydrostatic_density(eos: Tait, g: float, depth: Array) -> Array:
    """Density (kg/m³) at ``depth`` (m) below the free surface in still water: P = ρ0 g depth."""
    return density(eos, eos.rho0 * g * depth)
