"""Rebound: a soliton reflecting at the end wall, a/h from 0.1 to 0.6: its run-up against
Su & Mirie (1980), R/h = 2ε + ε²/2 (second order) and + 3ε³/4 (third order); the load on the
wall — the largest force, the largest pressure at the wall's foot, that pressure's dip at the
run-up's top (the double peak of large waves) — against the Serre–Green–Naghdi equations'
reflection of Rayleigh's wave of the same height (:mod:`jsph.sgn`); and the wall's impulse
against the momentum the fluid loses meanwhile (ε the arriving crest's a/h, at the last
gauge before the wall)."""

from __future__ import annotations

from functools import partial
from typing import Optional

import numpy as np

from jsph import analysis, sgn
from jsph import wavemaker as wm
from jsph.validate.core import Case, Measure, register, reported, row, two_panels, within
from jsph.validate.soliton import soliton_run

LENGTH = 2.5  # m: the piston has put the whole wave in before its front (5 % of a) reaches the wall, for a/h ≥ 0.1
SMOKE_LENGTH = 1.5  # m: the smoke tier's shorter flume (the measures made, not judged for their meaning)
SENSOR_S = 0.01  # s: the wall's records are read through a 10 ms moving average, as a pressure sensor's
STILL_S = (0.2, 0.8)  # s: the wall's still-water load is the median over this time, before any wave is there
# the walls whose reaction is recorded: the wall, and what else acts on the fluid
REACTION = ("end", "bottom", "piston")


def moving_average(t: np.ndarray, x: np.ndarray, window: float) -> np.ndarray:
    """The centred moving average of ``x(t)`` over ``window`` (s), for evenly spaced t."""
    n = max(1, int(round(window / float(np.median(np.diff(t))))))
    return np.convolve(x, np.ones(n) / n, mode="same")


@register("rebound")
def rebound(tier: str) -> Case:
    """Run-up within 0.5 δx + 10 % of the third order, the largest wall force and foot
    pressure within 10 % of SGN's (the run-up's tolerance), the foot pressure's dip within
    0.05 of SGN's, the wall's impulse within 5 % of the momentum the fluid loses, and that of
    its reaction (the force its ghosts exert) within 5 % too."""
    six = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    ratios = {"smoke": [0.3], "quick": [0.1, 0.3, 0.5], "standard": six, "paper": six}
    dx = {"smoke": 0.0125, "quick": 0.0125, "standard": 0.01, "paper": 0.0025}[tier]
    length = SMOKE_LENGTH if tier == "smoke" else LENGTH
    case = Case("rebound", f"Soliton run-up and wall load, δx = {dx} m, {length:g} m flume")
    pts, records = [], []
    for e in ratios[tier]:
        measures, base, point, record = reflection(e, dx, length, short=tier == "smoke")
        case.rows.append(row(case.name, f"a/h = {e}", base, *measures))
        pts.append(point)
        records.append(record)
    case.figure = partial(plot, pts=pts, records=records)
    return case


