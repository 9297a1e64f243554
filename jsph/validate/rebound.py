"""Rebound: the largest run-up of a soliton at the end wall for a/h from 0.1 to 0.6 against
Su & Mirie (1980), R/h = 2ε + ε²/2 (second order) and + 3ε³/4 (third order), ε the arriving
crest's a/h."""

from __future__ import annotations

from functools import partial

import numpy as np

from jsph import analysis
from jsph import wavemaker as wm
from jsph.validate.core import Case, Measure, register, reported, row
from jsph.validate.soliton import soliton_run


@register("rebound")
def rebound(tier: str) -> Case:
    """Run-up within 0.5 δx + 10 % of the third order, for the crest that arrives."""
    six = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    ratios = {"smoke": [0.3], "quick": [0.1, 0.3], "standard": six, "paper": six}
    dx = {"smoke": 0.0125, "quick": 0.0125, "standard": 0.01, "paper": 0.0025}[tier]
    h, length = 0.1, 1.5
    case = Case("rebound", f"Soliton run-up at a wall, δx = {dx} m, 1.5 m flume")
    pts = []
    for e in ratios[tier]:
        a = round(e * h, 12)  # 0.78 * 0.1 is 0.07800000000000001 in floating point
        t_wall = wm.goring_crest_time(length, a, h)
        s, r, base, gauges = soliton_run(a, dx, length, t_wall + 0.6)
        o = r.observables
        arrive = analysis.sech2_fit(o["t"], o["eta"][:, 1], h, before=t_wall)[0]  # the crest 1 m from the piston
        runup = float(np.max(o["runup"]))
        eps = arrive / h
        r2 = h * (2 * eps + 0.5 * eps**2)
        r3 = r2 + h * 0.75 * eps**3
        case.rows.append(
            row(
                case.name,
                f"a/h = {e}",
                base,
                # judged against the third order: the second order leaves out 3ε³/4, which at
                # ε = 0.5 is 0.09 h, as large as the 10 % tolerance itself
                Measure(
                    "run-up R (m)",
                    runup,
                    r3,
                    "m",
                    "Su & Mirie (1980), third order R/h = 2ε + ε²/2 + 3ε³/4, arriving crest (sech² fit, 1 m gauge)",
                    "within 0.5 δx + 10 %",
                    abs(runup - r3) < 0.5 * dx + 0.1 * r3,
                ),
                reported("run-up against second order (m)", runup, r2, "m", "R/h = 2ε + ε²/2 (Su & Mirie 1980)"),
                reported("arriving crest a/h", eps, e, "-", "the wave made"),
            )
        )
        pts.append((e, eps, runup / h))
    case.figure = partial(plot, pts=pts)
    return case


def plot(ax, pts) -> None:
    """R/h against ε: the second and third order, and jsph at the arriving crest's ε."""
    ee = np.linspace(0.05, 0.65, 50)
    ax.plot(ee, 2 * ee + 0.5 * ee**2, "k-", label="2ε + ε²/2")
    ax.plot(ee, 2 * ee + 0.5 * ee**2 + 0.75 * ee**3, "k--", label="+ 3ε³/4")
    ax.plot([p[1] for p in pts], [p[2] for p in pts], "o", label="jsph (ε of the arriving crest)")
    ax.set_xlabel("a/h")
    ax.set_ylabel("R/h")
    ax.legend(fontsize=7)
