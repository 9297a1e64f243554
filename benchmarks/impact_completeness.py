"""The end wall's kernel completeness G at each probe of the impact flume, about the impact.

    jsph run impact --dx 0.02 --set window_start=8 --set window_t0=0 --set window_stroke=STROKE.csv \\
        --set reaction=end --set snapshot_every=0.002 [--set snapshot_start=8.8] --set "gauges=[13.5]" \\
        --set cfl=1.0 --out run.h5
    python benchmarks/impact_completeness.py run.h5 [--from -0.005] [--to 0.03] \\
        [--record benchmarks/results/impact_completeness.json]

A probe reads the impact twice (docs/wall-loads.md): the wall pressure fitted from the
particles (``p``) and its share of the end wall's reaction (``p_reaction``, the load the
fluid's momentum takes). Where the water by the wall fills the kernel the two differ by 1/G,
G (:func:`jsph.walls.kernel_completeness`) the part of a uniform pressure the wall's ghosts
pass to the wall over a span; where only a thin sheet touches the wall G falls, and the fit
(which reads a sheet's pressure as a full wall's) reads more than the sheet pushes. Read from
a run that recorded the reaction (``--set reaction=end``) with snapshots close in time about
its impact (``snapshot_start`` keeps them to the impact's time: at 0.01 m a snapshot every 2 ms
over the whole run would hold 1.6 GB): per snapshot from ``--from`` to ``--to`` (s about the 73 mm probe's impact: its
reaction reading's first exceeding 1000 Pa), each probe's G over its height ± δx, both
readings (the raw per-step record at the snapshot's step) and their ratio; then, over the
window, each probe's impulse in both readings, their ratio, and the mean of 1/G weighted by
the reaction's reading. ``--record`` writes it all with the command's provenance.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from jsph import analysis, provenance, scenes
from jsph import walls as wl
from jsph.io import read_attrs, read_series


def snapshots_between(path: str, t0: float, t1: float):
    """The run file's snapshots with t0 ≤ t ≤ t1 (s), one at a time: dicts of t, x, rho."""
    import h5py

    with h5py.File(path, "r") as f:
        for name in sorted(f["snapshots"]):
            g = f["snapshots"][name]
            if t0 <= float(g.attrs["t"]) <= t1:
                yield {"t": float(g.attrs["t"]), "x": g["x"][()], "rho": g["rho"][()]}