def reflection(e: float, dx: float, length: float = LENGTH, short: bool = False, extra: Optional[dict] = None):
    """One soliton a/h = ``e`` reflecting at the end wall of a ``length`` (m) flume at ``dx``
    (m), with the configuration keys ``extra`` on top of the case's: (its measures, the run's
    figures, the figure's point, the force records). ``short`` ends the run 0.6 s after the
    crest's arrival (the smoke tier's), not once the reflection is over."""
    h, g = 0.1, wm.G  # the depth of soliton_run's flume
    a = round(e * h, 12)  # 0.78 * 0.1 is 0.07800000000000001 in floating point
    t_wall = wm.goring_crest_time(length, a, h)
    euler = _euler_table()
    # a passage: twice the time from the crest to the 5 % level of the exact wave (sech²'s tail beyond it 3·10⁻⁴)
    half = 2.0 * float(np.interp(e, euler["a_over_h"], euler["x5"])) * h / np.sqrt(g * (h + a))
    t_end = t_wall + (0.6 if short else half + 0.1)
    s, r, base, gauges = soliton_run(a, dx, length, t_end, {**(extra or {}), "reaction": ",".join(REACTION)}, keep=True)
    rho0 = float(s.config.rho0)
    o = r.observables
    t, eta = o["t"], o["eta"]
    last = len(gauges) - 2  # the gauge before the one by the wall: 2 m (1 m in the smoke tier's flume)
    arrive = analysis.sech2_fit(t, eta[:, last], h, before=t_wall)[0]
    eps = arrive / h
    runup = float(np.max(o["runup"]))
    r2 = h * (2 * eps + 0.5 * eps**2)
    r3 = r2 + h * 0.75 * eps**3
    # the wall's load, read as a sensor does, its still-water value taken off
    force = moving_average(t, o["force"] / rho0, SENSOR_S)
    y_foot = float(s.model.observers.wall_line_y()[0])  # the lowest point of the wall's line: p_max is read there
    p_foot = moving_average(t, o["p_max"] / rho0, SENSOR_S)
    still = (t > STILL_S[0]) & (t < STILL_S[1])
    f_still, p_still = float(np.median(force[still])), float(np.median(p_foot[still]))
    excess, p_excess = force - f_still, p_foot - p_still
    hydrostatic = 0.5 * g * h**2
    ref = sgn.reflect(arrive, h, g=g)
    ref_excess = ref.force - hydrostatic
    ref_p = ref.pressure(y_foot) - g * (h - y_foot)
    # the wall's impulse over the reflection (while its force is above 5 % of the largest)
    # against the momentum Σ m u_x the fluid loses meanwhile: the bed is level and slips,
    # the piston has all but stopped (the stroke it has left when the wave's front is at
    # the wall is 1.5 % of it at a/h = 0.1, less above), so only the wall acts
    t_a, t_b, lost = momentum_lost(r.snapshots, s.params.mass, rho0, *reflection_window(t, excess))
    over = (t >= t_a) & (t <= t_b)
    impulse = float(np.trapezoid(o["force"][over] / rho0 - f_still, t[over]))
    ref_impulse = float(np.trapezoid(ref_excess, ref.t))
    # the same through the end wall's reaction (the force its ghosts exert, which is what
    # moves the fluid), each step's mean over the steps from snapshot t_a to t_b, and the
    # bed's and the piston's beside it: all of them with the weight are the momentum change
    dt = float(s.dt)
    rx = r.observables["reaction"][:, :, 0] / rho0  # [K, walls] (m³/s²)
    steps = (t > t_a + 0.5 * dt) & (t <= t_b + 0.5 * dt)
    end = REACTION.index("end")
    r_still = float(np.median(rx[still, end]))
    impulse_r = float(np.sum(rx[steps, end] - r_still)) * dt
    impulse_all = float(np.sum(rx[steps])) * dt  # the walls' reactions together
    # the rest of the momentum: the level bed's push along it (0 at rest), and the piston's
    # above its still-water value (minus the wall's: the wave is being made before that)
    bed = float(np.sum(rx[steps, REACTION.index("bottom")])) * dt
    piston = float(np.sum(rx[steps, REACTION.index("piston")] + r_still)) * dt
    r_excess = moving_average(t, rx[:, end], SENSOR_S) - r_still
    # what the pressure line reads above the reaction, before the wave and after it has left
    # the wall: the part of the line's impulse that is no load on the wall
    line_over = o["force"] / rho0 - rx[:, end]
    after = t > t_b
    over_before = float(np.median(line_over[still])) / hydrostatic
    over_after = float(np.median(line_over[after])) / hydrostatic if after.any() else float("nan")
    f_max, f_ref = float(np.max(excess)), float(np.max(ref_excess))
    p_max, p_ref = float(np.max(p_excess)), float(np.max(ref_p))
    n_peaks, n_ref = len(sgn.peaks(t, p_excess)), len(sgn.peaks(ref.t, ref_p))
    # the foot pressure's dip at the run-up's top, as a fraction of its largest
    top = int(np.argmax(moving_average(t, o["runup"], SENSOR_S)))
    dip, dip_ref = float(p_excess[top] / p_max), float(ref_p[np.argmax(ref.runup)] / p_ref)
    unit_f, unit_p = g * h**2, g * h
    sgn_src = "Serre–Green–Naghdi reflection of Rayleigh's wave of the arriving crest (jsph.sgn, Δ = h/20)"
    measures = (
        # judged against the third order: the second order leaves out 3ε³/4, which at
        # ε = 0.5 is 0.09 h, as large as the 10 % tolerance itself
        Measure(
            "run-up R (m)",
            runup,
            r3,
            "m",
            "Su & Mirie (1980), third order R/h = 2ε + ε²/2 + 3ε³/4, arriving crest (sech² fit, 2 m gauge)",
            "within 0.5 δx + 10 %",
            abs(runup - r3) < 0.5 * dx + 0.1 * r3,
        ),
        reported("run-up against second order (m)", runup, r2, "m", "R/h = 2ε + ε²/2 (Su & Mirie 1980)"),
        reported("run-up against SGN (m)", runup, float(np.max(ref.runup)), "m", sgn_src),
        reported("arriving crest a/h", eps, e, "-", "the wave made"),
        within(
            "largest wall force above still water / ρ g h²",
            f_max / unit_f,
            f_ref / unit_f,
            "-",
            sgn_src + f"; the record through a {SENSOR_S * 1e3:g} ms average",
            0.10,
            note=f"{h / dx:.0f} particles over the depth",
        ),
        within(
            f"largest pressure at the wall's foot (y = {y_foot:g} m) above still water / ρ g h",
            p_max / unit_p,
            p_ref / unit_p,
            "-",
            sgn_src,
            0.10,
            note=f"{h / dx:.0f} particles over the depth",
        ),
        Measure(
            "foot pressure at the run-up's top / its largest (the double peak's dip)",
            dip,
            dip_ref,
            "-",
            sgn_src + ": 0.99 at a/h = 0.3, 0.89 at 0.47, 0.77 at 0.6 (Lu et al. 2021, fig. 11b: "
            "a double peak from a/h ≥ 0.4)",
            "within 0.05 (half the dip at a/h = 0.5)",
            abs(dip - dip_ref) < 0.05,
            "" if abs(dip - dip_ref) < 0.05 else "the record rings (the column's acoustic modes)",
        ),
        reported("peaks of the foot pressure (dips of 5 % of its largest)", n_peaks, n_ref, "-", sgn_src),
        within(
            "wall impulse ∫(F - F_still) dt / ρ while F - F_still > 5 % of its largest (m³/s)",
            impulse,
            lost,
            "m³/s",
            "momentum conservation: the x-momentum Σ m u_x / ρ the fluid loses meanwhile",
            0.05,
            note=f"{h / dx:.0f} particles over the depth; the line reads {over_after:+.1%} of ρ g h²/2 above "
            f"the reaction after the wave, {over_before:+.1%} before",
        ),
        within(
            "wall impulse from its reaction, ∫(R_x - R_still) dt / ρ, over the same window (m³/s)",
            impulse_r,
            lost,
            "m³/s",
            "momentum conservation, as above; the reaction is the force the wall's ghosts exert on the fluid",
            0.05,
            note="the bed's and the piston's share, below, is the difference",
        ),
        reported(
            "the bed's and the piston's reaction, ∫(R_x - R_still) dt / ρ, over the same window (m³/s)",
            bed + piston,
            0.0,
            "m³/s",
            "a level slip bed pushes no water along it; the piston has all but stopped "
            f"(bed {bed:.3g}, piston {piston:.3g})",
        ),
        reported(
            "the walls' reactions together, Σ_w ∫R_x dt / ρ, against the momentum lost (m³/s)",
            impulse_all,
            lost,
            "m³/s",
            "Newton's third law: exact to round-off (the x-weight is zero)",
        ),
        reported(
            "largest wall reaction above still water / ρ g h²",
            float(np.max(r_excess)) / unit_f,
            f_ref / unit_f,
            "-",
            sgn_src + f"; the record through a {SENSOR_S * 1e3:g} ms average",
        ),
        reported("wall impulse against SGN's (m³/s)", impulse, ref_impulse, "m³/s", sgn_src),
        reported("still-water wall force / (ρ g h²/2) - 1", f_still / hydrostatic - 1, 0, "-", "hydrostatics"),
        reported("still-water wall reaction / (ρ g h²/2) - 1", r_still / hydrostatic - 1, 0, "-", "hydrostatics"),
        reported(
            "pressure line above the reaction after the reflection, (F - R_x) / (ρ g h²/2)",
            over_after,
            over_before,
            "-",
            "the same before the wave (the still-water window): what the line reads that the fluid's momentum does not",
        ),
    )
    k0, k1 = int(np.argmax(excess)), int(np.argmax(ref_excess))
    point = (e, eps, runup / h, f_max / unit_f, f_ref / unit_f)
    return measures, base, point, (e, t - t[k0], excess / unit_f, ref.t - ref.t[k1], ref_excess / unit_f)


