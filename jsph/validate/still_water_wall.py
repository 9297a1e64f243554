"""Still water against a wall: the `dam-break-wall` tank filled to H = 0.6 m over its whole
length and left at rest; the probes on the right wall (9 mm sensors, the size of the
laboratory's) and the wall load against hydrostatics.

Reference: p = ρ0 g (H - y) at a probe, F = ρ0 g H² / 2 per metre of wall and its moment
about the wall's foot M = ρ0 g H³ / 6 (the force acting at H/3). Judged over the
second half of the run (the lattice settles in the first): each probe's mean within
0.01 ρ0 g H of hydrostatics (half the still-water case's bound on the particles' own
pressures, since the probe's linear fit is exact for a linear field and only the density
field's departure from hydrostatics is left), the force's and the moment's means within 1 %
and the force's fluctuation (standard deviation) below 1 % of ρ0 g H² / 2.

The probes also read the wall's reaction (``reaction_probes``): each particle's load spread
along the wall by σ = ε/√2 and reflected at its foot, which reads hydrostatics less
2σ [φ(z) - z Φ(-z)] ρ0 g, z = y/σ, near the foot (the reflection folds the load's kink
there; 1.3 % of ρ0 g H at 20 mm and H/20, 0.2 % at H/40). Each probe's mean is judged
within 0.01 ρ0 g H of that, as the fitted reading is of hydrostatics.
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np

from jsph.validate.core import Case, Measure, register, reported, row, run_scene

H = 0.6
LENGTH = 5.366 * H  # the dam-break-wall tank
HEIGHTS = (0.02, 0.16, 0.30, 0.45)  # probe centres above the bed (m)
SENSOR = 0.009  # sensor diameter (m)
SOURCE = "hydrostatics p = ρ0 g (H - y), F = ρ0 g H²/2, M = ρ0 g H³/6"


@register("still-water-wall")
def still_water_wall(tier: str) -> Case:
    """Probe pressures and the wall force in a tank at rest, against hydrostatics."""
    dx = {"smoke": H / 10, "quick": H / 20, "standard": H / 40, "paper": H / 80}[tier]
    t_end = {"smoke": 0.2, "quick": 1.0, "standard": 2.0, "paper": 2.0}[tier]
    case = Case("still-water-wall", f"Still water at a wall, H = {H} m, δx = H/{H / dx:.0f}, {t_end:g} s")
    cfg = {
        "width": LENGTH,
        "dx": dx,
        "t_end": t_end,
        "snapshot_every": t_end,
        "probes": list(HEIGHTS),
        "probe_size": SENSOR,
        "probe_window": 0.005,
        "reaction": "right",
    }
    s, r, base = run_scene("dam-break-wall", cfg)
    o = r.observables
    t = np.asarray(o["t"])
    rho_g = float(s.config.rho0) * float(s.config.g)
    late = t > 0.5 * t_end
    p = np.asarray(o["probes"]).reshape(len(t), -1)
    ys = np.array([pr.y for pr in s.model.observers.probes])
    err = (p[late].mean(axis=0) - rho_g * (H - ys)) / (rho_g * H)
    sigma = float(s.params.physics.eps) / math.sqrt(2.0)
    p_reaction = np.asarray(o["reaction_probes"]).reshape(len(t), -1)
    err_reaction = p_reaction[late].mean(axis=0) / (rho_g * H) - spread_hydrostatics(ys, sigma)
    force = np.asarray(o["force"])
    f0 = rho_g * H**2 / 2
    f_err = float(force[late].mean() / f0 - 1.0)
    f_sd = float(force[late].std() / f0)
    m_err = float(np.asarray(o["moment"])[late].mean() / (rho_g * H**3 / 6) - 1.0)
    measures = [
        Measure(
            f"probe at {y * 1000:.0f} mm: mean error / ρ0 g H",
            e,
            0.0,
            "-",
            SOURCE,
            "|·| < 0.01",
            abs(e) < 0.01,
        )
        for y, e in zip(HEIGHTS, err)
    ]
    measures += [
        Measure(
            f"probe at {y * 1000:.0f} mm, the reaction's reading: mean error / ρ0 g H",
            e,
            0.0,
            "-",
            f"{SOURCE}, spread by σ = ε/√2 reflected at the foot",
            "|·| < 0.01",
            abs(e) < 0.01,
        )
        for y, e in zip(HEIGHTS, err_reaction)
    ]
    measures += [
        Measure("wall force: mean / (ρ0 g H²/2) - 1", f_err, 0.0, "-", SOURCE, "|·| < 0.01", abs(f_err) < 0.01),
        Measure(
            "wall moment about the foot: mean / (ρ0 g H³/6) - 1",
            m_err,
            0.0,
            "-",
            SOURCE,
            "|·| < 0.01",
            abs(m_err) < 0.01,
        ),
        Measure("wall force: standard deviation / (ρ0 g H²/2)", f_sd, 0.0, "-", "rest", "< 0.01", f_sd < 0.01),
        reported(
            "largest wall pressure / ρ0 g H (mean)",
            float(np.asarray(o["p_max"])[late].mean() / rho_g / H),
            1.0,
            "-",
            "ρ0 g H at the bed, read half a cell above it",
        ),
    ]
    shifting = f", shifting A = {s.config.shift:g}" if s.config.shifting else ""  # the scene's
    case.rows.append(row(case.name, "Rusanov + Δρ" + shifting, base, *measures))
    case.figure = partial(plot, t=t, p=p / (rho_g * H), ys=ys, force=force / f0)
    return case


def spread_hydrostatics(y: np.ndarray, sigma: float) -> np.ndarray:
    """Hydrostatics over ρ0 g H at heights ``y`` (m) as the reaction's reading sees it: the
    load ρ0 g (H - y) spread by a normal distribution of deviation ``sigma`` (m) reflected at
    the foot, (H - y)/H - 2σ [φ(z) - z Φ(-z)] / H, z = y/σ (far below the surface)."""
    z = np.asarray(y, float) / sigma
    pdf = np.exp(-0.5 * z**2) / math.sqrt(2.0 * math.pi)
    tail = np.array([0.5 * math.erfc(v / math.sqrt(2.0)) for v in z])
    return (H - np.asarray(y)) / H - 2.0 * sigma / H * (pdf - z * tail)


def plot(ax, t, p, ys, force) -> None:
    """Each probe's reading (solid) and its hydrostatic value (dotted), and the wall force
    over ρ0 g H²/2, against time."""
    for j, y in enumerate(ys):
        ax.plot(t, p[:, j], color=f"C{j}", label=f"probe {y * 1000:.0f} mm")
        ax.axhline(1.0 - y / H, color=f"C{j}", ls=":", lw=0.8)
    ax.plot(t, force, color="k", label="wall force / (ρ0 g H²/2)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("p / ρ0 g H; hydrostatics dotted")
    ax.legend(fontsize=6)
