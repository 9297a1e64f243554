"""Global diagnostics of a fluid state: mass, energies, extreme speed and density.

Also the number of particles put back from behind a wall in each step. All per metre of
span (2D): mass in kg/m, energies in J/m, speeds in m/s, densities in kg/m³. Potential
energy is Σ m g y, measured from y = 0.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import jax.numpy as jnp

Array = jnp.ndarray

NAMES = ("mass", "kinetic_energy", "potential_energy", "max_speed", "min_rho", "max_rho", "wall_reflections")


class Diagnostics(NamedTuple):
    t: Array
    mass: Array
    kinetic_energy: Array
    potential_energy: Array
    max_speed: Array
    min_rho: Array
    max_rho: Array
    wall_reflections: Array


def diagnostics(state: Any, t: Array, params: Any, gravity: bool, reflections: Array) -> Diagnostics:
    """Diagnostics of ``state`` (a :class:`jsph.solver.State`) at time ``t`` (s).

    ``reflections`` is the number of particles put back into the domain in the step that
    produced ``state`` (see :func:`jsph.walls.reflect_into_domain`).
    """
    m = params.mass
    speed2 = jnp.sum(state.u**2, axis=-1)
    pe = jnp.sum(m * params.physics.g * state.x[:, 1]) if gravity else jnp.zeros((), m.dtype)
    return Diagnostics(
        t=t,
        mass=jnp.sum(m),
        kinetic_energy=0.5 * jnp.sum(m * speed2),
        potential_energy=pe,
        max_speed=jnp.sqrt(jnp.max(speed2)),
        min_rho=jnp.min(state.rho),
        max_rho=jnp.max(state.rho),
        wall_reflections=reflections,
    )
