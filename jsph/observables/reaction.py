"""The walls' reaction: ``/reaction/WALL/{t, fx, fy, moment}``.

For each recorded wall, the force (N/m) and the moment about its foot (its lowest vertex,
N m/m, anticlockwise positive) that the fluid exerts on it through its ghosts and its contact
force, the step's RK4-weighted mean, so that times δt it is the step's impulse. It is summed
in the step's own pair pass (:func:`jsph.solver.rhs_and_reaction`) and carried out of the
step by the driver as ``reaction`` [walls, 3]; this kind has no measure of its own.
"""

from __future__ import annotations

from jsph.observables.core import Observable, Observers, Panel, Series

COMPONENTS = ("fx", "fy", "moment")


class Reaction(Observable):
    """``reaction`` [walls, 3] (fx, fy in N/m, moment in N m/m), from the step."""

    name = "reaction"

    def present(self, obs: Observers) -> bool:
        return bool(obs.reaction_walls)

    def series(self, obs: Observers, dt: float) -> list[Series]:
        out = []
        for k, wall in enumerate(obs.reaction_walls):
            name = obs.wall_name(wall)
            columns = tuple((c, "reaction", (k, i)) for i, c in enumerate(COMPONENTS))
            out.append(Series(f"reaction/{name}", {"wall": name}, columns))
        return out

    def panels(self, f) -> list:
        if "reaction" not in f or not len(f["reaction"]):
            return []
        walls = [(name, f["reaction"][name]) for name in f["reaction"]]
        lines = [(name, g["t"][()], g["fx"][()], g["fy"][()], g["moment"][()]) for name, g in walls]

        def forces(fig, ax):
            for k, (name, t, fx, fy, _) in enumerate(lines):
                ax.plot(t, fx, color=f"C{k}", lw=1, label=f"{name}: fx")
                ax.plot(t, fy, color=f"C{k}", lw=1, ls="--", label=f"{name}: fy")
            ax.set_ylabel("force on the wall (N/m)")
            ax.legend(fontsize=8)

        def moments(fig, ax):
            for k, (name, t, _, _, m) in enumerate(lines):
                ax.plot(t, m, color=f"C{k}", lw=1, label=name)
            ax.set_ylabel("moment about its foot (N m/m)")
            ax.legend(fontsize=8)

        return [Panel("reaction", forces, 3.0, "the walls' reaction"), Panel("reaction", moments, 3.0)]
