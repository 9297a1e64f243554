"""The composite-beach flume at full length against the laboratory's incident gauge G4.

    jsph run composite-beach --out composite.h5 --plot
    python benchmarks/composite_beach_g4.py composite.h5 [--json benchmarks/results/composite_beach.jsonl]

The run (the USACE flume of Briggs et al. 1996, 23.23 m, the paddle driven by its recorded
motion of case b from the laboratory's t = 258 s) records G1 at the laboratory's G4, x =
14.06 m. Prints, against `jsph/data/composite_beach_incident/case_b_gauge4.csv` (the run's
t + stroke_t0 on the laboratory's clock, the record interpolated to the trace's 20 Hz): the
incident crest's height and time, the RMS difference over the incident wave (where either
trace is above 5 % of the measured crest, until the measured one falls below it) and over the
whole overlap, and over the incident wave once the model's record is shifted in time and
scaled at best (the error of its wave's shape, which no clock offset or gain removes).
Appends the figures, with the run file's provenance, to ``--json``.
"""

import argparse
import json
import os

import h5py
import numpy as np

from jsph import analysis, provenance
from jsph.data import path as data_path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--gauge", default="G1", help="the run's gauge at G4 (default G1, x = 14.06 m)")
    ap.add_argument("--json", help="append the record to this JSONL file")
    args = ap.parse_args()
    with h5py.File(args.run, "r") as f:
        cfg = json.loads(f.attrs["config"])
        g = f[f"gauges/{args.gauge}"]
        t_run, eta_run, x_gauge = g["t"][()], g["eta"][()], float(g.attrs["x"])
        made = json.loads(f.attrs["provenance"])
        run_attrs = {
            k: f.attrs[k].item() if hasattr(f.attrs[k], "item") else f.attrs[k]
            for k in ("status", "wall_time_s", "steps")
            if k in f.attrs
        }
    column = cfg["stroke_column"]
    lab = np.genfromtxt(data_path(f"composite_beach_incident/{column}_gauge4.csv"), delimiter=",", names=True)
    t_lab, eta_lab = lab["t"] - float(cfg["stroke_t0"]), lab["eta"]
    inside = (t_lab >= t_run[0]) & (t_lab <= t_run[-1])
    t, measured = t_lab[inside], eta_lab[inside]
    model = np.interp(t, t_run, eta_run)
    i_lab, i_run = int(np.argmax(measured)), int(np.argmax(model))
    crest = float(measured[i_lab])
    # the incident wave: from where either trace first passes 5 % of the crest to where the
    # measured one falls below it after its crest (the reflection comes later)
    above = np.flatnonzero((measured > 0.05 * crest) | (model > 0.05 * crest))
    start = above[0]
    after = np.flatnonzero(measured[i_lab:] < 0.05 * crest)
    end = i_lab + (after[0] if len(after) else len(measured) - i_lab - 1)
    incident = slice(start, end + 1)
    rms_incident = float(np.sqrt(np.mean((model[incident] - measured[incident]) ** 2)))
    rms_all = float(np.sqrt(np.mean((model - measured) ** 2)))
    shape = analysis.shape_error(t[incident], measured[incident], t_run, eta_run)
    fit_run = analysis.sech2_fit(t_run, eta_run, float(cfg["h"]), before=float(t[end]))
    fit_lab = analysis.sech2_fit(t, measured, float(cfg["h"]), before=float(t[end]))
    record = {
        "run": os.path.basename(args.run),
        "gauge_x_m": x_gauge,
        "dx_m": float(cfg["dx"]),
        "h_m": float(cfg["h"]),
        "case": column,
        "crest_measured_m": crest,
        "crest_model_m": float(model[i_run]),
        "crest_model_sech2_m": float(fit_run[0]),
        "crest_measured_sech2_m": float(fit_lab[0]),
        "crest_time_measured_s": float(t[i_lab]),
        "crest_time_model_s": float(t[i_run]),
        "rms_incident_m": rms_incident,
        "rms_overlap_m": rms_all,
        **shape,
        "overlap_s": [float(t[0]), float(t[-1])],
        "incident_s": [float(t[start]), float(t[end])],
        "run_file": run_attrs,
        "run_provenance": made,
        "provenance": provenance.record(),
    }
    print(f"{args.run}: {column} at x = {x_gauge:g} m, dx = {cfg['dx']:g} m; t on the run's clock")
    print(
        f"  incident crest: measured {crest * 1e3:.1f} mm at {t[i_lab]:.2f} s, "
        f"model {model[i_run] * 1e3:.1f} mm ({model[i_run] / crest - 1:+.1%}) at {t[i_run]:.2f} s "
        f"({t[i_run] - t[i_lab]:+.2f} s); sech² fits {fit_lab[0] * 1e3:.1f} and {fit_run[0] * 1e3:.1f} mm"
    )
    print(
        f"  RMS difference: {rms_incident * 1e3:.2f} mm over the incident wave ({t[start]:.2f}-{t[end]:.2f} s), "
        f"{rms_all * 1e3:.2f} mm over the overlap ({t[0]:.2f}-{t[-1]:.2f} s)"
    )
    print(
        f"  the model's shape: {shape['rms_incident_best_m'] * 1e3:.2f} mm over the incident wave when shifted by "
        f"{shape['best_shift_s']:+.3f} s and scaled by {shape['best_scale']:.3f} (the best of both)"
    )
    if args.json:
        with open(args.json, "a") as fh:
            fh.write(json.dumps(record) + "\n")


if __name__ == "__main__":
    main()
