"""The paper's workflow in its impact flume, as a twin experiment: fit the solitary wave's
(a, h) to the gauge at 2.8 m, then run the impact with the fitted wave.

The trace is made by jsph's runner in the impact flume (beach 1:14.85, vertical wall, the
whole 14.5 m) at the paper's a = 0.0864 m, h = 0.713 m, at δx ``TRACE_DX`` (default the fit's
δx), sampled every 10 steps, with noise of 2 % of a. The fit starts 10 % off in a and 2 % off
in h, runs the same flume (built at the start, its c0 and δt the start's) to the window's end
and fits a and h by Gauss–Newton with forward-mode tangents; t0 is held at 0 (the trace is
on the model's clock); then builds the flume again at the fitted values and fits on, twice
(``REBUILDS``). The impact is then run to 12 s with the fitted (a, h) and its probes
read as the paper reads them (:func:`jsph.analysis.impact_pressure`).

Run from the repository root:

    python calibration/impact_twin/run.py [DX] [--trace-dx TRACE_DX]

Writes calibration/impact_twin/result_DX[_from_TRACE_DX].json.
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from jsph import analysis, provenance, runner, scenes
from jsph import calibrate as cal

HERE = Path(__file__).parent
TRUTH = {"a": 0.0864, "h": 0.713}
START = {"a": 0.0778, "h": 0.699}  # 10 % off in a, 2 % off in h
GAUGE_X, WINDOW, NOISE = 2.8, (3.0, 5.5), 0.02  # m, s (the crest passes 2.8 m at 4.2 s), fraction of a
# the flume built again at the fitted values twice: fitted in the flume built at the start
# (c0, δt and lattice the start's), a and h came out 1.3 and 1.2 % high at 0.08 m
REBUILDS = 2


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dx", nargs="?", type=float, default=0.08, help="the fit's and the impact's δx (m)")
    ap.add_argument("--trace-dx", type=float, default=None, help="the trace's δx (m; default the fit's)")
    args = ap.parse_args(argv)
    trace_dx = args.trace_dx or args.dx
    scene = {"dx": args.dx, "cfl": 1.0}
    t0 = time.perf_counter()
    made = runner.run(
        scenes.build(
            "impact",
            {"dx": trace_dx, "cfl": 1.0, **TRUTH, "gauges": [GAUGE_X], "t_end": WINDOW[1], "snapshot_every": WINDOW[1]},
        )
    )
    keep = slice(None, None, 10)
    t = np.asarray(made.observables["t"])[keep]
    eta = np.asarray(made.observables["eta"][:, 0])[keep]
    noisy = eta + np.random.default_rng(2026).normal(0.0, NOISE * TRUTH["a"], eta.shape)
    trace_s = time.perf_counter() - t0

    stamps = [time.perf_counter()]

    def progress(k, loss, theta):
        stamps.append(time.perf_counter())
        print(f"iteration {k}: loss {loss:.4g} m², a = {theta['a']:.5f}, h = {theta['h']:.5f}", flush=True)

    res = cal.fit(
        cal.Trace(t, noisy, f"impact at dx = {trace_dx} m, gauge {GAUGE_X} m"),
        "impact",
        gauge_x=GAUGE_X,
        init=START,
        fit_params=("a", "h"),
        overrides=scene,
        window=WINDOW,
        progress=progress,
        max_iterations=6,
        rebuilds=REBUILDS,
    )
    fitted = {k: res.params[k] for k in TRUTH}
    t1 = time.perf_counter()
    impact_setup = scenes.build("impact", {**scene, **fitted, "t_end": 12.0, "snapshot_every": 12.0})
    impact = runner.run(impact_setup)
    probes = {}
    for k, y in enumerate(impact_setup.config.probes):
        record = np.asarray(impact.observables["probes"][:, k])
        read = analysis.impact_pressure(np.asarray(impact.observables["t"]), record)
        probes[f"P{k + 1} ({1000 * y:.0f} mm)"] = {key: v for key, v in read.items() if np.isscalar(v)}
    crest_t, crest = analysis.crest(t, eta)
    out = {
        "scene": "impact",
        "config": scene,
        "trace_dx": trace_dx,
        "gauge_x": GAUGE_X,
        "window_s": WINDOW,
        "truth": TRUTH,
        "start": START,
        "noise_m": NOISE * TRUTH["a"],
        "trace_crest_m": crest,
        "trace_crest_t_s": crest_t,
        "trace_wall_time_s": trace_s,
        **res.to_json(),
        "error_vs_truth": {k: fitted[k] / TRUTH[k] - 1.0 for k in TRUTH},
        "iteration_wall_times_s": list(np.diff(stamps)),  # the first includes compiling
        "impact": {"status": impact.status, "wall_time_s": time.perf_counter() - t1, "probes": probes},
        "provenance": provenance.record(),
    }
    name = f"result_{args.dx:g}" + ("" if trace_dx == args.dx else f"_from_{trace_dx:g}") + ".json"
    (HERE / name).write_text(json.dumps(out, indent=1, default=float))
    print(json.dumps({k: out[k] for k in ("params", "stderr", "error_vs_truth", "iterations", "wall_time_s")}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
