"""Laboratory fit: the incident solitary wave of the USACE composite-beach experiment, case b.

The trace is gauge G4 at x = 14.06 m in the flat part of the flume (still-water depth
d = 0.218 m stated, H/d = 0.264 measured: a = 0.0576 m), from
``../shared/data/composite_beach_incident/case_b_gauge4.csv`` (see that folder's README for
the provenance). The scene is jsph's ``soliton`` flume (a Goring piston at x = 0, a flat bed,
a vertical wall at its end) cut to 17 m: the wall's reflected crest reaches the gauge 3.5 s
after the incident one (its front 2.9 s), past the window (at 15.5 m, session 5, the front
of the reflection came back 1.2 s after the crest, inside it). (a, h, t0) are fitted by
Gauss–Newton with forward-mode Jacobians from the analytic sech² guess, over the incident
crest's window 268.5–271.5 s of the laboratory clock.

Run from the repository root:  python calibration/composite_beach/run.py [DX]
Writes calibration/composite_beach/result.json and fit.png.
"""

import json
import sys
import time
from pathlib import Path

import numpy as np

from jsph import calibrate as cal

HERE = Path(__file__).parent
DATA = HERE.parents[1].parent / "shared" / "data" / "composite_beach_incident" / "case_b_gauge4.csv"
STATED = {"d": 0.218, "H_over_d": 0.264}
GAUGE_X = 14.06  # m from the paddle's rest position
WINDOW = (268.5, 271.5)  # s, laboratory clock: the incident crest only
DX = float(sys.argv[1]) if len(sys.argv) > 1 else STATED["d"] / 8  # the scene's coarsest: 8 over the depth
# c0 = 6 √(g(h + a)) (flow speeds stay below 0.05 c0) and CFL 1.2 keep the run to ~2600 steps
SCENE = {"dx": DX, "length": 17.0, "cfl": 1.2, "c0_factor": 6.0}


def main():
    trace = cal.read_trace(str(DATA))
    guess = cal.analytic_guess(trace.window(*WINDOW), GAUGE_X)
    print(f"analytic guess: a = {guess['a']:.5f} m, h = {guess['h']:.5f} m, t0 = {guess['t0']:.3f} s", flush=True)
    stamps = [time.perf_counter()]

    history = []

    def progress(k, loss, theta):
        stamps.append(time.perf_counter())
        print(
            f"iteration {k}: loss {loss:.4g} m², a = {theta['a']:.5f}, h = {theta['h']:.5f}, t0 = {theta['t0']:.4f}"
            f" ({stamps[-1] - stamps[-2]:.0f} s)",
            flush=True,
        )
        # what is known so far, in case the run is stopped before the fit ends
        history.append({"iteration": k, "loss": loss, **{key: float(v) for key, v in theta.items()}})
        partial = {"status": "in progress", "config": SCENE, "analytic_guess": guess, "iterations_so_far": history}
        partial["iteration_wall_times_s"] = list(np.diff(stamps))
        (HERE / "partial.json").write_text(json.dumps(partial, indent=1))

    res = cal.fit(
        trace,
        "soliton",
        gauge_x=GAUGE_X,
        fit_params=("a", "h", "t0"),
        overrides=SCENE,
        window=WINDOW,
        progress=progress,
        max_iterations=4,
    )
    a_stated = STATED["H_over_d"] * STATED["d"]
    out = {
        "scene": "soliton",
        "config": SCENE,
        "trace": "shared/data/composite_beach_incident/case_b_gauge4.csv",
        "gauge_x": GAUGE_X,
        "window": WINDOW,
        "analytic_guess": guess,
        "stated": {"d": STATED["d"], "a": a_stated},
        **res.to_json(),
        "vs_stated": {"h": res.params["h"] / STATED["d"] - 1.0, "a": res.params["a"] / a_stated - 1.0},
        "iteration_wall_times_s": list(np.diff(stamps)),  # the first includes compiling
    }
    (HERE / "result.json").write_text(json.dumps(out, indent=1))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(res.t, res.eta_measured, "k.", ms=3, label="USACE gauge G4 (case b)")
    ax.plot(res.t, res.eta_fitted, "C0-", label=f"jsph fit a = {res.params['a']:.4f} m, h = {res.params['h']:.4f} m")
    ax.set_xlabel("t (s, laboratory clock)")
    ax.set_ylabel("η (m)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(HERE / "fit.png", dpi=110)
    keys = ("params", "stderr", "rms_residual", "vs_stated", "iterations", "wall_time_s")
    print(json.dumps({k: out[k] for k in keys}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
