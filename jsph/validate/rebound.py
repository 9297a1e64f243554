"""Rebound: a soliton reflecting at the end wall, a/h from 0.1 to 0.6: its run-up against
Su & Mirie (1980), R/h = 2ε + ε²/2 (second order) and + 3ε³/4 (third order); the load on the
wall — the largest force, the largest pressure at the wall's foot, that pressure's dip at the
run-up's top (the double peak of large waves) — against the Serre–Green–Naghdi equations'
reflection of Rayleigh's wave of the same height (:mod:`jsph.sgn`); and the wall's impulse
against the momentum the fluid loses meanwhile (ε the arriving crest's a/h, at the last
gauge before the wall)."""

from __future__ import annotations

from functools import partial
from typing import NamedTuple, Optional

import numpy as np

from jsph import analysis, ensemble, sgn
from jsph import walls as wl
from jsph import wavemaker as wm
from jsph.validate.core import Case, Measure, register, reported, row, two_panels, within
from jsph.validate.soliton import soliton_run

LENGTH = 2.5  # m: the piston has put the whole wave in before its front (5 % of a) reaches the wall, for a/h ≥ 0.1
SMOKE_LENGTH = 1.5  # m: the smoke tier's shorter flume (the measures made, not judged for their meaning)
SENSOR_S = 0.01  # s: the wall's records are read through a 10 ms moving average, as a pressure sensor's
LONG_SENSOR_S = 0.04  # s: a longer average the dip is also reported through (SGN's dip moves < 0.005 by it)
STILL_S = (0.2, 0.8)  # s: the wall's still-water load is the median over this time, before any wave is there
# the walls whose reaction is recorded: the wall, and what else acts on the fluid
REACTION = ("end", "bottom", "piston")
H = 0.1  # m: the still-water depth of soliton_run's flume
TWINS = 4  # round-off twins (ρ0 × (1 + k 10⁻⁶)) a ratio's measures are the mean of, beyond the smoke size
LAYER = (0.2, 0.7)  # heights (in h) the wall's kernel completeness is read over: clear of its foot and the surface


def moving_average(t: np.ndarray, x: np.ndarray, window: float) -> np.ndarray:
    """The centred moving average of ``x(t)`` over ``window`` (s), for evenly spaced t."""
    n = max(1, int(round(window / float(np.median(np.diff(t))))))
    return np.convolve(x, np.ones(n) / n, mode="same")


@register("rebound")
def rebound(tier: str) -> Case:
    """Run-up within 0.5 δx + 10 % of the third order, the largest wall force and foot
    pressure within 10 % of SGN's (the run-up's tolerance), the foot pressure's dip within
    0.05 of SGN's, the wall's impulse within 5 % of the momentum the fluid loses, and its
    reaction's (the force its ghosts exert: the load the fluid's momentum takes) largest value
    within 10 % of SGN's force and its impulse within 5 % of the momentum lost: each judged on the mean over
    :data:`TWINS` round-off twins (one at the smoke size), its spread in the note. At h/10
    one run's largest force and the line's impulse move by as much as their tolerance between
    runs that differ by round-off alone (a/h = 0.1: +7.8 to +14.0 % of SGN's and +10.5 to
    +13.7 % of the momentum lost over a ρ0 twin and a neighbour list rebuilt at other steps):
    one run cannot be judged. The line reads the particles' pressure; the ghosts pass the part
    G of it to the wall (:func:`jsph.walls.kernel_completeness`, reported: 1 on the lattice,
    0.98 at h/10 once the wave has disordered the particles by the wall). The foot pressure is
    read twice, each reading judged alike: fitted to the particles' pressure at the wall line's
    lowest point (``p_max``), and from the reaction, a probe there reading each particle's push
    on the wall spread along it (:func:`jsph.observables.probes.reaction_reading`)."""
    six = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    ratios = {"smoke": [0.3], "quick": [0.1, 0.3, 0.5], "standard": six, "paper": six}
    dx = {"smoke": 0.0125, "quick": 0.0125, "standard": 0.01, "paper": 0.0025}[tier]
    length = SMOKE_LENGTH if tier == "smoke" else LENGTH
    n = 1 if tier == "smoke" else TWINS
    case = Case("rebound", f"Soliton run-up and wall load, δx = {dx} m, {length:g} m flume, {n} round-off twins")
    pts, records = [], []
    for e in ratios[tier]:
        runs, bases = [], []
        for k, extra in enumerate(ensemble.twins({}, n)):
            run, base, point, record = reflection_run(e, dx, length, short=tier == "smoke", extra=extra)
            runs.append(run)
            bases.append(base)
            if k == 0:  # the figure shows the first twin
                pts.append(point)
                records.append(record)
        mean, spread = mean_over_twins(runs)
        base = {**bases[0], "measures": [m for b in bases for m in b["measures"]]}
        variant = f"a/h = {e}" + (f", mean over {n} twins" if n > 1 else "")
        case.rows.append(row(case.name, variant, base, *judged(mean, spread, n)))
    case.figure = partial(plot, pts=pts, records=records)
    return case


