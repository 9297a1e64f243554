"""Writes the scene notebooks (run once after editing; the .ipynb files are committed).

Every notebook reads ``JSPH_NOTEBOOK_SIZE``: ``laptop`` (default, minutes on 2 cores) or
``tiny`` (seconds: what the test suite executes).
"""

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

SETUP = """import os
import time

import matplotlib.pyplot as plt
import numpy as np

from jsph import analysis, runner, scenes
from jsph.io import read_series, read_snapshots

SIZE = os.environ.get("JSPH_NOTEBOOK_SIZE", "laptop")
assert SIZE in ("laptop", "tiny"), f"JSPH_NOTEBOOK_SIZE={SIZE!r}: allowed laptop, tiny"
"""

RUN = """setup = scenes.build(SCENE, CONFIG[SIZE])
print(f"{setup.model.n_fluid} particles, {setup.model.n_ghosts} ghosts, dx = {setup.dx} m, dt = {setup.dt:.3g} s")
t0 = time.perf_counter()
result = runner.run(setup, out=OUT)
print(f"{result.status}: {result.steps} steps to t = {result.t:.2f} s in {time.perf_counter() - t0:.0f} s")
"""

SNAPSHOTS = """snaps = read_snapshots(OUT)
picks = [snaps[k] for k in np.linspace(0, len(snaps) - 1, min(4, len(snaps))).astype(int)]
fig, axes = plt.subplots(len(picks), 1, figsize=(10, 1.8 * len(picks)), sharex=True, squeeze=False)
for ax, s in zip(axes[:, 0], picks):
    sc = ax.scatter(s["x"][:, 0], s["x"][:, 1], c=s["p"], s=2, cmap="viridis")
    ax.set_title(f"t = {s['t']:.2f} s", fontsize=9)
    ax.set_aspect("equal")
fig.colorbar(sc, ax=axes[:, 0], label="p (Pa)")
axes[-1, 0].set_xlabel("x (m)")
plt.show()
"""


def notebook(title, intro, scene, out, config, analysis_cells):
    cells = [
        new_markdown_cell(f"# {title}\n\n{intro}\n\nSet `JSPH_NOTEBOOK_SIZE=tiny` for a seconds-long smoke run."),
        new_code_cell(SETUP),
        new_code_cell(f"SCENE, OUT = {scene!r}, {out!r}\nCONFIG = {config!r}"),
        new_code_cell(RUN),
        new_markdown_cell("## The free surface"),
        new_code_cell(SNAPSHOTS),
    ]
    for md, code in analysis_cells:
        cells += [new_markdown_cell(md), new_code_cell(code)]
    nb = new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    return nb


REGULAR = notebook(
    "Regular waves (Lu et al. 2021, sec. 3.1)",
    "A piston wave maker at f = 1.25 Hz in a 3 m flume of depth H = 0.3 m, absorbed by a damping "
    "zone over the last wavelength. The wavelength from the gauges is compared with linear "
    "dispersion, and the space–time diagram of η is the paper's Figure 3.",
    "regular-waves",
    "regular-waves.h5",
    {
        "laptop": {"dx": 0.02, "t_end": 8.0, "cfl": 1.0, "snapshot_every": 0.5, "gauges": [0.3, 0.5, 0.7, 0.9, 1.1, 1.3, 1.5]},
        "tiny": {"dx": 0.0375, "t_end": 0.3, "cfl": 1.0, "snapshot_every": 0.1, "gauges": [0.3, 0.6, 0.9]},
    },
    [
        (
            "## Gauges and the space–time diagram",
            """g = read_series(OUT, "gauges")
names = sorted(g, key=lambda k: g[k]["attrs"]["x"])
xs = np.array([g[k]["attrs"]["x"] for k in names])
t = g[names[0]]["t"]
eta = np.stack([g[k]["eta"] for k in names], axis=1)
fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4))
for k, name in enumerate(names):
    a1.plot(t, eta[:, k] + 0.02 * k, lw=0.8, label=f"x = {xs[k]} m")
a1.set_xlabel("t (s)"); a1.set_ylabel("η (m), offset 2 cm per gauge"); a1.legend(fontsize=7)
pc = a2.pcolormesh(xs, t, eta, shading="nearest", cmap="RdBu_r")
a2.set_xlabel("x (m)"); a2.set_ylabel("t (s)"); fig.colorbar(pc, ax=a2, label="η (m)")
plt.show()""",
        ),
        (
            "## Wavelength against linear dispersion",
            """f = setup.config["f"]
window = t > t[-1] - 2.0 / f
amp, phase = zip(*(analysis.harmonic_fit(t[window], eta[window, k], f) for k in range(len(xs))))
L_linear = float(wm.linear_wavelength(1.0 / f, setup.config["h"], setup.config["g"]))
if SIZE == "laptop":
    L = analysis.wavelength(xs, np.array(phase))
    print(f"wavelength {L:.3f} m from the gauges, linear theory {L_linear:.3f} m ({100 * (L / L_linear - 1):+.1f} %)")
    print("amplitudes (m):", np.round(amp, 4))
else:
    print(f"tiny run: too short for a wavelength (linear theory {L_linear:.3f} m)")""",
        ),
    ],
)
REGULAR.cells[1].source += "from jsph import wavemaker as wm\n"

