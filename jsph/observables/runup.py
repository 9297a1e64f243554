"""Run-up on a vertical wall: ``/runup/{t, eta}``.

The highest particle within one spacing of the wall, plus half a spacing (the top of its
cell), minus the still-water level h; the bed's height there minus h when no fluid touches
the wall. Lengths in m.
"""

from __future__ import annotations

import jax.numpy as jnp

from jsph.observables.core import Fields, Observable, Observers, Panel, Series

Array = jnp.ndarray


def runup(x: Array, wall_x: Array, dx: float, bed: float, h: float) -> Array:
    """Run-up (m) above ``h`` at the vertical wall at ``wall_x`` (m)."""
    touching = jnp.abs(x[:, 0] - wall_x) < dx
    top = jnp.max(jnp.where(touching, x[:, 1], -jnp.inf))
    return jnp.where(jnp.isfinite(top), jnp.maximum(top + 0.5 * dx, bed), bed) - h


class Runup(Observable):
    """``runup`` [] (m)."""

    name = "runup"

    def present(self, obs: Observers) -> bool:
        return obs.runup_wall is not None

    def measure(self, obs: Observers, fields: Fields) -> dict:
        return {"runup": runup(fields.x, fields.wall_points[obs.runup_wall, 0], obs.dx, obs.runup_bed, obs.h)}

    def series(self, obs: Observers, dt: float) -> list[Series]:
        return [Series("runup", {"wall": obs.wall_name(obs.runup_wall)}, (("eta", "runup", ()),))]

    def panels(self, f) -> list[Panel]:
        if "runup" not in f:
            return []
        g = f["runup"]
        t, eta, wall = g["t"][()], g["eta"][()], g.attrs.get("wall", "")

        def draw(fig, ax):
            ax.plot(t, eta, lw=1)
            ax.set_ylabel("run-up (m)")

        return [Panel("wall", draw, 3.0, f"the {wall} wall" if wall else "the wall")]
