"""Case a's run-up with the wall resolved: nested windows of the composite beach's last 3.8 m.

The laboratory's wall stands in 4.7 cm of water (0.218 m less the beach's 0.171 m rise), two
particles deep at d/10 and three and a half at d/16, and the model flume's prediction of case a
reads its run-up 27 % below the measured 0.0274 m at both (``predict.py``). This script spends
resolution there. A run of the model flume carried on to the beach (``prediction_flume.toml``
with the d/10 fit's a and h, ``result_0.0218_case-a.json``, as ``predict.py ... dx=0.013625``
runs it) at d/16 records a row of gauges past x_c = G7 (the laboratory's 19.40 m, 0.136 m deep:
ten particles at d/16); windows of the flume from x_c (``jsph.window``) at d/16 (the coupling at
one δx) and finer are driven by it. A window's t = 0 is the coarse run's ``WINDOW_T0`` = 5.5 s,
2.3 s before the water at x_c moves, so that its still water has settled when the wave comes.

Each run's largest run-up is read above its own reading at rest (``/runup`` is the highest
particle's cell top by the wall, which on the lattice over the sloping bed stands up to a
third of δx off the still level), beside the largest elevation at the laboratory's G8, G9, G10
and 2 cm before the wall, against the laboratory's largest values at G8-G10 over the runs'
span (zero taken off, as ``compare.py`` takes it) and its run-up. Times on the laboratory's clock (the fit's t0).

Run from the repository root:
    python calibration/composite_beach/runup_window.py DIR [DX ...]
(default DX 0.013625 0.0068125; the run files go to DIR and are reused when there). A window's
start lies on a line of its own lattice, LENGTH / round(LENGTH / DX) a column: DX the coarse
run's over a whole number (d/32 = 0.0068125, d/48 = 0.0045409 m; the run names the nearest
line otherwise). Writes
calibration/composite_beach/runup_window_case-a.json.
"""

import json
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
from compare import ZERO_BEFORE, lab_runup

from jsph import data, provenance

HERE = Path(__file__).parent
FIT = HERE / "result_0.0218_case-a.json"
COARSE_DX = 0.013625  # m, d/16
PISTON_X = 8.64  # m: the laboratory's x of the model flume's piston (case a's G4, 12.64 m, less 4 m)
LENGTH = 23.23 - PISTON_X  # m: the piston to the wall
X_C = 19.40  # m, the laboratory's G7: the windows' start
ROW = 15  # gauges past x_c, 0.034 m (2.5 δx of the coarse run) apart: the piston's stroke is about 0.16 m
WINDOW_T0 = 5.5  # s of the coarse run: the windows' t = 0
T_END = 15.5  # s of the coarse run: past the run-up (about 13.9 s)
READ = {"G8": 20.86, "G9": 22.33, "G10": 22.80, "2 cm before the wall": 23.21}  # m, the laboratory's x


def on_lattice(x_lab: float) -> float:
    """The run's x (m) of the coarse lattice's line nearest the laboratory's ``x_lab``: the
    flume is LENGTH / round(LENGTH / δx) a column."""
    spacing = LENGTH / round(LENGTH / COARSE_DX)
    return round((x_lab - PISTON_X) / spacing) * spacing