SOLITON = notebook(
    "Soliton propagation and rebound (Lu et al. 2021, sec. 3.2)",
    "A Goring solitary wave a = 0.025 m on h = 0.1 m runs down a 5 m flume and rebounds from its "
    "end wall. The crest amplitude along the flume, the celerity against eq. 16 and the run-up "
    "against the second-order result R/h = 2(a/h) + ½(a/h)² are read off the records.",
    "soliton",
    "soliton.h5",
    {
        "laptop": {"dx": 0.0125, "t_end": 7.0, "cfl": 1.0, "snapshot_every": 0.5, "gauges": [1.0, 2.0, 3.0, 4.0, 4.99]},
        "tiny": {"dx": 0.0125, "length": 1.0, "t_end": 0.2, "cfl": 1.0, "snapshot_every": 0.1, "gauges": [0.5, 0.99]},
    },
    [
        (
            "## Gauges, crest amplitude and celerity",
            """g = read_series(OUT, "gauges")
names = sorted(g, key=lambda k: g[k]["attrs"]["x"])
xs = np.array([g[k]["attrs"]["x"] for k in names])
a = setup.config["a"]
fig, ax = plt.subplots(figsize=(10, 4))
for k in names:
    ax.plot(g[k]["t"], g[k]["eta"] / a, lw=0.8, label=f"x = {g[k]['attrs']['x']} m")
ax.set_xlabel("t (s)"); ax.set_ylabel("η / a"); ax.legend(fontsize=7)
plt.show()
c16 = float(wm.solitary_celerity(a, setup.config["h"]))
length = setup.config["length"]
# the incident crest: before the reflected one can arrive, (2 length - x) / c after the start
incoming = [analysis.crest(g[k]["t"], g[k]["eta"], before=(2 * length - g[k]["attrs"]["x"]) / c16) for k in names[:-1]]
for k, (tc, hc) in zip(names, incoming):
    print(f"x = {g[k]['attrs']['x']} m: crest {hc / a:.3f} a at t = {tc:.2f} s")
if len(incoming) >= 2:
    c = analysis.celerity(xs[:-1], np.array([tc for tc, _ in incoming]))
    print(f"celerity {c:.3f} m/s, eq. 16: {c16:.3f} m/s ({100 * (c / c16 - 1):+.1f} %)")""",
        ),
        (
            "## Run-up and pressure at the wall",
            """r = read_series(OUT, "runup")
p = read_series(OUT, "probes")
h = setup.config["h"]
fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4))
a1.plot(r["t"], r["eta"] / a); a1.set_xlabel("t (s)"); a1.set_ylabel("run-up / a")
a1.axhline(analysis.runup_theory(a, h) / a, ls="--", c="k", lw=0.8, label="2nd order, incident a")
a1.legend()
for k in sorted(p):
    a2.plot(p[k]["t"], p[k]["p"], lw=0.8, label=f"{k}: y = {p[k]['attrs']['y']:.3f} m")
a2.set_xlabel("t (s)"); a2.set_ylabel("p (Pa)"); a2.legend(fontsize=7)
plt.show()
print(f"maximum run-up {r['eta'].max():.4f} m = {r['eta'].max() / a:.2f} a; second-order theory {analysis.runup_theory(a, h):.4f} m")""",
        ),
    ],
)
SOLITON.cells[1].source += "from jsph import wavemaker as wm\n"

