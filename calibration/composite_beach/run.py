"""Laboratory fit: the incident solitary wave of the USACE composite-beach experiment, case b
(or a, c).

The trace is gauge G4 at x = 14.06 m in the flat part of the flume (still-water depth
d = 0.218 m stated, H/d = 0.264 measured: a = 0.0576 m), from
``jsph/data/composite_beach_incident/case_b_gauge4.csv`` (see that folder's README for
the provenance). (a, h, t0) are fitted by Gauss–Newton with forward-mode Jacobians from the
analytic sech² guess, over the incident crest's window 268.5–271.5 s of the laboratory clock.
Case a (H/d = 0.039) has G4 at 12.64 m and the window 269.5–274.0 s, case c (H/d = 0.696, near
breaking) 14.40 m and 267.6–270.2 s (``lab.py``); the model flume's gauge stays 4 m from the
piston.

The model flume is ``flume.toml`` beside this script: jsph's soliton flume (Goring piston,
flat bed, dx = d/8, c0 = 6 √(g(h + a)), CFL 1.2) with the gauge 4 m from the piston and a
2 m damping zone from 6.5 m to the end wall at 8.5 m. Why not the laboratory's 14.06 m: the forward
tangents of an SPH run at 8 particles over the depth grow exponentially at the free-surface
corners by the walls (docs/calibration.md), so over the 11 s a 14 m
flume needs, ∂η/∂h is noise (in a 17 m flume h never moved). With t0
fitted, the 10.06 m not simulated only shift the clock; the script checks that shift against
the laboratory's recorded paddle motion (``paddle_stroke.csv``): the paddle's mid-stroke time
the fit implies, t0 + (λ + A)/c - (14.06 m - 4 m)/c with Goring's λ, A and c = √(g(h + a))
(eq. 16), against the recorded one.

Run from the repository root:
    python calibration/composite_beach/run.py [DX] [case=a|b|c] [line_search=sequential|batch] [--resume]
Writes calibration/composite_beach/result.json and fit.png (partial.json after each iteration;
``--resume`` starts from partial.json's last iteration and keeps its record); given DX, the
same files named result_DX.json, fit_DX.png, partial_DX.json, so that fits at several δx sit
side by side; case a or c adds ``_case-X`` to each name (result_DX_case-X.json), the batched
line search (:func:`jsph.calibrate.damped_step`) ``_line-search-batch``.
"""

import json
import sys
import time
from pathlib import Path

import numpy as np
from lab import CASES, STATED_D

from jsph import calibrate as cal
from jsph import data, provenance
from jsph import wavemaker as wm

HERE = Path(__file__).parent
DATA_DIR = data.ROOT / "composite_beach_incident"
SETS = dict(a.split("=", 1) for a in sys.argv[1:] if "=" in a)
CASE = SETS.pop("case", "b")
LINE_SEARCH = SETS.pop("line_search", "sequential")
if CASE not in CASES or LINE_SEARCH not in ("sequential", "batch") or SETS:
    raise SystemExit(
        f"case={CASE}, line_search={LINE_SEARCH}, {SETS}: allowed case=a|b|c, line_search=sequential|batch"
    )
DATA = data.path(f"composite_beach_incident/case_{CASE}_gauge4.csv")
STATED = {"d": STATED_D, "H_over_d": {"a": 0.039, "b": 0.264, "c": 0.696}[CASE]}  # Briggs et al. (1996)
LAB_GAUGE_X = CASES[CASE][0]  # m from the laboratory paddle's rest position
MODEL_GAUGE_X = 4.0  # m from the model's piston (flume.toml)
WINDOW = CASES[CASE][1]  # s, laboratory clock: the incident crest only
SCENE_FILE = HERE / "flume.toml"
ARGS = [a for a in sys.argv[1:] if a != "--resume" and "=" not in a]
RESUME = "--resume" in sys.argv[1:]
SCENE = {"dx": float(ARGS[0])} if ARGS else {}  # flume.toml's own values otherwise
SUFFIX = (f"_{ARGS[0]}" if ARGS else "") + ("" if CASE == "b" else f"_case-{CASE}")  # the output files' names
SUFFIX += "" if LINE_SEARCH == "sequential" else f"_line-search-{LINE_SEARCH}"
MAX_ITERATIONS = 8


def recorded_mid_stroke() -> float:
    """Laboratory time (s) at which the case's paddle had moved half its stroke."""
    d = np.genfromtxt(DATA_DIR / "paddle_stroke.csv", delimiter=",", names=True)
    x = d[f"case_{CASE}"] - d[f"case_{CASE}"][0]
    k = int(np.argmax(x >= 0.5 * x.max()))
    return float(np.interp(0.5 * x.max(), x[k - 1 : k + 1], d["t"][k - 1 : k + 1]))


