"""Dam break: a column L = 1 m wide, 2 m high, in a 4 m tank: the surge front against the
laboratory record of Koshizuka & Oka (1996) (``jsph/data/dam_break_koshizuka_oka_1996``),
and the run on through the impact on the far wall."""

from __future__ import annotations

from functools import partial

import numpy as np

from jsph.validate.core import Case, Measure, reference_csv, register, row, run_scene

LAB = "dam_break_koshizuka_oka_1996/front_position.csv"
SOURCE = f"Koshizuka & Oka (1996), jsph/data/{LAB}"


@register("dam-break")
def dam_break(tier: str) -> Case:
    """The front speed and position against the laboratory, the front reaching the far wall,
    and the energy gain bounded by the initial compression's elastic energy."""
    dx = {"smoke": 0.1, "quick": 0.05, "standard": 0.02, "paper": 0.005}[tier]
    t_end = {"smoke": 1.0, "quick": 1.4, "standard": 2.5, "paper": 2.5}[tier]
    case = Case("dam-break", f"Dam break, L = 1 m, δx = {dx} m, {t_end} s")
    lab = reference_csv(LAB)  # t (s), x_front (m), L = 1 m; missing is an error
    cfg = {"dx": dx, "t_end": t_end, "snapshot_every": 0.02, "cfl": 1.0}
    s, r, base = run_scene("dam-break", cfg, keep_snapshots=True)
    k = np.sqrt(2 * 9.81 / 1.0)
    t = np.array([sn["t"] for sn in r.snapshots]) * k
    z = np.array([sn["x"][:, 0].max() + s.dx / 2 for sn in r.snapshots])
    t_lab, z_lab = lab[:, 0] * k, lab[:, 1]
    before = z < 3.9
    fit = (t >= 1.5) & (t <= 3.0) & before
    lab_fit = (t_lab >= 1.5) & (t_lab <= 3.0)
    speed = float(np.polyfit(t[fit], z[fit], 1)[0])
    lab_speed = float(np.polyfit(t_lab[lab_fit], z_lab[lab_fit], 1)[0])
    cmp = (t >= 1.0) & before & (t <= t_lab.max())
    dev = float(np.max(np.abs(z[cmp] / np.interp(t[cmp], t_lab, z_lab) - 1.0)))
    reach = float(max(sn["x"][:, 0].max() for sn in r.snapshots))
    d = r.diagnostics
    p0 = 1000.0 * 9.81 * (2.0 - np.asarray(s.state.x[:, 1], dtype=float))
    elastic = float(np.sum(dx**2 * p0**2 / (2 * 1000.0 * s.c0**2)))
    e = np.asarray(d["kinetic_energy"]) + np.asarray(d["potential_energy"])
    gain = float(np.max(e) - e[0])
    measures = [
        # within the laboratory's own scatter about the line (a 5 % band; the speed is
        # 1.3-1.4 for an inviscid slip-wall model, Martin & Moyce 1952 give the same)
        Measure(
            "front speed dZ/dT over T = 1.5-3",
            speed,
            lab_speed,
            "-",
            SOURCE,
            "within 5 %",
            abs(speed / lab_speed - 1) < 0.05,
        ),
        Measure(
            "largest front deviation, T ≥ 1 before the wall",
            dev,
            0.0,
            "-",
            SOURCE,
            "< 0.20 (no gate, no bottom friction in the model)",
            dev < 0.20,
        ),
        Measure("front reaches the far wall (x max, m)", reach, 4.0, "m", "geometry", "> 4 - δx", reach > 4.0 - dx),
        Measure(
            "energy gain max(E) - E_0 (J/m)",
            gain,
            elastic,
            "J/m",
            "bound: elastic energy of the initial compression Σ V p²/(2ρ0c0²)",
            "≤ reference",
            gain <= elastic,
        ),
    ]
    case.rows.append(row(case.name, "Rusanov + Δρ", base, *measures))
    case.figure = partial(plot, t=t, z=z, t_lab=t_lab, z_lab=z_lab)
    return case


def plot(ax, t, z, t_lab, z_lab) -> None:
    """The front Z = x/L against T = t √(2g/L), jsph and the laboratory."""
    ax.plot(t, z, "-", label="jsph")
    ax.plot(t_lab, z_lab, "o", label="Koshizuka & Oka (1996)")
    ax.set_xlabel("T = t √(2g/L)")
    ax.set_ylabel("Z = x_front / L")
    ax.legend()
