"""What recording a wall's reaction costs: one right-hand side of the dam break on a wall
with and without ``reaction = right``, timed alternately (min and median of ``--calls``).

    python benchmarks/reaction_cost.py [--dx 0.0075] [--calls 15]
"""

import argparse
import time

import jax
import numpy as np

from jsph import solver
from jsph.driver import neighbour_list
from jsph.scenes import build


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.0075)
    ap.add_argument("--calls", type=int, default=15)
    args = ap.parse_args()
    setups = {
        name: build("dam-break-wall", {"dx": args.dx, **over})
        for name, over in (("off", {}), ("on", {"reaction": "right"}))
    }
    s = setups["on"]
    idx = neighbour_list(s.model, 0.0, s.state.x, s.params).idx
    fns = {
        name: jax.jit(lambda st, p, i, m=setup.model: solver.rhs_and_reaction(m, 0.0, st, (p, i)))
        for name, setup in setups.items()
    }
    for f in fns.values():
        jax.block_until_ready(f(s.state, s.params, idx))
    ms = {name: [] for name in fns}
    for _ in range(args.calls):
        for name, f in fns.items():
            t0 = time.perf_counter()
            jax.block_until_ready(f(s.state, s.params, idx))
            ms[name].append(1e3 * (time.perf_counter() - t0))
    print(f"dam-break-wall, dx = {args.dx} m, {s.model.n_fluid} particles, {s.model.n_ghosts} ghosts")
    for name, v in ms.items():
        print(f"reaction {name:3s}: min {min(v):.2f} ms, median {np.median(v):.2f} ms a right-hand side")


if __name__ == "__main__":
    main()
