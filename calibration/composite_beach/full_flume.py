"""Laboratory fit in the laboratory's whole flume: the USACE composite beach, gauge G4.

The scene is the shipped ``composite-beach``: the laboratory's 23.23 m flume, its paddle at
x = 0 driven by the recorded motion of the case (``paddle_stroke.csv``, the run's t = 0 at
the laboratory's 258 s), the flat bed to the 1:53 / 1:150 / 1:13 slopes and the wall; the
gauge at G4's true position for the case (case a: 12.64 m, b: 14.06 m, c: 14.40 m from the
paddle). No model flume, no t0 to absorb the distance: paddle and gauge share the
laboratory's clock. Fitted, by Gauss–Newton with forward-mode Jacobians, over the incident
crest's window (case b: 268.5–271.5 s; a: 269.5–274.0 s; c: 267.6–270.2 s — each the span
where the record is above 5 % of its crest, widened by about 0.8 s on either side):

- ``gain``, the factor on the recorded stroke (the stroke the water felt; at a δx the CPU
  affords it also carries the SPH crest's loss over 14 m, the model's error), from 1;
- ``h``, the still water depth (stated: 0.218 m), from the stated depth.

Run from the repository root:
    python calibration/composite_beach/full_flume.py [DX] [case=a|b|c] [fit=gain,h,t0] [KEY=VALUE ...] [--resume]
(default DX = d/8 = 0.02725 m, case b, fit gain,h; KEY=VALUE scene keys as ``--set`` takes
them, e.g. ``viscosity=true``). Writes
calibration/composite_beach/full_flume_DX[_case-X][_fit-...][_KEY-VALUE...].json
(``partial`` after each iteration, the result at the end) and its figure (.png); case b's
name carries no case. ``--resume`` starts from the last iteration of that file (a fit of
the whole flume at d/8 takes about half an hour an iteration on 2 cores, so it may span
several runs), its loss evaluated again in the flume built there, and keeps its record.
"""

import json
import sys
import time
from pathlib import Path

import numpy as np
from lab import CASES, STATED_D

from jsph import calibrate as cal
from jsph import data, provenance
from jsph.config import parse_assignment

HERE = Path(__file__).parent
RESUME = "--resume" in sys.argv[1:]
_numbers = [a for a in sys.argv[1:] if "=" not in a and a != "--resume"]
DX = float(_numbers[0]) if _numbers else STATED_D / 8
SETS = dict(parse_assignment(a) for a in sys.argv[1:] if "=" in a)
CASE = str(SETS.pop("case", "b"))
_FIT_NAME = "" if "fit" not in SETS else f"_fit-{SETS['fit'].replace(',', '-')}"
if CASE not in CASES:
    raise SystemExit(f"case={CASE}: allowed a, b, c")
GAUGE_X, WINDOW = CASES[CASE]
DATA = data.path(f"composite_beach_incident/case_{CASE}_gauge4.csv")
MAX_ITERATIONS = 4
FIT = tuple(str(SETS.pop("fit", "gain,h")).split(","))
NAME = f"full_flume_{DX:g}" + ("" if CASE == "b" else f"_case-{CASE}") + _FIT_NAME
NAME += "".join(f"_{k}-{v}" for k, v in SETS.items())
OVERRIDES = {"dx": DX, "stroke_column": f"case_{CASE}", **SETS}


def main():
    trace = cal.read_trace(str(DATA))
    out_path = HERE / f"{NAME}.json"
    record = {
        "scene": "composite-beach",
        "case": CASE,
        "config": OVERRIDES,
        "trace": f"jsph/data/composite_beach_incident/case_{CASE}_gauge4.csv",
        "gauge_x": GAUGE_X,
        "window": WINDOW,
        "fit": FIT,
        "stated": {"h": STATED_D},
        "iterations_so_far": [],
        "iteration_wall_times_s": [],
    }
    init = {"gain": 1.0, "h": STATED_D}
    earlier = []  # wall times of the iterations of earlier runs (s)
    if RESUME:
        if not out_path.is_file():
            raise SystemExit(f"--resume: {out_path} does not exist")
        kept = json.loads(out_path.read_text())
        if kept.get("status") == "done" or not kept.get("iterations_so_far"):
            raise SystemExit(f"--resume: {out_path} is {kept.get('status')!r} with no iteration to go on from")
        record["iterations_so_far"] = kept["iterations_so_far"]
        earlier = list(kept["iteration_wall_times_s"])
        record["resumed_after"] = [*kept.get("resumed_after", []), len(kept["iterations_so_far"])]
        init = {n: kept["iterations_so_far"][-1][n] for n in FIT}
    done = len(record["iterations_so_far"])
    stamps = [time.perf_counter()]

    def progress(k, loss, theta):
        stamps.append(time.perf_counter())
        print(f"iteration {done + k}: loss {loss:.4g} m², {theta} ({stamps[-1] - stamps[-2]:.0f} s)", flush=True)
        entry = {"iteration": done + k, "loss": loss, **{n: float(theta[n]) for n in FIT}}
        record["iterations_so_far"].append(entry)
        record["iteration_wall_times_s"] = earlier + list(np.diff(stamps))  # each run's first includes compiling
        partial = {**record, "status": "in progress", "provenance": provenance.record()}
        out_path.write_text(json.dumps(partial, indent=1))

    res = cal.fit(
        trace,
        "composite-beach",
        gauge_x=GAUGE_X,
        init=init,
        fit_params=FIT,
        overrides=OVERRIDES,
        window=WINDOW,
        progress=progress,
        max_iterations=MAX_ITERATIONS,
    )
    peak = int(np.argmax(res.eta_measured))
    record.update(
        status="done",
        **res.to_json(),
        h_vs_stated=res.params["h"] / STATED_D - 1.0,
        crest={
            "measured_m": float(res.eta_measured[peak]),
            "measured_t_s": float(res.t[peak]),
            "fitted_m": float(np.max(res.eta_fitted)),
            "fitted_t_s": float(res.t[int(np.argmax(res.eta_fitted))]),
        },
        provenance=provenance.record(),
    )
    out_path.write_text(json.dumps(record, indent=1))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(res.t, res.eta_measured, "k.", ms=3, label=f"USACE gauge G4 (case {CASE})")
    label = f"jsph, whole flume, dx = {DX:g} m: gain {res.params['gain']:.4f}, h = {res.params['h']:.4f} m"
    ax.plot(res.t, res.eta_fitted, "C0-", label=label)
    ax.set_xlabel("t (s, laboratory clock)")
    ax.set_ylabel("η (m)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(HERE / f"{NAME}.png", dpi=110)
    keys = ("params", "stderr", "stderr_correlated", "rms_residual", "h_vs_stated", "crest", "iterations")
    print(json.dumps({k: record[k] for k in keys}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
