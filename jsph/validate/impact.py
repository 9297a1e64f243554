"""Impact: the paper's third flume (h = 0.713 m, a = 0.0864 m, beach 1:14.85, vertical wall):
the gauge at 2.8 m and the three wall probes (53, 73, 93 mm above the beach), read as a
laboratory reads an impact, as a distribution over repeats: an ensemble of round-off twins
(ρ0 × (1 + k 10⁻⁶), :func:`jsph.ensemble.twins`; 4 beyond the smoke size), each probe read from
its raw record through a sensor that averages over 0.6 ms (the paper's 5 δt at its δx = 2.5
mm, the same time at every δx; :func:`jsph.analysis.sensor_average`) by
:func:`jsph.analysis.impact_pressure` (the first peak within 5 ms of wetting, the plateau
5–25 ms after it, the pressure impulse over 50 ms).

Judged: each member's crest at the 2.8 m gauge within 2 % of a (the amplitude the paper fitted
to its gauge there); over the members, at 73 mm (the paper's sec. 5.4 compares there), the
mean first peak between the measured 170 mbar and the paper's highest computed 265 mbar and
the mean plateau within ±50 % of the measured 50 mbar, each band widened by two standard
errors of the ensemble's mean (sd / √n): the spread of the twins is the criterion's basis.
Each probe is read twice, each reading judged alike: the wall's fitted pressure over the
sensor's face and its share of the end wall's reaction (the run records it;
:func:`jsph.observables.probes.reaction_reading`), tagged "(reaction)". The smoke size (one
run, 0.3 s) ends long before the crest reaches the gauge: only its gauge is read, not judged."""

from __future__ import annotations

from functools import partial

import numpy as np

from jsph import analysis, ensemble
from jsph import wavemaker as wm
from jsph.validate.core import Case, Measure, kept_run, register, reported, row, run_scene, two_panels, within

PAPER_IMPACT = {"first_peak_mbar": 170.0, "plateau_mbar": 50.0}  # measured (Lu et al. 2021, sec. 5.4)
PAPER_COMPUTED_MAX = 265.0  # mbar, the paper's highest computed first peak (175-265 mbar)
PAPER = "Lu et al. (2021) sec. 5.4, measured at 73 mm"
SENSOR_WINDOW = 0.0006  # s: the paper's 5 δt at δx = 2.5 mm
TRACE = (-0.01, 0.05)  # s about each member's own impact, for the figure
READINGS = {"": "probes_raw", " (reaction)": "reaction_probes_raw"}  # name tag: each reading's raw record


