"""One Gauss–Newton step of the whole-flume fit, from a record of the gauge and its tangents.

``calibration/diagnostics/paddle_tangent_vs_fd.py`` runs the ``composite-beach`` scene (case b)
once with the tangents of G4's record in the paddle's gain and in h, and central
differences of both: what the fit's first iteration computes, and a check of it. From that
record and the laboratory's G4 trace this script takes the fit's first step without running
anything: the residuals r = η_sim − η_meas over the incident crest's window (268.5–271.5 s,
laboratory clock; the record interpolated linearly to the trace's samples, it holds every
20th step), the Jacobian in the fit's coordinates (log gain, log h), and the Gauss–Newton
step -(JᵀJ)⁻¹Jᵀr; once with the tangents (what the fit would do) and once with the central
differences (what the run's response to a 10⁻³ step is); and both again with t0, the gauge's
clock against the paddle's, free as well (its column -dη_sim/dt, from the record). It writes, beside the record, a
file that ``predict.py`` takes (its ``iterations_so_far`` holds the step's values), so the
run at the stepped values is one command:

    python calibration/composite_beach/gn_step.py RECORD.json
    python calibration/composite_beach/predict.py calibration/composite_beach/gn_step_SUFFIX.json [T_END]

RECORD.json e.g. calibration/diagnostics/paddle_tangent_vs_fd_0.02725_viscosity-True.json,
written as gn_step_0.02725_viscosity-True.json.

The step's predicted RMS residual is the linearised model's; the run says what it is.
"""

import json
import sys
from pathlib import Path

import numpy as np
from lab import CASES

from jsph import calibrate as cal
from jsph import data, provenance, scenes
from jsph import wavemaker as wm
from jsph.config import freeze

HERE = Path(__file__).parent
WINDOW = CASES["b"][1]  # s, laboratory clock: case b's incident crest at G4 (the tangent records' case)
NOT_SCENE_KEYS = ("t_end", "gauge_x", "gain", "h", "step")


def main():
    if len(sys.argv) < 2:
        raise SystemExit("usage: python calibration/composite_beach/gn_step.py RECORD.json")
    record_path = Path(sys.argv[1])
    rec = json.loads(record_path.read_text())
    if rec.get("scene") != "composite-beach":
        raise SystemExit(f"{record_path}: a composite-beach record of paddle_tangent_vs_fd.py is needed")
    config = {k: v for k, v in rec["config"].items() if k not in NOT_SCENE_KEYS}
    stroke_t0 = freeze(scenes.load("composite-beach").schema(), config)["stroke_t0"]  # the run's t = 0, lab clock
    gain, h = rec["config"]["gain"], rec["config"]["h"]
    s = {k: np.asarray(v, float) for k, v in rec["series_every_20_steps"].items()}
    trace = cal.read_trace(str(data.path("composite_beach_incident/case_b_gauge4.csv"))).window(*WINDOW)
    t_run = trace.t - stroke_t0
    r = np.interp(t_run, s["t"], s["eta"]) - trace.eta
    d_t0 = -np.interp(t_run, s["t"], np.gradient(s["eta"], s["t"]))  # ∂η_sim(t - t0)/∂t0 at t0 = 0
    steps = {}
    for name, (d_gain, d_h) in {"tangents": ("jvp_gain", "jvp_h"), "differences": ("fd_gain", "fd_h")}.items():
        if d_h not in s:  # a record made before the script differenced h
            continue
        # columns in the fit's free coordinates: ∂η/∂log gain = gain ∂η/∂gain, ∂η/∂log h = h ∂η/∂h
        J = np.stack([gain * np.interp(t_run, s["t"], s[d_gain]), h * np.interp(t_run, s["t"], s[d_h])], axis=1)
        for free, cols in ((name, J), (f"{name}, t0 free", np.column_stack([J, d_t0]))):
            dz = -np.linalg.solve(cols.T @ cols, cols.T @ r)
            predicted = r + cols @ dz
            steps[free] = {
                "gain": float(gain * np.exp(dz[0])),
                "h": float(h * np.exp(dz[1])),
                **({"t0_shift_s": float(dz[2])} if len(dz) > 2 else {}),
                "predicted_rms_residual_m": float(np.sqrt(np.mean(predicted**2))),
            }
    start = {"gain": gain, "h": h, "rms_residual_m": float(np.sqrt(np.mean(r**2)))}
    arrival = _arrival(rec, trace, stroke_t0, s)
    out = {
        "scene": "composite-beach",
        "case": "b",
        "status": "one linearised Gauss-Newton step (tangents) from the record; not a converged fit",
        "record": str(record_path),
        "config": config,
        "window": WINDOW,
        "start": start,
        "steps": steps,
        "arrival": arrival,
        "iterations_so_far": [{"iteration": 1, **{k: steps["tangents"][k] for k in ("gain", "h")}}],
        "provenance": provenance.record(),
    }
    name = record_path.stem.replace("paddle_tangent_vs_fd", "gn_step")
    (HERE / f"{name}.json").write_text(json.dumps(out, indent=1))
    print(json.dumps({"start": start, "steps": steps, "arrival": arrival}, indent=1))
    return 0


def _arrival(rec, trace, stroke_t0, s) -> dict:
    """When the crest reaches G4 (s, laboratory clock): the model's, the laboratory's, and a
    wave of the measured height leaving the paddle's mid-stroke at c = √(g (h + a))."""
    t_p, x_p = scenes.read_stroke_file(str(data.path("composite_beach_incident/paddle_stroke.csv")), "case_b")
    x_p = x_p - x_p[0]
    top = int(np.argmax(x_p))
    mid = float(np.interp(0.5 * x_p[top], x_p[: top + 1], t_p[: top + 1]))
    a = float(np.max(trace.eta))
    c = float(np.sqrt(wm.G * (rec["config"]["h"] + a)))
    return {
        "model_crest_s": float(s["t"][int(np.argmax(s["eta"]))] + stroke_t0),
        "model_crest_m": float(np.max(s["eta"])),
        "measured_crest_s": float(trace.t[int(np.argmax(trace.eta))]),
        "measured_crest_m": a,
        "paddle_mid_stroke_s": mid,
        "celerity_m_s": c,
        "wave_from_mid_stroke_s": mid + (rec["config"]["gauge_x"] - 0.5 * float(x_p[top])) / c,
    }


if __name__ == "__main__":
    sys.exit(main())