def jsph_run(out: Path, dx: float, fit: dict, extra: list[str]) -> None:
    if out.exists():
        return
    cmd = [str(Path(sys.executable).parent / "jsph"), "run", str(HERE / "prediction_flume.toml"), "--dx", f"{dx:g}"]
    cmd += ["--set", f"a={fit['a']!r}", "--set", f"h={fit['h']!r}", "--set", f"piston_x={PISTON_X}", *extra]
    cmd += ["--out", str(out)]
    print(" ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def read(path: Path, t_lab0: float) -> dict:
    """A run's largest run-up (m, above its first reading) and gauge maxima (m) at READ."""
    with h5py.File(path, "r") as f:
        cfg = json.loads(f.attrs["config"])
        t0 = float(cfg.get("window_t0") or 0.0)
        t, r = f["runup/t"][()] + t0, f["runup/eta"][()]
        k = int(np.argmax(r))
        gauges = {}
        for name, x_lab in READ.items():
            for g in f["gauges"].values():
                if abs(float(g.attrs["x"]) - (x_lab - PISTON_X)) < 0.01:
                    e = g["eta"][()]
                    j = int(np.argmax(e))
                    gauges[name] = {"max_eta": float(e[j]), "t": float(g["t"][j] + t0 + t_lab0)}
        return {
            "file": path.name,
            "dx": float(f.attrs["dx"]),
            "window_from": float(cfg["window_start"]) + PISTON_X if cfg.get("window_start") else None,
            "particles": int(f.attrs["n_particles"]),
            "steps": int(f.attrs["steps"]),
            "wall_time_s": float(f.attrs["wall_time_s"]),
            "runup_max": float(r[k]),
            "runup_at_start": float(r[0]),
            "runup_above_start": float(r[k] - r[0]),
            "runup_t": float(t[k] + t_lab0),
            "gauges": gauges,
            "run_provenance": json.loads(f.attrs["provenance"]),
        }


def lab_maxima(t_end: float) -> dict:
    """The laboratory's largest elevation (m, its zero taken off) at G8-G10 until ``t_end`` (s,
    its clock: the runs' end; G8's record holds the reflection's higher crest after it)."""
    lab = np.genfromtxt(data.path("composite_beach_incident/case_a_gauges4-10.csv"), delimiter=",", names=True)
    before, span = lab["t"] < ZERO_BEFORE, lab["t"] <= t_end
    out = {}
    for name in ("G8", "G9", "G10"):
        e = np.where(span, lab[name] - np.median(lab[name][before]), -np.inf)
        j = int(np.argmax(e))
        out[name] = {"max_eta": float(e[j]), "t": float(lab["t"][j])}
    return out


def main() -> int:
    args = sys.argv[1:]
    if not args:
        raise SystemExit(__doc__.split("Run from the repository root:")[1].strip().splitlines()[0])
    runs = Path(args[0])
    runs.mkdir(parents=True, exist_ok=True)
    fines = [float(a) for a in args[1:]] or [COARSE_DX, COARSE_DX / 2]
    fit = json.loads(FIT.read_text())["params"]
    x_c = on_lattice(X_C)
    row = [x_c + 0.034 * k for k in range(ROW)]
    gauges = [4.0, *row, *(x - PISTON_X for x in READ.values())]
    coarse = runs / f"coarse_{COARSE_DX:g}.h5"
    listed = "[" + ",".join(f"{x:.12g}" for x in gauges) + "]"
    ends = ["--t-end", f"{T_END}", "--snapshot-every", f"{T_END}"]
    jsph_run(coarse, COARSE_DX, fit, [*ends, "--set", f"gauges={listed}"])
    near = "[" + ",".join(f"{x - PISTON_X:.12g}" for x in READ.values()) + "]"
    for dx in fines:
        window = ["--snapshot-every", "10", "--set", f"window_start={x_c:.12g}", "--set", f"window_t0={WINDOW_T0}"]
        window += ["--coarse", str(coarse), "--set", f"gauges={near}"]
        jsph_run(runs / f"window_{dx:g}.h5", dx, fit, window)
    t_lab0 = float(fit["t0"])
    out = {
        "case": "a",
        "fit": str(FIT.relative_to(HERE.parent.parent)),
        "window_start_m": x_c + PISTON_X,
        "window_t0_s": WINDOW_T0,
        "lab": {"runup": lab_runup("a"), "gauges": lab_maxima(T_END + t_lab0)},
        "runs": [read(coarse, t_lab0)] + [read(runs / f"window_{dx:g}.h5", t_lab0) for dx in fines],
        "provenance": provenance.record(),
    }
    (HERE / "runup_window_case-a.json").write_text(json.dumps(out, indent=1))
    for r in out["runs"]:
        where = "whole" if r["window_from"] is None else f"window from {r['window_from']:.2f} m"
        cells = ", ".join(f"{n} {1e3 * g['max_eta']:.1f}" for n, g in r["gauges"].items())
        print(
            f"dx {r['dx']:g} ({where}, {r['particles']} particles, {r['wall_time_s']:.0f} s): run-up "
            f"{1e3 * r['runup_above_start']:.1f} mm above its start ({1e3 * r['runup_max']:.1f} raw); "
            f"largest eta (mm): {cells}"
        )
    lab = out["lab"]
    cells = ", ".join(f"{n} {1e3 * g['max_eta']:.1f}" for n, g in lab["gauges"].items())
    print(f"laboratory: run-up {1e3 * lab['runup']:.1f} mm; largest eta (mm): {cells}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
