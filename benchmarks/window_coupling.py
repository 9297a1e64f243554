"""How well a nested window reproduces the whole flume near the wall.

    python benchmarks/window_coupling.py --full full.h5 --window window.h5 [--gauge 13.5] \\
        [--record benchmarks/results/window_coupling.jsonl]

``full.h5`` is a run of the whole flume, ``window.h5`` a window of it (``jsph run SCENE --set
window_start=X --coarse COARSE.h5``; COARSE may be ``full.h5`` itself, or a coarser run). On
the full run's clock (the window's times shifted by its ``window_t0``) it prints, at the
gauge nearest ``--gauge`` (m) in both files, the crest height's relative difference and the
crest time's difference in the window's time steps, and for each wall probe the impact's
pressure impulse over 50 ms and first peak (:func:`jsph.analysis.impact_pressure`) with
their relative differences. The issue's acceptance at one δx: crest within 1 %, arrival
within 2 δt, impulse within 5 %.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np


def gauge(path: str, x: float, shift: float) -> tuple[float, np.ndarray, np.ndarray]:
    from jsph.io import read_series

    gauges = read_series(path, "gauges")
    name = min(gauges, key=lambda k: abs(gauges[k]["attrs"]["x"] - x))
    g = gauges[name]
    return float(g["attrs"]["x"]), g["t"] + shift, g["eta"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--full", required=True, help="the whole flume's run file")
    parser.add_argument("--window", required=True, help="the window's run file")
    parser.add_argument("--gauge", type=float, default=13.5, help="a gauge near the wall in both runs (m)")
    parser.add_argument("--record", help="append the comparison, with provenance, to this JSONL file")
    args = parser.parse_args(argv)

    from jsph import analysis
    from jsph.io import read_attrs, read_series

    fa, wa = read_attrs(args.full), read_attrs(args.window)
    shift = float(wa["config"].get("window_t0") or 0.0)
    dt = float(wa["dt"])
    xf, tf, ef = gauge(args.full, args.gauge, 0.0)
    xw, tw, ew = gauge(args.window, args.gauge, shift)
    if abs(xf - xw) > 1e-9:
        raise SystemExit(f"--gauge {args.gauge}: the runs' nearest gauges differ ({xf} and {xw} m)")
    (tcf, cf), (tcw, cw) = analysis.crest(tf, ef), analysis.crest(tw, ew)
    rec = {
        "full": args.full,
        "window": args.window,
        "full_dx": float(fa["dx"]),
        "window_dx": float(wa["dx"]),
        "coarse_dx": float(wa["coarse_dx"]) if "coarse_dx" in wa else None,
        "window_valid_until_s": float(wa["window_valid_until_s"]) if "window_valid_until_s" in wa else None,
        "window_start": wa["config"].get("window_start"),
        "window_t0": shift,
        "gauge_x": xf,
        "crest_full_m": cf,
        "crest_window_m": cw,
        "crest_difference": cw / cf - 1.0,
        "arrival_difference_steps": (tcw - tcf) / dt,
        "probes": [],
    }
    print(
        f"gauge at {xf:g} m: crest {cf:.5f} m (full) and {cw:.5f} m (window), {100 * rec['crest_difference']:+.2f} %; "
        f"crest time {tcf:.4f} and {tcw:.4f} s, {rec['arrival_difference_steps']:+.1f} δt"
    )
    pf, pw = read_series(args.full, "probes"), read_series(args.window, "probes")
    for name in sorted(set(pf) & set(pw)):
        rf = analysis.impact_pressure(pf[name]["t"], pf[name]["p"])
        rw = analysis.impact_pressure(pw[name]["t"] + shift, pw[name]["p"])
        row = {
            "probe": name,
            "y": float(pf[name]["attrs"]["y"]),
            **{f"{k}_full": float(rf[k]) for k in ("t_impact", "first_peak", "impulse")},
            **{f"{k}_window": float(rw[k]) for k in ("t_impact", "first_peak", "impulse")},
        }
        row["impulse_difference"] = row["impulse_window"] / row["impulse_full"] - 1.0
        row["t_impact_difference_steps"] = (row["t_impact_window"] - row["t_impact_full"]) / dt
        row["first_peak_difference"] = row["first_peak_window"] / row["first_peak_full"] - 1.0
        rec["probes"].append(row)
        print(
            f"{name} ({1000 * row['y']:.0f} mm): impact at {row['t_impact_full']:.4f} / "
            f"{row['t_impact_window']:.4f} s ({row['t_impact_difference_steps']:+.1f} δt); "
            f"impulse {row['impulse_full']:.1f} / {row['impulse_window']:.1f} Pa s "
            f"({100 * row['impulse_difference']:+.1f} %); "
            f"first peak {row['first_peak_full'] / 100:.1f} / {row['first_peak_window'] / 100:.1f} mbar "
            f"({100 * row['first_peak_difference']:+.1f} %)"
        )
    if args.record:
        from jsph.cli import write_records

        write_records(args.record, [rec])
        print(f"appended to {args.record}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