def reflection_window(t: np.ndarray, excess: np.ndarray, level: float = 0.05) -> tuple[float, float]:
    """(t_a, t_b) (s): the time around its largest value that a wall's force above still
    water stays above ``level`` of that largest value."""
    k = int(np.argmax(excess))
    low = np.flatnonzero(excess < level * excess[k])
    before, after = low[low < k], low[low > k]
    return float(t[before[-1] if len(before) else 0]), float(t[after[0] if len(after) else -1])


def momentum_lost(snapshots: list, mass, rho0: float, t_a: float, t_b: float) -> tuple[float, float, float]:
    """(t_0, t_1, (P(t_0) - P(t_1)) / ρ0): the x-momentum P = Σ m u_x (kg m/s per m) the
    fluid loses between the snapshots t_0 ≤ t_a and t_1 ≥ t_b (s; t_1 the last snapshot
    where the run ends first), over ρ0 (kg/m³) to compare with a wall impulse / ρ0 (m³/s)."""
    times = np.array([sn["t"] for sn in snapshots])
    i = max(int(np.searchsorted(times, t_a, side="right")) - 1, 0)
    j = min(int(np.searchsorted(times, t_b, side="left")), len(times) - 1)
    m = np.asarray(mass, float)
    p_a, p_b = (float(np.sum(m * np.asarray(snapshots[k]["u"], float)[:, 0])) for k in (i, j))
    return float(times[i]), float(times[j]), (p_a - p_b) / rho0


