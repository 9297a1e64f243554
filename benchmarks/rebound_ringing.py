"""The rebound case's foot pressure: what it oscillates by, at what period, against the sound
speed, and its dip read through sensors of several lengths, the model and SGN's alike.

    python benchmarks/rebound_ringing.py --ratio 0.5 --dx 0.0125 --c0-factor 10 20 40 [--twin K] \\
        [--set KEY=VALUE ...] [--record benchmarks/results/rebound_ringing.jsonl]

Each run is the ``rebound`` case's reflection (:mod:`jsph.validate.rebound`: a soliton a/h in
the 2.5 m flume, h = 0.1 m) at the sound speed c0 = FACTOR √(g (h + a)). The foot pressure
above still water (the wall line's lowest point) is read through the case's 10 ms sensor; its
oscillation is that record less its 80 ms moving average over ±0.3 s about its largest value:
printed are its RMS over the largest value, the period of its strongest component between 5
and 100 Hz, and beside it the column's acoustic period 4 d / c0 (d the depth at the wall at
that time, and h), and the quartiles of the periods white noise gives through the same
reading (the band that reading passes, about 30-70 ms: a period inside it is no mode of the
model's, only the noise's colour). The dip (the foot pressure at the run-up's top over its
largest) is read through moving averages of 10-80 ms, SGN's reflection of a wave of the
arriving height read through the same ones. At the foot and 20-80 mm up the wall both
readings of a probe, fitted to the particles' pressure and the reaction's, give the
oscillation's RMS, and that of the step-to-step part the 10 ms sensor takes out, and their
largest value through the 10 ms sensor against SGN's pressure at the same height. ``--twin
K`` runs the round-off twin ρ0 × (1 + K 10⁻⁶).
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from jsph import analysis, provenance, sgn
from jsph import wavemaker as wm
from jsph.validate import rebound as rb
from jsph.validate.soliton import soliton_run

SENSORS = (0.01, 0.02, 0.04, 0.06, 0.08)  # s: the moving averages the dip is read through
SMOOTH = 0.08  # s: the moving average the oscillation is taken about
SPAN = 0.3  # s either side of the foot pressure's largest value
HEIGHTS = (0.02, 0.04, 0.06, 0.08)  # m up the wall, beside its foot, where both readings' oscillation is read


def strongest_period(t: np.ndarray, x: np.ndarray, k: int) -> tuple[float, np.ndarray, np.ndarray]:
    """(the period (s) of the strongest component between 5 and 100 Hz of ``x``'s oscillation
    about its 80 ms mean over ±0.3 s about index ``k``, read through the 10 ms sensor; the
    sensed record; the oscillation)."""
    sensed = rb.moving_average(t, x, rb.SENSOR_S)
    span = (t > t[k] - SPAN) & (t < t[k] + SPAN)
    wiggle = (sensed - rb.moving_average(t, x, SMOOTH))[span]
    wiggle = wiggle - wiggle.mean()
    freq = np.fft.rfftfreq(len(wiggle), float(np.median(np.diff(t))))
    power = np.abs(np.fft.rfft(wiggle * np.hanning(len(wiggle)))) ** 2
    band = (freq > 5.0) & (freq < 100.0)
    return 1.0 / float(freq[band][np.argmax(power[band])]), sensed, wiggle


def noise_periods(t: np.ndarray, k: int, trials: int = 200) -> list[float]:
    """The strongest periods that white noise sampled at ``t`` gives through the same reading
    (:func:`strongest_period`): the band the reading itself passes. Quartiles of 32-60 ms at
    the rebound's sampling at h/8 and CFL 1: a period there says nothing of the record."""
    rng = np.random.default_rng(0)
    found = sorted(strongest_period(t, rng.standard_normal(len(t)), k)[0] for _ in range(trials))
    return [found[trials // 4], found[trials // 2], found[3 * trials // 4]]


def ringing(e: float, dx: float, c0_factor: float, twin: int = 0, settings: dict | None = None) -> dict:
    """One reflection's foot-pressure oscillation and dips (see the module's docstring);
    ``settings``: further configuration keys of the run (``--set``)."""
    h, g = rb.H, wm.G
    a, t_wall, t_end = rb.reflection_times(e)
    extra = {"c0_factor": c0_factor, **({"rho0": 1000.0 * (1.0 + twin * 1e-6)} if twin else {}), **(settings or {})}
    heights = [0.5 * dx, *HEIGHTS]  # the foot (the wall line's lowest point), then up the wall
    extra = {"reaction": "end", "probes": heights, "probe_size": 0.0, **extra}
    s, r, base, gauges = soliton_run(a, dx, rb.LENGTH, t_end, extra)
    o = r.observables
    t = np.asarray(o["t"])
    arrive = analysis.sech2_fit(t, o["eta"][:, len(gauges) - 2], h, before=t_wall)[0]
    ref = sgn.reflect(arrive, h, g=g)
    y_foot = float(s.model.observers.wall_line_y()[0])
    p = np.asarray(o["p_max"]) / float(s.config.rho0)
    still = (t > rb.STILL_S[0]) & (t < rb.STILL_S[1])
    p = p - np.median(p[still])
    ref_p = ref.pressure(y_foot) - g * (h - y_foot)
    runup = np.asarray(o["runup"])
    k = int(np.argmax(rb.moving_average(t, p, rb.SENSOR_S)))
    period, sensed, wiggle = strongest_period(t, p, k)
    depth = h + float(np.interp(t[k], t, runup))
    top = int(np.argmax(rb.moving_average(t, runup, rb.SENSOR_S)))
    by_height, largest = {}, {"fitted": [], "reaction": []}

    def sgn_at(y: float) -> np.ndarray:  # SGN's pressure above still water at height y (m²/s²)
        return ref.pressure(y) - g * (h - y)

    for name, key in (("fitted", "probes_raw"), ("reaction", "reaction_probes_raw")):
        rows, record = [], np.asarray(o[key]) / float(s.config.rho0)
        for j, y in enumerate(heights):
            pj = record[:, j]
            pj = pj - np.median(pj[still])
            kj = int(np.argmax(rb.moving_average(t, pj, rb.SENSOR_S)))
            _, sensed_j, wiggle_j = strongest_period(t, pj, kj)
            span = (t > t[kj] - SPAN) & (t < t[kj] + SPAN)
            step = (pj - sensed_j)[span]  # what the 10 ms sensor takes out: the step-to-step part
            rows.append([y, float(np.std(wiggle_j) / sensed_j[kj]), float(np.std(step) / sensed_j[kj])])
            largest[name].append(float(sensed_j[kj] / np.max(rb.moving_average(ref.t, sgn_at(y), rb.SENSOR_S)) - 1.0))
        by_height[name] = rows
    dips = {}
    for w in SENSORS:
        pm, rm = rb.moving_average(t, p, w), rb.moving_average(ref.t, ref_p, w)
        dips[f"{1000 * w:g} ms"] = [float(pm[top] / pm.max()), float(rm[np.argmax(ref.runup)] / rm.max())]
    return {
        "a_over_h": e,
        "dx": dx,
        "c0_factor": c0_factor,
        "twin": twin,
        "settings": settings or {},
        "c0": float(s.c0),
        "arriving_a_over_h": float(arrive / h),
        "oscillation_rms_over_largest": float(np.std(wiggle) / sensed[k]),
        "oscillation_period_s": period,
        "white_noise_period_quartiles_s": noise_periods(t, k),
        "acoustic_period_depth_s": 4.0 * depth / float(s.c0),
        "acoustic_period_h_s": 4.0 * h / float(s.c0),
        "dip_model_sgn": dips,
        "oscillation_by_height": by_height,
        "largest_vs_sgn_by_height": {"heights_m": heights, **largest},
        "wall_time_s": float(base["wall_time_s"]),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ratio", type=float, default=0.5, help="a/h")
    ap.add_argument("--dx", type=float, default=0.0125)
    ap.add_argument("--c0-factor", dest="c0_factor", type=float, nargs="+", default=[10.0])
    ap.add_argument("--twin", type=int, default=0)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a configuration key (JSON value)")
    ap.add_argument("--record", help="append one JSON line per run, with the command's provenance")
    args = ap.parse_args(argv)
    command = " ".join(["python", "benchmarks/rebound_ringing.py", *(argv if argv is not None else sys.argv[1:])])
    settings = {k: json.loads(v) for k, v in (kv.split("=", 1) for kv in args.set)}
    for c0_factor in args.c0_factor:
        rec = ringing(args.ratio, args.dx, c0_factor, args.twin, settings)
        dips = ", ".join(f"{w}: {m:.3f} ({r:.3f})" for w, (m, r) in rec["dip_model_sgn"].items())
        ms = {k: 1000 * rec[k] for k in ("oscillation_period_s", "acoustic_period_depth_s", "acoustic_period_h_s")}
        print(
            f"a/h = {rec['a_over_h']:g}, δx = {rec['dx']:g} m, c0 = {rec['c0']:.3g} m/s (factor {c0_factor:g}), "
            f"twin {rec['twin']}{''.join(f', {k}={v}' for k, v in settings.items())}: "
            f"arriving a/h {rec['arriving_a_over_h']:.3f}; oscillation RMS "
            f"{rec['oscillation_rms_over_largest']:.3f} of the largest, period {ms['oscillation_period_s']:.0f} ms "
            f"(4d/c0 {ms['acoustic_period_depth_s']:.0f}, 4h/c0 {ms['acoustic_period_h_s']:.0f}; white noise read "
            f"the same way: {'-'.join(f'{1e3 * v:.0f}' for v in rec['white_noise_period_quartiles_s'][::2])} ms); "
            f"dip (SGN's) through {dips}"
        )
        for name, rows in rec["oscillation_by_height"].items():
            cells = ", ".join(f"{1000 * y:.1f} mm {w:.3f} ({st:.3f})" for y, w, st in rows)
            print(f"  {name} reading, oscillation RMS of the largest at (step to step): {cells}")
            by = rec["largest_vs_sgn_by_height"]
            cells = ", ".join(f"{1000 * y:.1f} mm {100 * v:+.1f} %" for y, v in zip(by["heights_m"], by[name]))
            print(f"  {name} reading, largest value against SGN's at the same height: {cells}")
        if args.record:
            with open(args.record, "a") as f:
                f.write(json.dumps({**rec, "provenance": provenance.record(command=command)}) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
