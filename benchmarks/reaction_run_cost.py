"""What recording a wall's reaction (and the probes' reading of it) costs in a whole run: the
dam-break-wall tank filled and at rest, H/20, four 9 mm probes on the right wall, 0.3 s;
each variant run twice, the second timed (the first compiles).

    python benchmarks/reaction_run_cost.py [off] [on] ...   # off: no reaction; on: reaction=right
"""

import argparse
import time

from jsph import runner, scenes

H = 0.6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("variants", nargs="*", choices=("off", "on"), default=["off", "on"])
    ap.add_argument("--dx", type=float, default=0.03)
    ap.add_argument("--t-end", type=float, default=0.3)
    args = ap.parse_args()
    for variant in args.variants:
        cfg = {
            "width": 5.366 * H,
            "dx": args.dx,
            "t_end": args.t_end,
            "snapshot_every": args.t_end,
            "probes": [0.02, 0.16, 0.3, 0.45],
            "probe_size": 0.009,
            "probe_window": 0.005,
        }
        if variant == "on":
            cfg["reaction"] = "right"
        s = scenes.build("dam-break-wall", cfg)
        runner.run(s)  # compiles
        t0 = time.perf_counter()
        r = runner.run(s)
        wall = time.perf_counter() - t0
        print(f"reaction {variant:3s}: {wall:.2f} s, {r.steps} steps, {1e3 * wall / r.steps:.2f} ms a step", flush=True)


if __name__ == "__main__":
    main()
