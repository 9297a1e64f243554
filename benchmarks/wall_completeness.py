"""The end wall's kernel completeness G in the rebound case's flume at rest, against time.

    python benchmarks/wall_completeness.py [--dx 0.01] [--t-end 2] [--every 0.25] \\
        [--variant diffusion=\\"delta-sph\\" ...] [--record benchmarks/results/wall_completeness.json]

G (:func:`jsph.walls.kernel_completeness`, over 0.2–0.7 h of the end wall) is the part of the
particles' pressure the wall's ghosts pass to it: 1 on the particles' lattice, less as the
particles by the wall disorder, and what the wall's pressure line over-reads its reaction by
(1/G; docs/wall-loads.md). The flume is the ``rebound`` case's (2.5 m, h = 0.1 m) with the
piston all but still (a = 10⁻⁶ h): any fall of G is the model's own. Each ``--variant`` is a
set of configuration keys (KEY=VALUE, JSON values, comma-separated) run beside the scene's
defaults; one row per kept snapshot. ``--record`` writes the table with the command's
provenance.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from jsph import provenance
from jsph.validate.rebound import LAYER, H, layer_completeness
from jsph.validate.soliton import soliton_run


def parse_variant(text: str) -> dict:
    """``"a=1,b=\\"x\\""`` -> {"a": 1, "b": "x"}; the empty string -> {}."""
    return {k: json.loads(v) for k, v in (item.split("=", 1) for item in text.split(",") if item)}


def completeness_in_still_water(dx: float, t_end: float, every: float, extra: dict) -> tuple[np.ndarray, np.ndarray]:
    """(times (s), G) of the flume at rest with the keys ``extra``, a snapshot every ``every`` s."""
    s, r, _, _ = soliton_run(1e-6 * H, dx, 2.5, t_end, extra, keep=True)  # a snapshot every 0.05 s
    kept = np.array([sn["t"] for sn in r.snapshots])
    nearest = np.unique([int(np.argmin(np.abs(kept - t))) for t in np.arange(0.0, t_end + 1e-9, every)])
    return layer_completeness(s, [r.snapshots[k] for k in nearest])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.01)
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--every", type=float, default=0.25)
    ap.add_argument("--variant", action="append", default=[], help="KEY=VALUE,... (JSON values)")
    ap.add_argument("--record", help="write the table and its provenance to this JSON file")
    args = ap.parse_args()
    variants = [""] + args.variant
    columns = {}
    for v in variants:
        t, g = completeness_in_still_water(args.dx, args.t_end, args.every, parse_variant(v))
        columns[v or "the scene's defaults"] = (t, g)
    names = list(columns)
    span = f"{LAYER[0]:g}-{LAYER[1]:g} h"
    print(f"δx = {args.dx} m (h/{H / args.dx:.0f}), the flume at rest; G over {span} of the end wall")
    print("| t (s) | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    times = columns[names[0]][0]
    for k, t in enumerate(times):
        print(f"| {t:.2f} | " + " | ".join(f"{columns[n][1][k]:.4f}" for n in names) + " |")
    if args.record:
        rec = {
            "dx": args.dx,
            "span_over_h": list(LAYER),
            "t": [float(t) for t in times],
            "completeness": {n: [float(g) for g in columns[n][1]] for n in names},
            "provenance": provenance.record(),
        }
        with open(args.record, "w") as f:
            json.dump(rec, f, indent=1)


if __name__ == "__main__":
    main()