def reflection(e: float, dx: float, length: float = LENGTH, short: bool = False, extra: Optional[dict] = None):
    """One soliton a/h = ``e`` reflecting at the end wall of a ``length`` (m) flume at ``dx``
    (m), with the configuration keys ``extra`` on top of the case's: (its measures, the run's
    figures, the figure's point, the force records). ``short`` ends the run 0.6 s after the
    crest's arrival (the smoke tier's), not once the reflection is over."""
    run, base, point, record = reflection_run(e, dx, length, short, extra)
    return judged(run), base, point, record


def reflection_times(e: float, length: float = LENGTH, short: bool = False) -> tuple[float, float, float]:
    """(a (m), the crest's arrival at the wall (s), the run's end (s)) of a soliton a/h = ``e``
    in a ``length`` (m) flume: the end a passage after the arrival (twice the time from the
    crest to the 5 % level of the exact wave, sech²'s tail beyond it 3·10⁻⁴) and 0.1 s more,
    or 0.6 s after it when ``short``."""
    h = H
    a = round(e * h, 12)  # 0.78 * 0.1 is 0.07800000000000001 in floating point
    t_wall = wm.goring_crest_time(length, a, h)
    euler = _euler_table()
    half = 2.0 * float(np.interp(e, euler["a_over_h"], euler["x5"])) * h / np.sqrt(wm.G * (h + a))
    return a, t_wall, t_wall + (0.6 if short else half + 0.1)


def reflection_run(e: float, dx: float, length: float = LENGTH, short: bool = False, extra: Optional[dict] = None):
    """:func:`reflection`'s run and what it measures: (its :class:`Quantities`, the run's
    figures, the figure's point, the force records)."""
    h, g = H, wm.G
    a, t_wall, t_end = reflection_times(e, length, short)
    # a probe at the wall line's lowest point, for the reaction's reading of the foot pressure
    cfg = {**(extra or {}), "reaction": ",".join(REACTION), "probes": [0.5 * dx], "probe_size": 0.0}
    s, r, base, gauges = soliton_run(a, dx, length, t_end, cfg, keep=True)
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
    # the same foot pressure read off the wall's reaction (jsph.observables.probes.reaction_reading:
    # each particle's push on the wall through its ghosts, spread along the wall by the kernel's
    # σ = ε/√2), the load the fluid's momentum takes
    assert abs(s.model.observers.probes[0].y - y_foot) < 1e-9, "the reaction's probe is not at the wall line's foot"

    def reaction_excess(window: float) -> np.ndarray:  # through a sensor of ``window`` (s), its still water off
        sensed = moving_average(t, o["reaction_probes_raw"][:, 0] / rho0, window)
        return sensed - float(np.median(sensed[still]))

    p_excess_r = reaction_excess(SENSOR_S)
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
    # the line reads the particles' pressure, the ghosts pass the part G of it to the wall:
    # the line is the reaction over G, and its impulse that of R / G
    times, g_t = layer_completeness(s, r.snapshots)
    g_still, g_wave, g_after = (median_between(times, g_t, *w) for w in (STILL_S, (t_a, t_b), (t_b, np.inf)))
    g_obs = np.interp(t, times, g_t)
    impulse_rg = float(np.trapezoid(rx[over, end] / g_obs[over] - r_still / g_still, t[over]))
    f_max, f_ref = float(np.max(excess)), float(np.max(ref_excess))
    p_max, p_ref = float(np.max(p_excess)), float(np.max(ref_p))
    n_peaks, n_ref = len(sgn.peaks(t, p_excess)), len(sgn.peaks(ref.t, ref_p))
    # the foot pressure's dip at the run-up's top, as a fraction of its largest
    top = int(np.argmax(moving_average(t, o["runup"], SENSOR_S)))
    dip, dip_ref = float(p_excess[top] / p_max), float(ref_p[np.argmax(ref.runup)] / p_ref)
    p_max_r = float(np.max(p_excess_r))
    dip_r = float(p_excess_r[top] / p_max_r)
    # the reaction's dip through the longer sensor, beside SGN's read the same way: the
    # record's noise (3-5 % of the largest at h/8-h/10) biases a 10 ms reading's largest value up
    long_r = reaction_excess(LONG_SENSOR_S)
    long_ref = moving_average(ref.t, ref_p, LONG_SENSOR_S)
    dip_r_long = float(long_r[top] / np.max(long_r))
    dip_ref_long = float(long_ref[np.argmax(ref.runup)] / np.max(long_ref))
    q = {
        "runup": runup, "r2": r2, "r3": r3, "runup_sgn": float(np.max(ref.runup)), "eps": eps,
        "f_max": f_max, "f_ref": f_ref, "p_max": p_max, "p_ref": p_ref, "dip": dip, "dip_ref": dip_ref,
        "p_max_r": p_max_r, "dip_r": dip_r, "dip_r_long": dip_r_long, "dip_ref_long": dip_ref_long,
        "n_peaks": n_peaks, "n_ref": n_ref, "impulse": impulse, "lost": lost, "impulse_r": impulse_r,
        "bed": bed, "piston": piston, "impulse_all": impulse_all, "r_max": float(np.max(r_excess)),
        "ref_impulse": ref_impulse, "f_still": f_still, "r_still": r_still,
        "over_after": over_after, "over_before": over_before,
        "g_still": g_still, "g_wave": g_wave, "g_after": g_after, "impulse_rg": impulse_rg,
    }  # fmt: skip
    k0, k1 = int(np.argmax(excess)), int(np.argmax(ref_excess))
    unit_f = g * h**2
    point = (e, eps, runup / h, f_max / unit_f, f_ref / unit_f)
    return (
        Quantities(e, dx, y_foot, q),
        base,
        point,
        (e, t - t[k0], excess / unit_f, ref.t - ref.t[k1], ref_excess / unit_f),
    )


