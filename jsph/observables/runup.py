"""Run-up on a straight wall, vertical or sloping (a beach): ``/runup/{t, eta}``.

The highest particle within one spacing of the wall, plus half a spacing (the top of its
cell), minus the still-water level h; the wall's foot minus h when no fluid touches it. On a
vertical wall "within one spacing" is |x - x_wall| < δx (the wall may move: a piston); on a
sloping wall at rest it is the distance to the wall's segment. Lengths in m.
"""

from __future__ import annotations

import jax.numpy as jnp

from jsph.observables.core import Fields, Observable, Observers, Panel, Series, lines_panel, wall_title

Array = jnp.ndarray


def runup(x: Array, wall_x: Array, dx: float, bed: float, h: float) -> Array:
    """Run-up (m) above ``h`` at the vertical wall at ``wall_x`` (m)."""
    touching = jnp.abs(x[:, 0] - wall_x) < dx
    return _top(x, touching, dx, bed, h)


def runup_on_segment(x: Array, ends: tuple, dx: float, bed: float, h: float) -> Array:
    """Run-up (m) above ``h`` on the straight wall from ``ends[0]`` to ``ends[1]`` (m): the
    particles within ``dx`` of the segment touch it."""
    a = jnp.asarray(ends[0], x.dtype)
    ab = jnp.asarray(ends[1], x.dtype) - a
    s = jnp.clip(jnp.sum((x - a[None, :]) * ab[None, :], axis=1) / jnp.sum(ab * ab), 0.0, 1.0)
    d2 = jnp.sum((x - a[None, :] - s[:, None] * ab[None, :]) ** 2, axis=1)
    return _top(x, d2 < dx * dx, dx, bed, h)


def _top(x: Array, touching: Array, dx: float, bed: float, h: float) -> Array:
    top = jnp.max(jnp.where(touching, x[:, 1], -jnp.inf))
    return jnp.where(jnp.isfinite(top), jnp.maximum(top + 0.5 * dx, bed), bed) - h


class Runup(Observable):
    """``runup`` [] (m)."""

    name = "runup"

    def present(self, obs: Observers) -> bool:
        return obs.runup_wall is not None

    def measure(self, obs: Observers, fields: Fields) -> dict:
        if obs.runup_segment is not None:
            return {"runup": runup_on_segment(fields.x, obs.runup_segment, obs.dx, obs.runup_bed, obs.h)}
        return {"runup": runup(fields.x, fields.wall_points[obs.runup_wall, 0], obs.dx, obs.runup_bed, obs.h)}

    def series(self, obs: Observers, dt: float) -> list[Series]:
        return [Series("runup", {"wall": obs.wall_name(obs.runup_wall)}, (("eta", "runup", ()),))]

    def panels(self, f) -> list[Panel]:
        if "runup" not in f:
            return []
        g = f["runup"]
        return [lines_panel("wall", [(None, g["t"][()], g["eta"][()])], "run-up (m)", wall_title(g))]
