"""Soliton: a/h = 0.25 on h = 0.1 m down a 2.5 m flume and back, the paper's second flume:
amplitude against distance, celerity against eq. 16 within the paper's 1 %, the crest's
profile against sech², run-up against Su & Mirie (1980), and the amplitude lost in the
rebound against the paper's 5.6 %. Crest heights and times are those of a sech² fitted over
each passage (:func:`jsph.analysis.sech2_fit`)."""

from __future__ import annotations

from functools import partial
from typing import Optional

import numpy as np

from jsph import analysis
from jsph import wavemaker as wm
from jsph.validate.core import Case, Measure, register, reported, row, run_scene, within

PAPER_REBOUND_LOSS = 0.056  # amplitude lost after the rebound at a/h = 0.25 (Lu et al. 2021, sec. 3.2)


def sech2_profile_error(t: np.ndarray, eta: np.ndarray, a: float, h: float, g: float = 9.81) -> float:
    """RMS of η(t) - a_m sech²(κ c (t - t_c)) over the crest |t - t_c| < 3/(κc), relative to
    the measured crest a_m, with κ = √(3a_m/(4h³)) and c = √(g(h + a_m)) (no fitted width)."""
    tc, am = analysis.crest(t, eta)
    kc = np.sqrt(3 * am / (4 * h**3)) * np.sqrt(g * (h + am))
    sel = np.abs(t - tc) < 3 / kc
    model = am / np.cosh(kc * (t[sel] - tc)) ** 2
    return float(np.sqrt(np.mean((eta[sel] - model) ** 2)) / am)


def soliton_run(a: float, dx: float, length: float, t_end: float, extra: Optional[dict] = None, keep=False):
    """The soliton scene with gauges at 0.5, 1, 1.5, 2 m (those inside the flume) and one by
    the wall: (setup, result, row, gauges)."""
    gauges = [g for g in (0.5, 1.0, 1.5, 2.0) if g < length - 0.05] + [round(length - 0.01, 6)]
    cfg = {
        "dx": dx,
        "length": length,
        "a": a,
        "h": 0.1,
        "t_end": t_end,
        "cfl": 1.0,
        "snapshot_every": t_end,
        "gauges": gauges,
        "probes": [],
        **(extra or {}),
    }
    if keep:
        cfg["snapshot_every"] = 0.05
    return (*run_scene("soliton", cfg, keep_snapshots=keep), gauges)


@register("soliton")
def soliton(tier: str) -> Case:
    """The soliton a/h = 0.25 and its rebound."""
    dx = {"smoke": 0.0125, "quick": 0.0125, "standard": 0.005, "paper": 0.0025}[tier]
    a, h = 0.025, 0.1
    length = 1.1 if tier == "smoke" else 2.5
    t_wall = wm.goring_crest_time(length, a, h)
    t_end = t_wall + 0.7 if tier == "smoke" else 4.4
    case = Case("soliton", f"Soliton a/h = 0.25, δx = {dx} m, {length:g} m flume")
    s, r, base, gauges = soliton_run(a, dx, length, t_end)
    o = r.observables
    t, eta = o["t"], o["eta"]
    k = len(gauges) - 1  # the gauges before the one by the wall: 0.5, 1, 1.5, 2 m in the 2.5 m flume
    at_1, last = gauges[1], gauges[k - 1]
    # crest heights and times from a sech² fit over each passage (the highest sample carries
    # the gauge's δx-scale noise; it is reported beside, at the last gauge)
    crests = [analysis.sech2_fit(t, eta[:, j], h, before=t_wall) for j in range(k)]
    amps = np.array([c[0] for c in crests]) / a
    peak_last = analysis.crest(t, eta[:, k - 1], before=t_wall)[1] / a
    c_meas = analysis.celerity(np.array(gauges[:k]), np.array([c[1] for c in crests]))
    c16, c15 = float(wm.solitary_celerity(a, h)), float(wm.solitary_celerity_higher(a, h))
    prof_err = sech2_profile_error(t[t < t_wall], eta[t < t_wall, 1], a, h)
    a_arrive = crests[k - 1][0]
    runup = float(np.max(o["runup"]))
    r2 = analysis.runup_theory(a_arrive, h)
    # the reflected crest passes the last gauge after the wall: its height against the incident one
    back = analysis.sech2_fit(t, eta[:, k - 1], h, after=t_wall + 0.2)[0]
    loss = 1.0 - back / a_arrive
    per_depth = f"{h / dx:.0f} particles over the depth"
    kept = "a soliton keeps its amplitude; 3 % holds the ~1.5-2 % reshaping of the generated wave (soliton-width)"
    case.rows.append(
        row(
            case.name,
            "Rusanov + Δρ, a/h = 0.25",
            base,
            within(f"crest a({at_1:g} m) / a", float(amps[1]), 1.0, "-", kept, 0.03, note=per_depth),
            within(f"crest a({last:g} m) / a", float(amps[k - 1]), 1.0, "-", kept, 0.03, note=per_depth),
            reported(f"crest a({last:g} m) / a, highest sample", float(peak_last), 1.0, "-", "as above"),
            within(
                f"celerity {gauges[0]:g}-{last:g} m (m/s)",
                c_meas,
                c16,
                "m/s",
                "Lu et al. (2021) eq. 16, c = √(g(h + a)); 1 %, the paper's agreement at h/20",
                0.01,
                note=per_depth,
            ),
            reported("celerity against eq. 15 (m/s)", c_meas, c15, "m/s", "Lu et al. (2021) eq. 15"),
            Measure(
                f"crest profile at {at_1:g} m: RMS(η - sech²) / a_m",
                prof_err,
                0.0,
                "-",
                "sech² of the measured crest, κ = √(3a/4h³) (no fitted width)",
                "< 0.03",
                prof_err < 0.03,
            ),
            Measure(
                "wall run-up (m)",
                runup,
                r2,
                "m",
                "Su & Mirie (1980) second order, for the arriving crest",
                "within 0.5 δx + 10 %",
                abs(runup - r2) < 0.5 * dx + 0.1 * r2,
                "",
            ),
            Measure(
                f"amplitude lost after the rebound (at {last:g} m)",
                float(loss),
                PAPER_REBOUND_LOSS,
                "-",
                "Lu et al. (2021) sec. 3.2: 5.6 % at δx = 2.5 mm",
                "≤ 0.056 (the paper's loss)",
                loss <= PAPER_REBOUND_LOSS,
                "" if loss <= PAPER_REBOUND_LOSS else f"{per_depth}: the coarse crest dissipates on the wall",
            ),
        )
    )
    case.figure = partial(plot, x=gauges[:k], amps=amps)
    return case


def plot(ax, x, amps) -> None:
    """The crest height (sech² fit) at each gauge over a."""
    ax.plot(x, amps, "o-", label="crest / a")
    ax.axhline(1.0, color="k", lw=0.5)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("crest height / a")
    ax.set_ylim(0.7, 1.1)
    ax.legend()