@register("impact")
def impact(tier: str) -> Case:
    """The impact flume's round-off twins: the gauge of each, the wall probes over all."""
    dx = {"smoke": 0.085, "quick": 0.04, "standard": 0.02, "paper": 0.0025}[tier]
    t_end = {"smoke": 0.3, "quick": 9.5, "standard": 9.5, "paper": 9.5}[tier]  # the impact is over by 9.0 s
    n = 1 if tier == "smoke" else 4
    case = Case("impact", f"Wave impact, δx = {dx} m, {t_end:g} s, {n} round-off twin{'s' if n > 1 else ''}")
    readings = []  # per member: {tag: {height: impact_pressure dict}}
    traces = []  # per member: {tag: {height: (t - t_impact, p)}}
    heights, bases = [], []
    run = {"dx": dx, "t_end": t_end, "snapshot_every": t_end, "cfl": 1.0, "reaction": "end"}
    for k, cfg in enumerate(ensemble.twins(run, n)):
        s, r, base = run_scene("impact", cfg, out=kept_run(f"impact_{tier}_{k:03d}"))
        bases.append(base)
        o = r.observables
        t = np.asarray(o["t"])
        g_crest = analysis.crest(t, np.asarray(o["eta"])[:, 0])[1]
        heights = list(s.config.probes)
        reads, near_impact = {}, {}
        for tag, key in READINGS.items():
            raw = np.asarray(o[key]).reshape(len(t), -1)  # Pa, every step
            p = analysis.sensor_average(raw, float(s.dt), SENSOR_WINDOW)
            reads[tag] = {z: analysis.impact_pressure(t, p[:, j]) for j, z in enumerate(heights)}
            near_impact[tag] = {
                z: (t[near] - rd["t_impact"], p[near, j])
                for j, (z, rd) in enumerate(reads[tag].items())
                if np.isfinite(rd["t_impact"])
                for near in [(t >= rd["t_impact"] + TRACE[0]) & (t <= rd["t_impact"] + TRACE[1])]
            }
        readings.append(reads)
        traces.append(near_impact)
        coarse = f"δx = {dx} m: {s.config.h / dx:.0f} particles over the depth"
        x_gauge = float(np.atleast_1d(s.config.gauges)[0])
        passes = wm.goring_crest_time(x_gauge, s.config.a, s.config.h) + 0.2 < t_end
        measure = within if passes else _not_judged
        measures = [
            measure(
                "crest at the 2.8 m gauge (m)",
                g_crest,
                s.config.a,
                "m",
                "a, the amplitude Lu et al. (2021) fitted to their gauge at 2.8 m",
                0.02,
                note=f"{coarse}: the wave loses height between the piston and the gauge",
            )
        ]
        for tag in READINGS:
            for z, rd in reads[tag].items():
                mm = f"{z * 1000:.0f} mm{tag}"
                ref, src = (PAPER_IMPACT, PAPER) if abs(z - 0.073) < 1e-9 else ({}, "-")
                measures += [
                    reported(f"impact time at {mm} (s)", rd["t_impact"], None, "s", "-"),
                    reported(
                        f"first peak at {mm} (mbar)", rd["first_peak"] / 100.0, ref.get("first_peak_mbar"), "mbar", src
                    ),
                    reported(f"plateau at {mm} (mbar)", rd["plateau"] / 100.0, ref.get("plateau_mbar"), "mbar", src),
                    reported(f"pressure impulse over 50 ms at {mm} (Pa s)", rd["impulse"], None, "Pa s", "-"),
                ]
        label = "Rusanov + Δρ" + (f", twin {k}: ρ0 × (1 + {k}·10⁻⁶)" if k else "")
        case.rows.append(row(case.name, label, base, *measures))
    if n > 1:
        case.rows.append(_ensemble_row(case.name, bases, readings, heights, dx, s.config.h))
    case.figure = partial(plot, traces=traces, heights=heights)
    return case


def _not_judged(name, value, reference, unit, source, rel, note=""):
    """The gauge's reading where the run ends before the crest reaches it."""
    return Measure(name, value, reference, unit, source, "not judged: the run ends before the crest", None)


def _ensemble_row(name: str, bases: list, readings: list, heights: list, dx: float, h: float) -> dict:
    """Over the members (their runs' rows ``bases``): each probe's first peak, plateau and
    impulse in each reading (:data:`READINGS`), their mean and spread; at 73 mm the mean
    first peak and plateau judged, the bands widened by 2 sd / √n. The row's steps and wall
    time are the members' sums."""
    n = len(readings)
    measures = []
    for tag in READINGS:
        measures += _ensemble_measures([rd[tag] for rd in readings], heights, dx, h, tag)
    steps, wall = sum(b["steps"] for b in bases), sum(b["wall_time_s"] for b in bases)
    summary = {**bases[-1], "measures": [], "steps": steps, "wall_time_s": wall, "steps_per_s": steps / max(wall, 1e-9)}
    return row(name, f"ensemble of {n} round-off twins", summary, *measures)


