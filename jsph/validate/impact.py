"""Impact: the paper's third flume (h = 0.713 m, a = 0.0864 m, beach 1:14.85, vertical wall):
the gauge at 2.8 m and the three wall probes (53, 73, 93 mm above the beach), each read by
:func:`jsph.analysis.impact_pressure`; the 73 mm probe's first peak and plateau against the
paper's measured 170 and 50 mbar (its sec. 5.4 compares them at that probe).

Judged: the crest at the 2.8 m gauge within 2 % of a (the amplitude the paper fitted to its
gauge there), the first peak at 73 mm between the measured 170 mbar and the paper's highest
computed 265 mbar, the plateau at 73 mm within ±50 % of the measured 50 mbar.

Beyond the quick tier the run has a twin with ρ0 raised by 10⁻⁶ (1000.001 kg/m³, a
round-off-sized change): how far the two readings differ is how far a reading of this
breaking-wave impact can be trusted at that δx. The quick tier's run (5 s) ends after the
crest has passed the gauge and before the wave reaches the wall: only its gauge is judged."""

from __future__ import annotations

from functools import partial

import numpy as np

from jsph import analysis
from jsph import wavemaker as wm
from jsph.validate.core import Case, Measure, register, reported, row, run_scene, within

PAPER_IMPACT = {"first_peak_mbar": 170.0, "plateau_mbar": 50.0}  # measured (Lu et al. 2021, sec. 5.4)
PAPER_COMPUTED_MAX = 265.0  # mbar, the paper's highest computed first peak (175-265 mbar)
PAPER = "Lu et al. (2021) sec. 5.4, measured at 73 mm"


@register("impact")
def impact(tier: str) -> Case:
    """The impact flume and, beyond the quick tier, its round-off twin."""
    dx = {"smoke": 0.085, "quick": 0.08, "standard": 0.02, "paper": 0.0025}[tier]
    t_end = {"smoke": 0.3, "quick": 5.0, "standard": 12.0, "paper": 12.0}[tier]  # the crest passes 2.8 m at 4.2 s
    case = Case("impact", f"Wave impact, δx = {dx} m, {t_end:g} s")
    variants = {"Rusanov + Δρ": {}}
    if tier not in ("smoke", "quick"):
        variants["Rusanov + Δρ, twin: ρ0 × (1 + 10⁻⁶)"] = {"rho0": 1000.001}
    records = {}  # variant -> (t, p [T, probes], t_impact)
    heights = []
    for label, extra in variants.items():
        s, r, base = run_scene("impact", {"dx": dx, "t_end": t_end, "snapshot_every": t_end, "cfl": 1.0, **extra})
        o = r.observables
        t = np.asarray(o["t"])
        g_crest = analysis.crest(t, np.asarray(o["eta"])[:, 0])[1]
        p = np.asarray(o["probes"]).reshape(len(t), -1)  # Pa
        heights = s.config.probes
        reads = [analysis.impact_pressure(t, p[:, j]) for j in range(p.shape[1])]
        coarse = f"δx = {dx} m: {s.config.h / dx:.0f} particles over the depth"
        x_gauge = float(np.atleast_1d(s.config.gauges)[0])
        passes = wm.goring_crest_time(x_gauge, s.config.a, s.config.h) + 0.2 < t_end
        lost = "the wave loses height between the piston and the gauge" if passes else "the run ends before the crest"
        measures = [
            within(
                "crest at the 2.8 m gauge (m)",
                g_crest,
                s.config.a,
                "m",
                "a, the amplitude Lu et al. (2021) fitted to their gauge at 2.8 m",
                0.02,
                note=f"{coarse}: {lost}",
            )
        ]
        for zj, rd in zip(heights, reads):
            at_73 = abs(zj - 0.073) < 1e-9
            mm = f"{zj * 1000:.0f} mm"
            peak, plateau = rd["first_peak"] / 100.0, rd["plateau"] / 100.0
            measures.append(reported(f"impact time at {mm} (s)", rd["t_impact"], None, "s", "-"))
            if at_73 and tier not in ("smoke", "quick"):
                twin = "one run's peak at this δx is not reproducible (see the round-off twin)"
                lo, hi = PAPER_IMPACT["first_peak_mbar"], PAPER_COMPUTED_MAX
                ok_peak = lo <= peak <= hi
                ok_plateau = abs(plateau / PAPER_IMPACT["plateau_mbar"] - 1) < 0.5
                measures += [
                    Measure(
                        f"first peak at {mm} (mbar)",
                        peak,
                        lo,
                        "mbar",
                        PAPER + "; the paper computed 175-265 mbar",
                        f"in [{lo:g}, {hi:g}] (measured to the paper's highest computed)",
                        ok_peak,
                        "" if ok_peak else f"{coarse}: {twin}",
                    ),
                    Measure(
                        f"plateau at {mm} (mbar)",
                        plateau,
                        PAPER_IMPACT["plateau_mbar"],
                        "mbar",
                        PAPER,
                        "within 50 %",
                        ok_plateau,
                        "" if ok_plateau else f"{coarse}: {twin}",
                    ),
                ]
            else:
                ref, src = (PAPER_IMPACT, PAPER) if at_73 else ({}, "-")
                measures += [
                    reported(f"first peak at {mm} (mbar)", peak, ref.get("first_peak_mbar"), "mbar", src),
                    reported(f"plateau at {mm} (mbar)", plateau, ref.get("plateau_mbar"), "mbar", src),
                ]
            measures += [
                reported(f"largest pressure in 50 ms at {mm} (mbar)", rd["max"] / 100.0, None, "mbar", "-"),
                reported(f"pressure impulse over 50 ms at {mm} (Pa s)", rd["impulse"], None, "Pa s", "-"),
            ]
        case.rows.append(row(case.name, label, base, *measures))
        ti = next((rd["t_impact"] for rd in reads if np.isfinite(rd["t_impact"])), None)
        records[label] = (t, p, ti)
    case.figure = partial(plot, records=records, heights=heights)
    return case


def plot(ax, records: dict, heights: list) -> None:
    """Each probe's pressure from its run's impact on, main run solid and twin dashed, with
    the measured first peak and plateau."""
    if all(ti is None for _, _, ti in records.values()):
        ax.text(0.5, 0.5, "no probe wetted", transform=ax.transAxes, ha="center")
        return
    for k, (t, p, ti) in enumerate(records.values()):
        if ti is None:
            continue
        near = (t > ti - 0.05) & (t < ti + 0.1)
        for j, zj in enumerate(heights):
            ax.plot(
                t[near] - ti,
                p[near, j] / 100.0,
                color=f"C{j}",
                ls="-" if k == 0 else "--",
                lw=1.2 if k == 0 else 0.9,
                label=f"{zj * 1000:.0f} mm" + ("" if k == 0 else ", twin"),
            )
    ax.axhline(PAPER_IMPACT["first_peak_mbar"], color="k", ls=":", lw=0.8, label="measured first peak")
    ax.axhline(PAPER_IMPACT["plateau_mbar"], color="k", ls="-.", lw=0.8, label="measured plateau")
    ax.set_xlabel("t - t_impact (s), each run from its own impact")
    ax.set_ylabel("wall pressure (mbar)")
    ax.legend(fontsize=6, ncol=2)
