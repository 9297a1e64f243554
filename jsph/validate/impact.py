"""Impact: the paper's third flume (h = 0.713 m, a = 0.0864 m, beach 1:14.85, vertical wall):
the gauge at 2.8 m and the three wall probes (53, 73, 93 mm above the beach), read as a
laboratory reads an impact, as a distribution over repeats: an ensemble of round-off twins
(ρ0 × (1 + k 10⁻⁶), :func:`jsph.ensemble.twins`; 4 beyond the smoke size), each probe read from
its raw record through a sensor that averages over 0.6 ms (the paper's 5 δt at its δx = 2.5
mm, the same time at every δx; :func:`jsph.analysis.sensor_average`) by
:func:`jsph.analysis.impact_pressure` (the first peak within 5 ms of wetting, the plateau
5–25 ms after it, the pressure impulse over 50 ms).

Judged: the crest at the 2.8 m gauge within 2 % of a (the amplitude the paper fitted to its
gauge there; each member's, or a window's driving run's); over the members, at 73 mm (the
paper's sec. 5.4 compares there), the mean first peak between the measured 170 mbar and the
paper's highest computed 265 mbar and the mean plateau within ±50 % of the measured 50 mbar,
each band widened by two standard errors of the ensemble's mean (sd / √n): the spread of
the twins is the criterion's basis.
Each probe is read twice, each reading judged alike: the wall's fitted pressure over the
sensor's face and its share of the end wall's reaction (the run records it;
:func:`jsph.observables.probes.reaction_reading`), tagged "(reaction)". The smoke size (one
window at 0.05 m driven by the whole flume at 0.085 m, 0.3 s) ends long before the crest
reaches the gauge: only its gauge is read, not judged.

The quick tier runs the whole flume for each twin (δx = 0.04 m). The standard tier spends its
resolution where the load is made: one run of the whole flume at 0.02 m with a row of gauges
every 80 mm past x_c = 8 m drives the twins of the nested window [8 m, wall] at 0.01 m
(:mod:`jsph.window`, starting with the flume: ``window_t0 = 0``); the crest at 2.8 m is the
driving run's. With ``jsph validate --runs DIR`` the runs are kept under the names
``benchmarks/window_ensemble.sh`` gives them (``full_0.02_row_8.h5``,
``window_0.01_from_0.02_at_8.stroke.csv``, ``twins_0.01_from_0.02_at_8_reaction/member_00K.h5``),
so a folder made by ``READING=reaction sh benchmarks/window_ensemble.sh DIR 0.01 0.02 4 8`` is
read back rather than run again (each run is read only where its configuration is this case's
to the last key)."""

from __future__ import annotations

import os
import tempfile
from functools import partial

import numpy as np

from jsph import analysis, ensemble
from jsph import wavemaker as wm
from jsph import window as win
from jsph.validate.core import Case, Measure, kept_run, register, reported, row, run_scene, two_panels, within

PAPER_IMPACT = {"first_peak_mbar": 170.0, "plateau_mbar": 50.0}  # measured (Lu et al. 2021, sec. 5.4)
PAPER_COMPUTED_MAX = 265.0  # mbar, the paper's highest computed first peak (175-265 mbar)
PAPER = "Lu et al. (2021) sec. 5.4, measured at 73 mm"
SENSOR_WINDOW = 0.0006  # s: the paper's 5 δt at δx = 2.5 mm
TRACE = (-0.01, 0.05)  # s about each member's own impact, for the figure
READINGS = {"": "probes_raw", " (reaction)": "reaction_probes_raw"}  # name tag: each reading's raw record
# tier: (x_c (m), δx of the whole-flume run that drives the window (m)); the other tiers run the whole flume
WINDOW = {"smoke": (8.0, 0.085), "standard": (8.0, 0.02)}
ROW = 16  # the driving run's gauges past x_c, every 80 mm (the piston reads its velocity there)