def completeness_at_probes(path: str, t_from: float, t_to: float) -> dict:
    """The run file's probes about their impact (times relative to the 73 mm probe's): per
    kept snapshot in [t_from, t_to] each probe's G and readings; the window's impulses."""
    attrs = read_attrs(path)
    cfg = attrs["config"]
    s = scenes.build(attrs["scene"], cfg)
    ws, eps, dx = s.model.walls, float(s.params.physics.eps), float(s.dx)
    wall = ws.index("end")
    mass = np.asarray(s.params.mass, float)
    probes = read_series(path, "probes")
    names = sorted(probes)
    heights = [float(z) for z in cfg["probes"]]
    if "p_reaction_raw" not in probes[names[0]]:
        raise SystemExit(f"{path}: no /probes/NAME/p_reaction_raw; run it with --set reaction=end")
    t = np.asarray(probes[names[0]]["t"])
    fit = {n: np.asarray(probes[n]["p_raw"]) for n in names}
    react = {n: np.asarray(probes[n]["p_reaction_raw"]) for n in names}
    k73 = min(range(len(heights)), key=lambda k: abs(heights[k] - 0.073))
    at_73 = {key: analysis.impact_pressure(t, r[names[k73]]) for key, r in (("fitted", fit), ("reaction", react))}
    t_impact = at_73["reaction"]["t_impact"]
    if not np.isfinite(t_impact):
        raise SystemExit(f"{path}: the 73 mm probe's reaction reading never reaches an impact's pressure")
    rows = []
    for sn in snapshots_between(path, t_impact + t_from, t_impact + t_to):
        ts = float(sn["t"]) - t_impact
        k = int(np.argmin(np.abs(t - float(sn["t"]))))
        vol = mass / np.asarray(sn["rho"], float)
        row = {"t": ts}
        for n, z in zip(names, heights):
            g = wl.kernel_completeness(ws, wall, sn["x"], vol, s.model.kernel, eps, (z - dx, z + dx))
            row[n] = {"G": g, "fitted": float(fit[n][k]), "reaction": float(react[n][k])}
        rows.append(row)
    window = (t >= t_impact + t_from) & (t <= t_impact + t_to)
    times = np.array([r["t"] for r in rows]) + t_impact
    summary = {}
    for n, z in zip(names, heights):
        i_fit = float(np.trapezoid(fit[n][window], t[window]))
        i_react = float(np.trapezoid(react[n][window], t[window]))
        g = np.array([r[n]["G"] for r in rows])
        w = np.interp(times, t, react[n]).clip(min=0.0)  # the reaction's reading at the snapshots
        inv_g = float(np.sum(w / np.maximum(g, 1e-6)) / np.sum(w)) if np.sum(w) > 0 else float("nan")
        summary[n] = {
            "height_mm": round(1000 * z, 3),
            "impulse_fitted": i_fit,
            "impulse_reaction": i_react,
            "ratio": i_fit / i_react if i_react else float("nan"),
            "inverse_G_weighted": inv_g,
            "G_min": float(g.min()) if len(g) else float("nan"),
        }
    return {
        "file": Path(path).name,
        "run_provenance": json.loads(attrs["provenance"])
        if isinstance(attrs["provenance"], str)
        else attrs["provenance"],
        "dx": dx,
        "eps": eps,
        "t_impact": t_impact,
        "window": [t_from, t_to],
        "first_peak_73mm": {key: float(rd["first_peak"]) for key, rd in at_73.items()},
        "rows": rows,
        "probes": summary,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="a run file of the impact flume with the end wall's reaction and close snapshots")
    ap.add_argument("--from", dest="t_from", type=float, default=-0.005, help="s about the impact")
    ap.add_argument("--to", dest="t_to", type=float, default=0.03, help="s about the impact")
    ap.add_argument("--record", help="write the result and its provenance to this JSON file")
    args = ap.parse_args(argv)
    if not args.t_to > args.t_from:
        ap.error(f"--to {args.t_to}: must exceed --from {args.t_from}")
    rec = completeness_at_probes(args.run, args.t_from, args.t_to)
    names = list(rec["probes"])
    print(
        f"δx = {rec['dx']:g} m, the 73 mm probe's impact (its reaction reading, jsph.analysis.impact_pressure) "
        f"at {rec['t_impact']:.4f} s"
    )
    print("| t - t_impact (ms) | " + " | ".join(f"{n}: G, fitted / reaction (mbar)" for n in names) + " |")
    print("|---|" + "---|" * len(names))
    for r in rec["rows"]:
        cells = [f"{r[n]['G']:.3f}, {r[n]['fitted'] / 100:.0f} / {r[n]['reaction'] / 100:.0f}" for n in names]
        print(f"| {1000 * r['t']:.1f} | " + " | ".join(cells) + " |")
    for n, p in rec["probes"].items():
        print(
            f"{n} ({p['height_mm']:g} mm): impulse fitted {p['impulse_fitted']:.2f} Pa s, reaction "
            f"{p['impulse_reaction']:.2f} (ratio {p['ratio']:.2f}); 1/G weighted by the reaction "
            f"{p['inverse_G_weighted']:.2f}, least G {p['G_min']:.3f}"
        )
    if args.record:
        command = " ".join(
            ["python", "benchmarks/impact_completeness.py", *(argv if argv is not None else sys.argv[1:])]
        )
        with open(args.record, "w") as f:
            json.dump({**rec, "provenance": provenance.record(command=command)}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