def celerity_check(p: dict) -> dict:
    """The paddle's mid-stroke time (s, laboratory clock), recorded and implied by the fitted
    (a, h, t0), and the speed (m/s) at which the laboratory's wave must have covered the
    (case b) 10.06 m the model leaves out for the fitted t0 to hold, against eqs. 16 and 15. The
    model's piston is at mid-stroke at t0 + (λ + A)/c (Goring's λ, A; c = √(g(h + a)))."""
    _, lam, c, amp = (float(v) for v in wm.goring_constants(p["a"], p["h"]))
    stretch = LAB_GAUGE_X - MODEL_GAUGE_X
    model_mid_stroke = p["t0"] + (lam + amp) / c
    recorded = recorded_mid_stroke()
    return {
        "paddle_mid_stroke_recorded_s": recorded,
        "paddle_mid_stroke_implied_s": model_mid_stroke - stretch / c,  # that far behind at c
        "unsimulated_stretch_m": stretch,
        "implied_celerity_m_s": stretch / (model_mid_stroke - recorded),
        "celerity_eq16_m_s": c,
        "celerity_eq15_m_s": float(wm.solitary_celerity_higher(p["a"], p["h"])),
    }


def main():
    trace = cal.read_trace(str(DATA))
    guess = cal.analytic_guess(trace.window(*WINDOW), MODEL_GAUGE_X)
    print(f"analytic guess: a = {guess['a']:.5f} m, h = {guess['h']:.5f} m, t0 = {guess['t0']:.3f} s", flush=True)
    stamps = [time.perf_counter()]
    # case a's crest (8 mm, 0.4 δx at d/10) is too low and long for its duration to give the
    # depth (the guess's h = 0.174 m): it starts from the stated depth, a and t0 from the guess
    history, earlier_times, init = [], [], ({"h": STATED_D} if CASE == "a" else None)
    if RESUME:  # a fit stopped by hand: go on from its last iteration
        earlier = json.loads((HERE / f"partial{SUFFIX}.json").read_text())
        history, earlier_times = earlier["iterations_so_far"], earlier["iteration_wall_times_s"]
        init = {k: history[-1][k] for k in ("a", "h", "t0")}
        print(f"resuming after iteration {len(history)}: {init}", flush=True)
    done = len(history)

    def progress(k, loss, theta):
        k += done
        stamps.append(time.perf_counter())
        print(
            f"iteration {k}: loss {loss:.4g} m², a = {theta['a']:.5f}, h = {theta['h']:.5f}, t0 = {theta['t0']:.4f}"
            f" ({stamps[-1] - stamps[-2]:.0f} s)",
            flush=True,
        )
        # what is known so far, in case the run is stopped before the fit ends
        history.append({"iteration": k, "loss": loss, **{key: float(v) for key, v in theta.items()}})
        partial = {"status": "in progress", "scene": str(SCENE_FILE.name), "config": SCENE, "analytic_guess": guess}
        partial["iterations_so_far"] = history
        partial["iteration_wall_times_s"] = earlier_times + list(np.diff(stamps))
        (HERE / f"partial{SUFFIX}.json").write_text(json.dumps(partial, indent=1))

    res = cal.fit(
        trace,
        str(SCENE_FILE),
        gauge_x=MODEL_GAUGE_X,
        init=init,
        fit_params=("a", "h", "t0"),
        overrides=SCENE,
        window=WINDOW,
        progress=progress,
        max_iterations=MAX_ITERATIONS - done,
        line_search=LINE_SEARCH,
    )
    a_stated = STATED["H_over_d"] * STATED["d"]
    out = {
        "scene": "calibration/composite_beach/flume.toml",
        "case": CASE,
        "config": SCENE,
        "trace": f"jsph/data/composite_beach_incident/case_{CASE}_gauge4.csv",
        "gauge_x": MODEL_GAUGE_X,
        "lab_gauge_x": LAB_GAUGE_X,
        "window": WINDOW,
        "analytic_guess": guess,
        "stated": {"d": STATED["d"], "a": a_stated},
        **res.to_json(),
        "vs_stated": {"h": res.params["h"] / STATED["d"] - 1.0, "a": res.params["a"] / a_stated - 1.0},
        "celerity_check": celerity_check(res.params),
        "iteration_wall_times_s": earlier_times + list(np.diff(stamps)),  # the first includes compiling
        "provenance": provenance.record(),
    }
    if RESUME:  # loss_history, iterations and wall_time_s above are the resumed run's own
        out["resumed_after"] = {"iterations": history[:done], "wall_time_s": float(sum(earlier_times))}
        out["iterations_in_all"] = done + res.iterations
        out["wall_time_s_in_all"] = float(sum(earlier_times)) + res.wall_time_s
    (HERE / f"result{SUFFIX}.json").write_text(json.dumps(out, indent=1))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(res.t, res.eta_measured, "k.", ms=3, label=f"USACE gauge G4 (case {CASE})")
    ax.plot(res.t, res.eta_fitted, "C0-", label=f"jsph fit a = {res.params['a']:.4f} m, h = {res.params['h']:.4f} m")
    ax.set_xlabel("t (s, laboratory clock)")
    ax.set_ylabel("η (m)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(HERE / f"fit{SUFFIX}.png", dpi=110)
    keys = ("params", "stderr", "rms_residual", "vs_stated", "celerity_check", "iterations", "wall_time_s")
    print(json.dumps({k: out[k] for k in keys}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