IMPACT = notebook(
    "Solitary wave impact on a wall (Lu et al. 2021, sec. 3.3)",
    "A solitary wave a = 0.0864 m on h = 0.713 m runs 14.5 m down a flume with a 1:14.85 beach "
    "over its last 10.55 m, breaks and hits the vertical wall at its end. The gauge at x = 2.8 m "
    "and the wall probes 53, 73 and 93 mm above the foot of the wall (5-step moving average) "
    "are the paper's records. A laptop resolution shows the sequence; the paper's impact "
    "pressures need its δx = 2.5 mm on a GPU.",
    "impact",
    "impact.h5",
    {
        "laptop": {"dx": 0.04, "t_end": 12.0, "cfl": 1.0, "snapshot_every": 0.5},
        "tiny": {"dx": 0.085, "t_end": 0.1, "cfl": 1.0, "snapshot_every": 0.05},
    },
    [
        (
            "## Gauge, probes and wall load",
            """g = read_series(OUT, "gauges")["G1"]
p = read_series(OUT, "probes")
w = read_series(OUT, "wall")
fig, axes = plt.subplots(1, 3, figsize=(15, 4))
axes[0].plot(g["t"], g["eta"]); axes[0].set_title(f"gauge at x = {g['attrs']['x']} m"); axes[0].set_ylabel("η (m)")
for k in sorted(p):
    axes[1].plot(p[k]["t"], p[k]["p"] / 1000.0, lw=0.8, label=f"{k}: {1000 * (p[k]['attrs']['y'] - 10.55 / 14.85):.0f} mm")
axes[1].set_ylabel("p (kPa)"); axes[1].legend(fontsize=7); axes[1].set_title("wall probes")
axes[2].plot(w["t"], w["force"] / 1000.0); axes[2].set_ylabel("force (kN/m)"); axes[2].set_title("wall load")
for ax in axes:
    ax.set_xlabel("t (s)")
plt.show()
print(f"gauge peak {g['eta'].max():.4f} m; largest probe pressure {max(p[k]['p'].max() for k in p) / 1000:.2f} kPa")""",
        ),
    ],
)

CAL_SETUP = """import json
import os
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import jsph
from jsph import calibrate as cal
from jsph import data

SIZE = os.environ.get("JSPH_NOTEBOOK_SIZE", "laptop")
assert SIZE in ("laptop", "tiny"), f"JSPH_NOTEBOOK_SIZE={SIZE!r}: allowed laptop, tiny"
REPO = Path(jsph.__file__).resolve().parents[1]
TRACE = data.path("composite_beach_incident/case_b_gauge4.csv")
STATED = {"d": 0.218, "a": 0.264 * 0.218}  # still-water depth and H/d of case b (the data's README)
"""

