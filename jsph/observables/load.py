"""The load on a straight wall from its pressure: ``/wall/{t, force, p_max, moment}``.

The wall's fitted pressure (:mod:`jsph.observables.wall`) on a line of points every δx along
the wall from its foot gives the maximum pressure, the normal force per metre of span,
F = Σ_k p_k δs (N/m; the horizontal force on a vertical wall), acting along the wall's
normal from the fluid into it (the group's ``normal`` attribute), and its moment about the
wall's foot, M = Σ_k p_k s_k δs (N m/m, s_k the distance along the wall from the foot; y_k −
y_foot on a vertical wall); the force acts at M / F from the foot. A vertical wall may move
(the line moves with it); a sloping or a level wall is at rest. (The wall's reaction,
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
        pw = fields.wall[n:]
        step = obs.wall_line_length / obs.wall_line_points
        if obs.wall_segment is None:  # a vertical wall: heights above its foot, as it moves
            arm = fields.wall_points_at[n:, 1] - obs.wall_line[0]
        else:
            arm = jnp.asarray(obs.wall_line_s(), pw.dtype)
        return {"force": jnp.sum(pw) * step, "moment": jnp.sum(pw * arm) * step, "p_max": jnp.max(pw)}

    def series(self, obs: Observers, dt: float) -> list[Series]:
        attrs = {
            "y_bottom": obs.wall_line[0],
            "y_top": obs.wall_line[1],
            "wall": obs.wall_name(obs.probe_wall),
            "normal": obs.wall_normal,
            "length": obs.wall_line_length,
        }
        return [Series("wall", attrs, (("force", "force", ()), ("p_max", "p_max", ()), ("moment", "moment", ())))]

    def panels(self, f) -> list[Panel]:
        if "wall" not in f:
            return []
        g = f["wall"]
        return [lines_panel("wall", [(None, g["t"][()], g["force"][()])], "force (N/m)", wall_title(g))]
