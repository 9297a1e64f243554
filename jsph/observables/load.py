"""The load on a vertical wall from its pressure: ``/wall/{t, force, p_max, moment}``.

The wall's fitted pressure (:mod:`jsph.observables.wall`) on a line of points every δx up the
wall gives the maximum pressure, the horizontal force per metre of span, F = Σ_k p_k δx
(N/m), and its overturning moment about the wall's foot, M = Σ_k p_k (y_k - y_foot) δx
(N m/m); the force acts at M / F above the foot. (The wall's reaction,
:mod:`jsph.observables.reaction`, is the load the fluid's momentum balance sees.)
"""

from __future__ import annotations

import jax.numpy as jnp

from jsph.observables.core import Fields, Observable, Observers, Panel, Series, lines_panel, wall_title


class WallLoad(Observable):
    """``force`` [] (N/m), ``moment`` [] (N m/m, about the wall's foot), ``p_max`` [] (Pa)."""

    name = "wall"
    reads_wall = True

    def present(self, obs: Observers) -> bool:
        return obs.probe_wall is not None and obs.wall_line is not None

    def measure(self, obs: Observers, fields: Fields) -> dict:
        n = len(obs.wall_samples()[0])
        pw, y = fields.wall[n:], fields.wall_points_at[n:, 1]
        step = (obs.wall_line[1] - obs.wall_line[0]) / obs.wall_line_points
        return {
            "force": jnp.sum(pw) * step,
            "moment": jnp.sum(pw * (y - obs.wall_line[0])) * step,
            "p_max": jnp.max(pw),
        }

    def series(self, obs: Observers, dt: float) -> list[Series]:
        attrs = {"y_bottom": obs.wall_line[0], "y_top": obs.wall_line[1], "wall": obs.wall_name(obs.probe_wall)}
        return [Series("wall", attrs, (("force", "force", ()), ("p_max", "p_max", ()), ("moment", "moment", ())))]

    def panels(self, f) -> list[Panel]:
        if "wall" not in f:
            return []
        g = f["wall"]
        return [lines_panel("wall", [(None, g["t"][()], g["force"][()])], "force (N/m)", wall_title(g))]