CALIBRATION = new_notebook(
    cells=[
        new_markdown_cell(
            "# Calibrating a and h to a laboratory gauge\n\n"
            "The incident gauge G4 (x = 14.06 m) of the USACE composite-beach solitary waves, case b "
            "(Briggs et al. 1996; `jsph/data/composite_beach_incident`, with its provenance). "
            "The soliton's amplitude a, depth h and a time shift t0 are fitted to the incident crest by "
            "Gauss–Newton with forward-mode Jacobians through the whole SPH flume, from the analytic "
            "sech² guess. The `laptop` size is the configuration of `calibration/composite_beach/run.py`: "
            "its model flume `calibration/composite_beach/flume.toml` (dx = d/8, the gauge 4 m from the "
            "piston, a damping zone before the end wall; t0 takes up the 10.06 m of the laboratory flume "
            "that are not simulated, and `calibration/README.md` says why), 4–10 minutes per iteration on "
            "2 shared cores; `JSPH_NOTEBOOK_SIZE=tiny` puts the gauge 1 m from the piston of a 2 m flume and takes "
            "one iteration (a smoke run of the same code, not a fit)."
        ),
        new_code_cell(CAL_SETUP),
        new_markdown_cell("## The trace and its analytic guess"),
        new_code_cell(
            """trace = cal.read_trace(str(TRACE))
WINDOW = {"laptop": (268.5, 271.5), "tiny": (269.5, 270.5)}[SIZE]
GAUGE_X = {"laptop": 4.0, "tiny": 1.0}[SIZE]  # m from the model's piston (the laboratory's G4: 14.06 m)
window = trace.window(*WINDOW)
guess = cal.analytic_guess(window, GAUGE_X)
print(f"analytic guess: a = {guess['a']:.5f} m, h = {guess['h']:.5f} m, t0 = {guess['t0']:.3f} s")
print(f"stated:         a = {STATED['a']:.5f} m, h = {STATED['d']:.5f} m")
fig, ax = plt.subplots(figsize=(10, 3))
ax.plot(trace.t, trace.eta, lw=0.8, label="G4, measured")
ax.axvspan(*WINDOW, color="0.9", label="fitted window")
ax.set_xlabel("t (s, laboratory clock)"); ax.set_ylabel("η (m)"); ax.legend()
plt.show()"""
        ),
        new_markdown_cell("## The fit"),
        new_code_cell(
            """FLUME = str(REPO / "calibration" / "composite_beach" / "flume.toml")
SCENE = {"laptop": {}, "tiny": {"length": 2.0, "damping_length": 0.5}}[SIZE]  # the rest from flume.toml
ITERATIONS = {"laptop": 8, "tiny": 1}[SIZE]
t_start = time.perf_counter()
def progress(k, loss, theta):
    print(f"iteration {k}: loss {loss:.4g} m², " + ", ".join(f"{n} = {v:.5f}" for n, v in theta.items())
          + f" ({time.perf_counter() - t_start:.0f} s)", flush=True)
result = cal.fit(trace, FLUME, gauge_x=GAUGE_X, init=guess, fit_params=("a", "h", "t0"), overrides=SCENE,
                 window=WINDOW, max_iterations=ITERATIONS, progress=progress)
for n in ("a", "h", "t0"):
    print(f"{n:>2} = {result.params[n]:.5f} ± {result.stderr[n]:.2g}")
print(f"RMS residual {1000 * result.rms_residual:.2f} mm ({100 * result.rms_residual / STATED['a']:.0f} % of the stated a); "
      f"{result.iterations} iterations in {result.wall_time_s:.0f} s")
print(f"against the stated values: a {100 * (result.params['a'] / STATED['a'] - 1):+.1f} %, "
      f"h {100 * (result.params['h'] / STATED['d'] - 1):+.1f} %")
result.write_hdf5("calibration.h5", trace=str(TRACE), scene=FLUME)"""
        ),
        new_code_cell(
            """fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 3.5))
a1.plot(result.t, result.eta_measured, "k.", ms=3, label="measured")
a1.plot(result.t, result.eta_fitted, "C1-", label="jsph, fitted")
a1.set_xlabel("t (s)"); a1.set_ylabel("η (m)"); a1.legend()
a2.semilogy(result.loss_history, "o-"); a2.set_xlabel("iteration"); a2.set_ylabel("½ Σ r² (m²)")
plt.show()"""
        ),
        new_markdown_cell(
            "## The committed result\n\n"
            "What `python calibration/composite_beach/run.py` last wrote and committed, so the numbers "
            "can be read without running anything (`docs/calibration.md` names the commit that made it), "
            "with the check of the fitted t0 against the laboratory's recorded paddle motion."
        ),
        new_code_cell(
            """committed = json.loads((REPO / "calibration" / "composite_beach" / "result.json").read_text())
keys = ("params", "stderr", "rms_residual", "iterations", "wall_time_s", "vs_stated", "celerity_check")
print(json.dumps({k: committed.get(k) for k in keys}, indent=1))"""
        ),
    ]
)
CALIBRATION.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}

if __name__ == "__main__":
    notebooks = (("regular_waves", REGULAR), ("soliton", SOLITON), ("impact", IMPACT), ("calibration", CALIBRATION))
    for name, nb in notebooks:
        nbformat.write(nb, f"{name}.ipynb")
        print(f"wrote {name}.ipynb")
