"""Sound speed: c0 from 5 to 40 √(gH) (H = 2 m, the column) in the dam break: the
compressibility error of the flow against its cost. A run's error is its difference from the
stiffest run (the incompressible limit) in the kinetic energy and the front at 0.6 s; the
density excursion max |ρ/ρ0 - 1| is the compressibility itself (≈ gH/c0² + (u/c0)²).

Judged: from the default c0 = 10 √(gH) on, the flow is independent of c0 — kinetic energy
within 0.5 % and the front within δx/2 of the stiffest run's."""

from __future__ import annotations

from functools import partial

import numpy as np

from jsph.validate.core import Case, Measure, register, reported, row, run_scene

DEFAULT = 10.0  # the scenes' default c0_factor
KE_BAND = 0.005


@register("sound-speed")
def sound_speed(tier: str) -> Case:
    """The dam break to 0.6 s at each c0 of the tier."""
    three, four = [5.0, 10.0, 20.0], [5.0, 10.0, 20.0, 40.0]
    factors = {"smoke": three, "quick": three, "standard": four, "paper": four}
    dx = {"smoke": 0.1, "quick": 0.1, "standard": 0.05, "paper": 0.02}[tier]
    case = Case("sound-speed", f"Sound speed, dam break δx = {dx} m to 0.6 s")
    runs = []
    for fac in factors[tier]:
        cfg = {"dx": dx, "t_end": 0.6, "snapshot_every": 0.6, "cfl": 1.0, "c0_factor": fac}
        s, r, base = run_scene("dam-break", cfg)
        d = r.diagnostics
        excursion = float(
            max(np.max(np.asarray(d["max_rho"])) / 1000.0 - 1.0, 1.0 - np.min(np.asarray(d["min_rho"])) / 1000.0)
        )
        ke = float(np.asarray(d["kinetic_energy"])[-1])
        front = float(np.max(np.asarray(r.state.x)[:, 0]))
        runs.append((fac, base, excursion, ke, front))
    ref_fac, _, _, ke_ref, front_ref = runs[-1]
    pts = []
    for fac, base, excursion, ke, front in runs:
        src = f"the c0 = {ref_fac:g} √(gH) run"
        err = abs(ke / ke_ref - 1)
        judged = DEFAULT <= fac < ref_fac
        measures = [
            reported(
                "largest relative density excursion from ρ0",
                excursion,
                1.0 / fac**2,
                "-",
                "hydrostatic gH/c0² = 1/c0_factor²",
            )
        ]
        if judged:
            measures += [
                Measure("kinetic energy at 0.6 s, relative error", err, 0.0, "-", src, f"< {KE_BAND}", err < KE_BAND),
                Measure(
                    "front at 0.6 s (m)",
                    front,
                    front_ref,
                    "m",
                    src,
                    "within δx/2",
                    abs(front - front_ref) <= dx / 2,
                ),
            ]
        else:
            measures += [
                reported("kinetic energy at 0.6 s, relative error", err, 0.0, "-", src),
                reported("front at 0.6 s (m)", front, front_ref, "m", src),
            ]
        case.rows.append(row(case.name, f"c0 = {fac:g} √(gH)", base, *measures))
        pts.append((fac, base["wall_time_s"], err))
    case.figure = partial(plot, pts=[p for p in pts if p[0] != ref_fac], ref_fac=ref_fac)
    return case


def plot(ax, pts: list, ref_fac: float) -> None:
    """Each run's kinetic-energy error against its wall time, labelled by c0."""
    ax.loglog([p[1] for p in pts], [max(p[2], 1e-8) for p in pts], "o-")
    for fac, w, e in pts:
        ax.annotate(f"{fac:g}√(gH)", (w, max(e, 1e-8)), fontsize=7)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel(f"|KE/KE({ref_fac:g}√(gH)) - 1| at 0.6 s")