def _euler_table() -> dict:
    """a/h and the distance from the crest to 5 % of a over h ("x5") of the exact Euler
    solitary wave (jsph/data/solitary_wave_exact)."""
    table = wm.exact_table()
    return {"a_over_h": table["a_over_h"], "x5": table["x_where_eta5pct_of_a_exact"]}


def plot(ax, pts, records) -> None:
    """Left: R/h and the largest wall force against ε, with the theories; right: the force's
    record beside SGN's, aligned at their peaks."""
    left, right = two_panels(ax)
    ee = np.linspace(0.05, 0.65, 50)
    left.plot(ee, 2 * ee + 0.5 * ee**2, "k-", lw=0.8, label="R/h: 2ε + ε²/2")
    left.plot(ee, 2 * ee + 0.5 * ee**2 + 0.75 * ee**3, "k--", lw=0.8, label="R/h: + 3ε³/4")
    left.plot([p[1] for p in pts], [p[2] for p in pts], "o", label="R/h, jsph")
    left.plot([p[1] for p in pts], [p[4] for p in pts], "s", mfc="none", color="C1", label="F/ρgh², SGN")
    left.plot([p[1] for p in pts], [p[3] for p in pts], "^", color="C1", label="F/ρgh², jsph")
    left.set_xlabel("arriving a/h")
    left.legend(fontsize=7)
    for k, (e, t, f, ts, fs) in enumerate(records):
        right.plot(t, f, color=f"C{k}", lw=0.8, label=f"a/h = {e}, jsph")
        right.plot(ts, fs, color=f"C{k}", lw=1.5, ls="--", label="SGN")
    right.set_xlim(-0.6, 0.6)
    right.set_xlabel("t - t(peak) (s)")
    right.set_ylabel("(F - F_still) / ρ g h²")
    right.legend(fontsize=6)
