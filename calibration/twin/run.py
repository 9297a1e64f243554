"""Twin experiment: a trace made by jsph at known (a, h), noise added, fitted back.

Run from the repository root:  python calibration/twin/run.py
Writes calibration/twin/trace.csv (the noisy trace) and calibration/twin/result.json.
"""

import json
import sys
import time
from pathlib import Path

import numpy as np

from jsph import calibrate as cal
from jsph import provenance, runner, scenes

HERE = Path(__file__).parent
TRUTH = {"a": 0.03, "h": 0.1}
START = {"a": 0.033, "h": 0.097}  # 10 % off in a, 3 % off in h
SCENE = {"dx": 0.012, "length": 2.0, "cfl": 1.0}
GAUGE_X, T_END, NOISE = 1.0, 2.0, 0.02  # m, s, fraction of a


def main():
    t0 = time.perf_counter()
    setup = scenes.build("soliton", {**SCENE, **TRUTH, "gauges": [GAUGE_X], "probes": [], "t_end": T_END})
    truth = runner.run(setup)
    t = np.asarray(truth.observables["t"])
    eta = np.asarray(truth.observables["eta"][:, 0])
    keep = slice(None, None, 10)  # a gauge sampled every 10 steps
    rng = np.random.default_rng(2026)
    noisy = eta[keep] + rng.normal(0.0, NOISE * TRUTH["a"], eta[keep].shape)
    np.savetxt(HERE / "trace.csv", np.stack([t[keep], noisy], 1), delimiter=",", header="t,eta", comments="")
    made = time.perf_counter() - t0
    trace = cal.read_trace(str(HERE / "trace.csv"))

    stamps = [time.perf_counter()]

    def progress(k, loss, theta):
        stamps.append(time.perf_counter())
        print(f"iteration {k}: loss {loss:.4g} m², a = {theta['a']:.5f}, h = {theta['h']:.5f}", flush=True)

    res = cal.fit(trace, "soliton", gauge_x=GAUGE_X, init=START, overrides=SCENE, progress=progress, max_iterations=8)
    out = {
        "scene": "soliton",
        "config": SCENE,
        "gauge_x": GAUGE_X,
        "truth": TRUTH,
        "start": START,
        "noise_m": NOISE * TRUTH["a"],
        "trace_wall_time_s": made,
        **res.to_json(),
        "error_vs_truth": {k: res.params[k] / TRUTH[k] - 1.0 for k in TRUTH},
        "iteration_wall_times_s": list(np.diff(stamps)),  # the first includes compiling
        "provenance": provenance.record(),
    }
    (HERE / "result.json").write_text(json.dumps(out, indent=1))
    print(json.dumps({k: out[k] for k in ("params", "stderr", "error_vs_truth", "iterations", "wall_time_s")}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