@register("impact")
def impact(tier: str) -> Case:
    """The impact flume's round-off twins: the gauge of each, the wall probes over all."""
    dx = {"smoke": 0.05, "quick": 0.04, "standard": 0.01, "paper": 0.0025}[tier]
    t_end = {"smoke": 0.3, "quick": 9.5, "standard": 9.5, "paper": 9.5}[tier]  # the impact is over by 9.0 s
    n = 1 if tier == "smoke" else 4
    case = Case("impact", f"Wave impact, δx = {dx} m, {t_end:g} s, {n} round-off twin{'s' if n > 1 else ''}")
    readings = []  # per member: {tag: {height: impact_pressure dict}}
    traces = []  # per member: {tag: {height: (t - t_impact, p)}}
    heights, bases = [], []
    run = {"dx": dx, "t_end": t_end, "snapshot_every": t_end, "cfl": 1.0, "reaction": "end"}
    windowed = tier in WINDOW
    with tempfile.TemporaryDirectory() as scratch:  # a window's driving run and stroke where no --runs keeps them
        members, named = _window_members(case, tier, run, scratch) if windowed else (run, f"impact_{tier}_{{k:03d}}")
        if windowed:
            case.title += (
                f", in the window from {members['window_start']:g} m driven by the whole flume at {WINDOW[tier][1]} m"
            )
        for k, cfg in enumerate(ensemble.twins(members, n)):
            s, r, base = run_scene("impact", cfg, out=kept_run(named.format(k=k)))
            _read_member(case, k, s, r, base, readings, traces, bases)
            heights = list(s.config.probes)
    if n > 1:
        case.rows.append(_ensemble_row(case.name, bases, readings, heights, dx, s.config.h))
    case.figure = partial(plot, traces=traces, heights=heights)
    return case


def _window_start(x: float, dx: float) -> float:
    """The line of the whole flume's lattice at ``dx`` nearest ``x`` (its columns are 14.5 m /
    round(14.5 m / dx) apart), as ``benchmarks/window_ensemble.sh`` places a window's start."""
    step = 14.5 / round(14.5 / dx)
    return float(f"{round(x / step) * step:.9g}")


def _window_members(case: Case, tier: str, run: dict, scratch: str) -> tuple[dict, str]:
    """The window's twins' configuration and their kept runs' name pattern: runs the whole
    flume at the tier's driving δx (kept as ``full_DX_row_XC``; its row reported in
    ``case``, its crest at 2.8 m judged) and writes the piston's stroke from it."""
    x_c, coarse = WINDOW[tier]
    start = _window_start(x_c, run["dx"])
    past = [float(f"{start + 0.08 * k:.9g}") for k in range(ROW)]
    drive = {k: run[k] for k in ("t_end", "snapshot_every", "cfl")}
    drive.update(dx=coarse, gauges=[2.8, *past, 13.5])
    kept = kept_run(f"full_{coarse:g}_row_{start:.9g}")
    out = kept or os.path.join(scratch, "drive.h5")
    s, r, base = run_scene("impact", drive, out=out)
    case.rows.append(row(case.name, f"driving run: the whole flume at {coarse} m", base, _gauge_crest(s, r)))
    name = f"{run['dx']:g}_from_{coarse:g}_at_{start:.9g}"
    stroke = os.path.join(os.path.dirname(kept) if kept else scratch, f"window_{name}.stroke.csv")
    info = win.coupling(out, start, stroke, 0.0)
    members = {
        **run,
        "gauges": [13.5],
        "window_start": start,
        "window_t0": 0.0,
        "window_stroke": info["window_stroke"],
        "checkpoint_every": 0.5,
    }
    return members, f"twins_{name}_reaction/member_{{k:03d}}"


def _gauge_crest(s, r) -> Measure:
    """The crest at the run's first gauge: judged within 2 % of a at the paper's 2.8 m gauge
    (where the run lasts until the crest has passed it), reported at any other (a window's
    gauge by the wall)."""
    crest = analysis.crest(np.asarray(r.observables["t"]), np.asarray(r.observables["eta"])[:, 0])[1]
    x_gauge = float(np.atleast_1d(s.config.gauges)[0])
    if abs(x_gauge - 2.8) > 1e-9:
        return reported(f"crest at the {x_gauge:g} m gauge (m)", crest, None, "m", "-")
    passes = wm.goring_crest_time(x_gauge, s.config.a, s.config.h) + 0.2 < float(s.config.t_end)
    dx = float(s.config.dx)
    return (within if passes else _not_judged)(
        "crest at the 2.8 m gauge (m)",
        crest,
        s.config.a,
        "m",
        "a, the amplitude Lu et al. (2021) fitted to their gauge at 2.8 m",
        0.02,
        note=f"δx = {dx} m: {s.config.h / dx:.0f} particles over the depth: "
        "the wave loses height between the piston and the gauge",
    )


def _read_member(case: Case, k: int, s, r, base: dict, readings: list, traces: list, bases: list) -> None:
    """Twin ``k``'s row into ``case`` — its gauge's crest (:func:`_gauge_crest`), each probe's
    impact in each reading — and its readings, traces about the impact and run row appended
    to ``readings``, ``traces``, ``bases``."""
    bases.append(base)
    o = r.observables
    t = np.asarray(o["t"])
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
    measures = [_gauge_crest(s, r)]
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