class Quantities(NamedTuple):
    """What one reflection measures (``q``: name -> number), for a/h ``e`` at ``dx`` (m), the
    foot's reading at ``y_foot`` (m); a mean over round-off twins has the same form."""

    e: float
    dx: float
    y_foot: float
    q: dict


def mean_over_twins(runs: list) -> tuple[Quantities, dict]:
    """The twins' mean :class:`Quantities` and each quantity's (sd, min, max) over them."""
    keys = runs[0].q
    values = {k: np.array([r.q[k] for r in runs], float) for k in keys}
    spread = {
        k: (float(np.std(v, ddof=1)) if len(v) > 1 else 0.0, float(np.min(v)), float(np.max(v)))
        for k, v in values.items()
    }
    return runs[0]._replace(q={k: float(np.mean(v)) for k, v in values.items()}), spread


def judged(run: Quantities, spread: Optional[dict] = None, twins: int = 1) -> tuple:
    """The case's measures of one reflection's quantities, or of the twins' mean (``spread``
    from :func:`mean_over_twins`: each measure's note then gives its sd and range over the
    ``twins``)."""
    q, e, dx, y_foot = run.q, run.e, run.dx, run.y_foot
    h, g = H, wm.G
    unit_f, unit_p = g * h**2, g * h
    hydrostatic = 0.5 * g * h**2
    sgn_src = "Serre–Green–Naghdi reflection of Rayleigh's wave of the arriving crest (jsph.sgn, Δ = h/20)"
    depth = f"{h / dx:.0f} particles over the depth"
    measures = (
        # judged against the third order: the second order leaves out 3ε³/4, which at
        # ε = 0.5 is 0.09 h, as large as the 10 % tolerance itself
        (
            "runup",
            1.0,
            Measure(
                "run-up R (m)",
                q["runup"],
                q["r3"],
                "m",
                "Su & Mirie (1980), third order R/h = 2ε + ε²/2 + 3ε³/4, arriving crest (sech² fit, 2 m gauge)",
                "within 0.5 δx + 10 %",
                abs(q["runup"] - q["r3"]) < 0.5 * dx + 0.1 * q["r3"],
            ),
        ),
        (
            "runup",
            1.0,
            reported("run-up against second order (m)", q["runup"], q["r2"], "m", "R/h = 2ε + ε²/2 (Su & Mirie 1980)"),
        ),
        ("runup", 1.0, reported("run-up against SGN (m)", q["runup"], q["runup_sgn"], "m", sgn_src)),
        ("eps", 1.0, reported("arriving crest a/h", q["eps"], e, "-", "the wave made")),
        (
            "f_max",
            unit_f,
            within(
                "largest wall force above still water / ρ g h²",
                q["f_max"] / unit_f,
                q["f_ref"] / unit_f,
                "-",
                sgn_src + f"; the record through a {SENSOR_S * 1e3:g} ms average",
                0.10,
                note=depth,
            ),
        ),
        (
            "p_max",
            unit_p,
            within(
                f"largest pressure at the wall's foot (y = {y_foot:g} m) above still water / ρ g h",
                q["p_max"] / unit_p,
                q["p_ref"] / unit_p,
                "-",
                sgn_src,
                0.10,
                note=depth,
            ),
        ),
        (
            "dip",
            1.0,
            Measure(
                "foot pressure at the run-up's top / its largest (the double peak's dip)",
                q["dip"],
                q["dip_ref"],
                "-",
                sgn_src + ": 0.99 at a/h = 0.3, 0.89 at 0.47, 0.77 at 0.6 (Lu et al. 2021, fig. 11b: "
                "a double peak from a/h ≥ 0.4)",
                "within 0.05 (half the dip at a/h = 0.5)",
                abs(q["dip"] - q["dip_ref"]) < 0.05,
                ""
                if abs(q["dip"] - q["dip_ref"]) < 0.05
                else "the record's noise lifts its largest value (benchmarks/rebound_ringing.py, dip_noise_bias.py)",
            ),
        ),
        (
            "p_max_r",
            unit_p,
            within(
                f"largest pressure at the wall's foot (y = {y_foot:g} m), the reaction's reading, above still "
                "water / ρ g h",
                q["p_max_r"] / unit_p,
                q["p_ref"] / unit_p,
                "-",
                sgn_src + "; the reaction spread along the wall by σ = ε/√2 (jsph.observables.probes.reaction_reading)",
                0.10,
                note=depth,
            ),
        ),
        (
            "dip_r",
            1.0,
            Measure(
                "foot pressure at the run-up's top / its largest, the reaction's reading (the double peak's dip)",
                q["dip_r"],
                q["dip_ref"],
                "-",
                sgn_src + ", as above",
                "within 0.05 (half the dip at a/h = 0.5)",
                abs(q["dip_r"] - q["dip_ref"]) < 0.05,
            ),
        ),
        (
            "dip_r_long",
            1.0,
            reported(
                f"the same dip, the reaction's reading through a {LONG_SENSOR_S * 1e3:g} ms average",
                q["dip_r_long"],
                q["dip_ref_long"],
                "-",
                sgn_src + f", read through the same {LONG_SENSOR_S * 1e3:g} ms average",
            ),
        ),
        (
            "n_peaks",
            1.0,
            reported("peaks of the foot pressure (dips of 5 % of its largest)", q["n_peaks"], q["n_ref"], "-", sgn_src),
        ),
        (
            "impulse",
            1.0,
            within(
                "wall impulse ∫(F - F_still) dt / ρ while F - F_still > 5 % of its largest (m³/s)",
                q["impulse"],
                q["lost"],
                "m³/s",
                "momentum conservation: the x-momentum Σ m u_x / ρ the fluid loses meanwhile",
                0.05,
                note=f"{depth}; the line reads {q['over_after']:+.1%} of ρ g h²/2 above the reaction after the "
                f"wave, {q['over_before']:+.1%} before; the wall's ghosts pass {q['g_wave']:.3f} of the particles' "
                "pressure to it during the reflection (kernel completeness, 1 on the lattice)",
            ),
        ),
        (
            "impulse_r",
            1.0,
            within(
                "wall impulse from its reaction, ∫(R_x - R_still) dt / ρ, over the same window (m³/s)",
                q["impulse_r"],
                q["lost"],
                "m³/s",
                "momentum conservation, as above; the reaction is the force the wall's ghosts exert on the fluid",
                0.05,
                note="the bed's and the piston's share, below, is the difference",
            ),
        ),
        (
            None,
            1.0,
            reported(
                "the bed's and the piston's reaction, ∫(R_x - R_still) dt / ρ, over the same window (m³/s)",
                q["bed"] + q["piston"],
                0.0,
                "m³/s",
                "a level slip bed pushes no water along it; the piston has all but stopped "
                f"(bed {q['bed']:.3g}, piston {q['piston']:.3g})",
            ),
        ),
        (
            "impulse_all",
            1.0,
            reported(
                "the walls' reactions together, Σ_w ∫R_x dt / ρ, against the momentum lost (m³/s)",
                q["impulse_all"],
                q["lost"],
                "m³/s",
                "Newton's third law: exact to round-off (the x-weight is zero)",
            ),
        ),
        (
            "r_max",
            unit_f,
            within(
                "largest wall reaction above still water / ρ g h²",
                q["r_max"] / unit_f,
                q["f_ref"] / unit_f,
                "-",
                sgn_src + f"; the record through a {SENSOR_S * 1e3:g} ms average",
                0.10,
                note=f"{depth}; the reaction is the load the fluid's momentum takes from the wall",
            ),
        ),
        (
            "impulse_rg",
            1.0,
            reported(
                "wall impulse from its reaction over the kernel completeness, ∫(R_x/G - R_still/G_still) dt / ρ (m³/s)",
                q["impulse_rg"],
                q["impulse"],
                "m³/s",
                "the line's impulse, above: the line reads the particles' pressure, of which the ghosts pass G",
            ),
        ),
        (
            "g_wave",
            1.0,
            reported(
                f"the wall's kernel completeness over {LAYER[0]:g}–{LAYER[1]:g} h during the reflection (the part "
                "of the particles' pressure its ghosts pass to the wall)",
                q["g_wave"],
                1.0,
                "-",
                "the particles' lattice: 1 (jsph.walls.kernel_completeness)",
                note=f"{q['g_still']:.4f} in still water, {q['g_after']:.4f} after the wave",
            ),
        ),
        (
            "impulse",
            1.0,
            reported("wall impulse against SGN's (m³/s)", q["impulse"], q["ref_impulse"], "m³/s", sgn_src),
        ),
        (
            "f_still",
            hydrostatic,
            reported("still-water wall force / (ρ g h²/2) - 1", q["f_still"] / hydrostatic - 1, 0, "-", "hydrostatics"),
        ),
        (
            "r_still",
            hydrostatic,
            reported(
                "still-water wall reaction / (ρ g h²/2) - 1", q["r_still"] / hydrostatic - 1, 0, "-", "hydrostatics"
            ),
        ),
        (
            "over_after",
            1.0,
            reported(
                "pressure line above the reaction after the reflection, (F - R_x) / (ρ g h²/2)",
                q["over_after"],
                q["over_before"],
                "-",
                "the same before the wave (the still-water window): what the line reads that the fluid's momentum does "
                "not",
            ),
        ),
    )
    out = []
    for key, scale, m in measures:
        if spread is not None and key is not None and twins > 1:
            sd, lo, hi = (v / scale for v in spread[key])
            shift = m.value - q[key] / scale  # a measure that is the quantity less one: its range the same way
            text = f"sd {sd:.3g} over {twins} twins, {lo + shift:.4g}–{hi + shift:.4g}"
            m.note = f"{text}; {m.note}" if m.note else text
        out.append(m)
    return tuple(out)


def layer_completeness(s, snapshots: list) -> tuple[np.ndarray, np.ndarray]:
    """The end wall's kernel completeness over :data:`LAYER` (:func:`jsph.walls.kernel_completeness`)
    at each kept snapshot: (their times (s), G)."""
    ws, eps = s.model.walls, float(s.params.physics.eps)
    wall, span = ws.index("end"), tuple(f * H for f in LAYER)
    mass = np.asarray(s.params.mass, float)
    g = [
        wl.kernel_completeness(ws, wall, sn["x"], mass / np.asarray(sn["rho"]), s.model.kernel, eps, span)
        for sn in snapshots
    ]
    return np.array([sn["t"] for sn in snapshots], float), np.array(g)


def median_between(t: np.ndarray, x: np.ndarray, t0: float, t1: float) -> float:
    """The median of ``x`` over t0 ≤ t ≤ t1 (nan where no t is)."""
    inside = (t >= t0) & (t <= t1)
    return float(np.median(x[inside])) if inside.any() else float("nan")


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