def _ensemble_measures(readings: list, heights: list, dx: float, h: float, tag: str) -> list[Measure]:
    """:func:`_ensemble_row`'s measures of one reading (``readings``: per member, {height:
    impact_pressure dict}; ``tag`` names it)."""
    measures = []
    for z in heights:
        mm = f"{z * 1000:.0f} mm{tag}"
        at_73 = abs(z - 0.073) < 1e-9
        for key, what, scale, unit in (
            ("first_peak", "first peak", 0.01, "mbar"),
            ("plateau", "plateau", 0.01, "mbar"),
            ("impulse", "pressure impulse over 50 ms", 1.0, "Pa s"),
        ):
            st = analysis.spread([rd[z][key] for rd in readings])
            if not st["n"]:
                measures.append(reported(f"{what} at {mm}, mean over the twins ({unit})", np.nan, None, unit, "-"))
                continue
            mean, sd, se = st["mean"] * scale, st["sd"] * scale, 2.0 * st["sd"] * scale / np.sqrt(st["n"])
            spread_note = f"sd {sd:.3g} {unit} over {st['n']} twins, {st['min'] * scale:.3g}–{st['max'] * scale:.3g}"
            if at_73 and key == "first_peak":
                lo, hi = PAPER_IMPACT["first_peak_mbar"] - se, PAPER_COMPUTED_MAX + se
                ok = lo <= mean <= hi
                measures.append(
                    Measure(
                        f"first peak at {mm}, mean over the twins (mbar)",
                        mean,
                        PAPER_IMPACT["first_peak_mbar"],
                        unit,
                        PAPER + "; the paper computed 175-265 mbar",
                        "in [170, 265] ± 2 sd/√n (measured to the paper's highest computed)",
                        ok,
                        spread_note if ok else f"{spread_note}; δx = {dx} m: {h / dx:.0f} particles over the depth",
                    )
                )
            elif at_73 and key == "plateau":
                ref = PAPER_IMPACT["plateau_mbar"]
                ok = abs(mean - ref) <= 0.5 * ref + se
                measures.append(
                    Measure(
                        f"plateau at {mm}, mean over the twins (mbar)",
                        mean,
                        ref,
                        unit,
                        PAPER,
                        "within 50 % ± 2 sd/√n",
                        ok,
                        spread_note if ok else f"{spread_note}; δx = {dx} m: {h / dx:.0f} particles over the depth",
                    )
                )
            else:
                measures.append(reported(f"{what} at {mm}, mean over the twins ({unit})", mean, None, unit, "-"))
            measures.append(reported(f"{what} at {mm}, sd over the twins ({unit})", sd, None, unit, "-"))
    return measures


def plot(ax, traces: list, heights: list) -> None:
    """Each probe's pressure about each member's own impact, the fitted pressure on the left
    and the reaction's reading on the right: the twins' band (least to largest) and their
    mean, with the measured first peak and plateau at 73 mm."""
    for ax_k, (tag, title) in zip(two_panels(ax), (("", "fitted pressure"), (" (reaction)", "the reaction's reading"))):
        draw_reading(ax_k, [tr[tag] for tr in traces], heights)
        ax_k.set_title(f"probes: {title}", fontsize=9)


def draw_reading(ax, traces: list, heights: list) -> None:
    """One reading's traces (per member, {height: (t - t_impact, p)}) about the impacts."""
    if not any(traces):
        ax.text(0.5, 0.5, "no probe wetted", transform=ax.transAxes, ha="center")
        return
    grid = np.arange(TRACE[0], TRACE[1], 1e-4)
    for j, z in enumerate(heights):
        mine = [(tr[z][0], tr[z][1] / 100.0) for tr in traces if z in tr]
        if not mine:
            continue
        t, lo, mean, hi = analysis.band(mine, grid)
        ax.fill_between(1000 * t, lo, hi, color=f"C{j}", alpha=0.2, lw=0)
        ax.plot(1000 * t, mean, color=f"C{j}", lw=1.2, label=f"{z * 1000:.0f} mm, mean of {len(mine)}")
    ax.axhline(PAPER_IMPACT["first_peak_mbar"], color="k", ls=":", lw=0.8, label="measured first peak (73 mm)")
    ax.axhline(PAPER_IMPACT["plateau_mbar"], color="k", ls="-.", lw=0.8, label="measured plateau (73 mm)")
    ax.set_xlabel("t - t_impact (ms), each twin from its own impact")
    ax.set_ylabel("wall pressure (mbar), twins' band")
    ax.legend(fontsize=6, ncol=2)
