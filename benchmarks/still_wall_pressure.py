"""Where a still tank's wall force departs from ρ g h²/2: the wall's reading against the
particles' own pressure, row by row, at the start and after a while.

    python benchmarks/still_wall_pressure.py [--dx 0.0125] [--t-end 0.6] [--set KEY=VALUE ...]

Builds the soliton flume (h = 0.1 m, 0.5 m long) with still water, runs it ``--t-end`` s and
prints, at t = 0 and at each snapshot: the wall force's reading over ρ g h²/2 − 1, the
reading at the wall's points below the surface minus ρ g (h − y), and the mean particle
pressure minus ρ g (h − y) in each row within 2 δx of the wall and within δx of the tank's
middle (Pa).
"""

import argparse
import json

import jax.numpy as jnp
import numpy as np

from jsph import observables, runner, scenes


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.0125)
    ap.add_argument("--t-end", type=float, default=0.6)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a configuration key (JSON value)")
    args = ap.parse_args()
    extra = {k: json.loads(v) for k, v in (item.split("=", 1) for item in args.set)}
    h, length, rho0, g = 0.1, 0.5, 1000.0, 9.81
    cfg = {"dx": args.dx, "length": length, "a": 1e-5, "h": h, "t_end": args.t_end, "probes": [], "gauges": []}
    s = scenes.build("soliton", {**cfg, "snapshot_every": args.t_end / 2, **extra})
    r = runner.run(s, keep_snapshots=True)
    ys = s.model.observers.wall_line_y()
    points = jnp.stack([jnp.full(len(ys), length), jnp.asarray(ys)], axis=1)
    exact = np.maximum(rho0 * g * (h - ys), 0.0)
    mass = np.asarray(s.params.mass)
    wet = ys < h
    variant = "".join(f", {k} = {v}" for k, v in extra.items())
    print(f"δx = {args.dx} m{variant}: reading - ρg(h - y) at the wall's points y < h, the particles' p - ρg(h - y)")
    for snap in {sn["t"]: sn for sn in r.snapshots}.values():  # the end's snapshot once
        x, p = snap["x"], snap["p"]
        vol, eps = jnp.asarray(mass / snap["rho"]), s.params.physics.eps
        read = np.asarray(observables.wall_pressure(points, jnp.asarray(x), jnp.asarray(p), vol, s.model.kernel, eps))
        excess = p - rho0 * g * (h - x[:, 1])
        rows, middle = (
            [float(np.mean(excess[where & (np.abs(x[:, 1] - y) < 0.5 * args.dx)])) for y in ys[wet]]
            for where in (x[:, 0] > length - 2 * args.dx, np.abs(x[:, 0] - 0.5 * length) < args.dx)
        )
        print(
            f"t = {snap['t']:.2f} s: force / (ρ g h²/2) - 1 = {read.sum() / exact.sum() - 1:+.4f}\n"
            f"  reading:   {' '.join(f'{v:+6.1f}' for v in (read - exact)[wet])}\n"
            f"  particles: {' '.join(f'{v:+6.1f}' for v in rows)}\n"
            f"  mid-tank:  {' '.join(f'{v:+6.1f}' for v in middle)}"
        )


if __name__ == "__main__":
    main()
