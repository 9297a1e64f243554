"""The ``dam-break-wall`` scene's probe P1 against Buchner's (2002) laboratory record, one row per run.

    jsph run dam-break-wall --dx 0.015 --out dbw_40.h5      # H/40; --dx 0.0075 for H/80
    python benchmarks/dam_break_wall.py dbw_40.h5 [dbw_80.h5 ...] [--record FILE.jsonl]

Prints a Markdown table in the laboratory's units (t √(g/H), p / ρgH, H = 0.6 m) of the
landmarks :func:`jsph.validate.dam_break_wall.readings` reads (arrival, first peak, the
plateau's mean and standard deviation over 3.5-5.0, the second peak's time) and the RMS
difference from the record over 2.5-7.3, with the laboratory's own row. ``--record`` appends
one JSON line per run (its readings, the run file's configuration and provenance, this
command's provenance).
"""

import argparse
import json

import numpy as np


def main() -> None:
    from jsph import provenance
    from jsph.io import read_attrs, read_series
    from jsph.validate.dam_break_wall import laboratory, readings, rms_difference

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="HDF5 files of dam-break-wall runs")
    ap.add_argument("--record", help="append one JSON line per run to this file")
    args = ap.parse_args()
    t_lab, p_lab = laboratory()
    lab = readings(t_lab, p_lab)
    keys = list(lab)
    print("| run | δx | " + " | ".join(keys) + " | RMS 2.5-7.3 | wall time (s) |")
    print("|---|---|" + "---|" * (len(keys) + 2))
    print("| Buchner (2002) | - | " + " | ".join(f"{lab[k]:.3f}" for k in keys) + " | - | - |")
    for path in args.runs:
        attrs = read_attrs(path)
        cfg = attrs["config"]
        H, g, rho0 = cfg["H"], cfg["g"], cfg["rho0"]
        probe = read_series(path, "probes")["P1"]
        t = np.asarray(probe["t"]) * np.sqrt(g / H)
        p = np.asarray(probe["p"]) / (rho0 * g * H)
        mine = readings(t, p)
        rms = rms_difference(t, p, t_lab, p_lab)
        wall = float(attrs.get("wall_time_s", float("nan")))
        cells = " | ".join(f"{mine[k]:.3f}" for k in keys)
        print(f"| {path} | H/{H / cfg['dx']:.0f} | {cells} | {rms:.3f} | {wall:.0f} |")
        if args.record:
            line = {
                "run": path,
                "readings": mine,
                "rms": rms,
                "laboratory": lab,
                "config": cfg,
                "run_provenance": attrs.get("provenance"),
                "run_wall_time_s": wall,
                "steps": int(attrs.get("steps", 0)),
                "provenance": provenance.record(),
            }
            with open(args.record, "a") as f:
                f.write(json.dumps(line, default=float) + "\n")


if __name__ == "__main__":
    main()
