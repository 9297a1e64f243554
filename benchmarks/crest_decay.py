"""How fast a soliton loses its crest down a flat flume, by numerical candidate, one record per run.

    python benchmarks/crest_decay.py --dx 0.0125 --set diffusion=delta-sph \\
        --record benchmarks/results/crest_decay.jsonl
    python benchmarks/crest_decay.py --summary benchmarks/results/crest_decay.jsonl

The soliton flume (h = 0.1 m, a/h = 0.25, 5 m, Goring piston) with gauges every 0.5 m from
0.5 to 3.5 m, run until the crest has passed the last; at each gauge the crest's height is a
sech² fit over its passage (:func:`jsph.analysis.sech2_fit`). The decay rate is the slope of
ln a(x) over 1-3.5 m (past the generated wave's reshaping near the piston), in % per metre and
per depth h travelled. ``--scene`` runs another flume with a Goring piston at its own a and h
(``--scene impact --gauges 0.7 1.4 2.1 2.8 3.5 --fit-from 1.4``: the impact flume before its
beach). ``--set`` changes one configuration key of the run (diffusion,
c0_factor, viscosity, ...) — the candidate measured. ``--fill columns`` fills the scene's
water column by column as a beach's is (``fill = "columns"``; at a δx that does not divide h
its top rows are then thinner than δx, where the lattice fill spreads the rows evenly).
``--record`` appends one JSON line per run with its provenance; ``--summary`` prints the
table of such a file.
"""

import argparse
import dataclasses
import json
import time

import numpy as np

from jsph import analysis, provenance, runner, scenes
from jsph import wavemaker as wm
from jsph.config import freeze, parse_assignment

GAUGES = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5)
FIT_FROM = 1.0  # m: the slope of ln a over the gauges from here on


def run(
    dx: float, changes: dict, scene: str = "soliton", gauges=GAUGES, fit_from: float = FIT_FROM, fill: str | None = None
) -> dict:
    sc = scenes.load(scene)
    if fill is not None:  # every region below a level filled so
        sc = dataclasses.replace(sc, fluid=tuple({**r, "fill": fill} if "below" in r else r for r in sc.fluid))
    given = freeze(sc.schema(), {"dx": dx, **changes})  # the scene's a and h, nothing built
    h, a = given.h, given.a
    t_end = wm.goring_crest_time(gauges[-1], a, h) + 0.6
    cfg = {"dx": dx, "gauges": list(gauges), "t_end": t_end, "snapshot_every": t_end, **changes}
    setup = scenes.build(sc, cfg)
    start = time.perf_counter()
    res = runner.run(setup)
    wall = time.perf_counter() - start
    o = res.observables
    crests = [analysis.sech2_fit(o["t"], o["eta"][:, k], h)[0] for k in range(len(gauges))]
    xs = np.array(gauges)
    far = xs >= fit_from
    slope = float(np.polyfit(xs[far], np.log(np.array(crests)[far]), 1)[0])  # 1/m
    return {
        "scene": scene,
        "dx_m": dx,
        "particles_over_h": h / dx,
        "set": changes,
        "fill": fill,
        "a_m": a,
        "h_m": h,
        "gauges_m": list(gauges),
        "fit_from_m": fit_from,
        "crest_over_a": [c / a for c in crests],
        "decay_per_m": -slope,
        "decay_per_depth": -slope * h,
        "status": res.status,
        "steps": res.steps,
        "wall_time_s": wall,
        "provenance": provenance.record(),
    }


def summary(path: str) -> None:
    rows = [json.loads(line) for line in open(path) if line.strip()]
    print("| scene | δx (m) | h/δx | changed | gauges (m) | a(x)/a | decay % per m | % per h | commit |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        changed = [f"{k} = {v}" for k, v in r["set"].items()] + ([f"fill = {r['fill']}"] if r.get("fill") else [])
        changed = ", ".join(changed) or "the scene's defaults"
        crest = ", ".join(f"{c:.3f}" for c in r["crest_over_a"])
        commit = (r["provenance"].get("commit") or "")[:7] + ("+" if r["provenance"].get("dirty") else "")
        at = ", ".join(f"{x:g}" for x in r["gauges_m"])
        print(
            f"| {r.get('scene', 'soliton')} | {r['dx_m']:g} | {r['particles_over_h']:.3g} | {changed} | {at} | "
            f"{crest} | {100 * r['decay_per_m']:.2f} | {100 * r['decay_per_depth']:.3f} | {commit} |"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.0125)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--scene", default="soliton", help="a scene with a Goring piston (default soliton)")
    ap.add_argument("--gauges", type=float, nargs="+", default=list(GAUGES), help="gauge positions (m)")
    ap.add_argument("--fit-from", type=float, default=FIT_FROM, help="fit ln a over the gauges from here on (m)")
    ap.add_argument("--fill", choices=("lattice", "columns"), help="fill the water so (default: the scene's own)")
    ap.add_argument("--record", help="append the run's record to this JSONL file")
    ap.add_argument("--summary", help="print the table of this JSONL file's records and run nothing")
    args = ap.parse_args()
    if args.summary:
        summary(args.summary)
        return
    changes = dict(parse_assignment(s) for s in args.set)
    rec = run(args.dx, changes, args.scene, tuple(args.gauges), args.fit_from, args.fill)
    print(
        f"dx = {rec['dx_m']:g} m, {rec['set'] or 'defaults'}: a(x)/a = "
        + ", ".join(f"{c:.3f}" for c in rec["crest_over_a"])
        + f"; decay {100 * rec['decay_per_m']:.2f} % per m ({100 * rec['decay_per_depth']:.3f} % per h); "
        f"{rec['steps']} steps in {rec['wall_time_s']:.0f} s"
    )
    if args.record:
        with open(args.record, "a") as fh:
            fh.write(json.dumps(rec) + "\n")


if __name__ == "__main__":
    main()
