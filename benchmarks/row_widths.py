"""How full the fluid rows' neighbour table is through a dam-break run, and whether the
particles' order in memory matters to a right-hand side.

    python benchmarks/row_widths.py [--dx 0.01] [--times 0 0.3 0.55] [--skins 0.25 0.5]

The dam break of ``jsph bench dam-break`` (c0 = 20 √(gH), CFL 1.2) is run from rest; at each
of ``--times`` (s) a cell list is allocated for the state at each skin (× δx) and its fluid
table's capacity, widest row (the slot columns every row's pass runs over, see
:func:`jsph.pairs.pair_sum`), mean and 99th-percentile row are printed, and the mirror
table's likewise; then one right-hand side is timed (min of 10 calls, ms) with the
particles in the run's order and sorted by cell (rows of cells 0.045 m high, left to right
within each), the list rebuilt for each order. A pass whose widest row is far above its mean
pays for empty slots; one that is faster sorted pays for scattered reads.
"""

from __future__ import annotations

import argparse

import jax
import numpy as np
from profile_step import run_to, timed  # the script's own folder


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dx", type=float, default=0.01)
    parser.add_argument("--times", type=float, nargs="+", default=[0.0, 0.3, 0.55])
    parser.add_argument("--skins", type=float, nargs="+", default=[0.25, 0.5])
    args = parser.parse_args(argv)

    from jsph import scenes
    from jsph.driver import Driver, neighbour_list
    from jsph.neighbours import cell_list_fns, to_box
    from jsph.solver import State, point_positions, rhs

    config = {"dx": args.dx, "cfl": 1.2, "c0_factor": 20.0, "t_end": 1.0, "snapshot_every": 1.0}
    setup = scenes.build("dam-break", config)
    m, params, dt = setup.model, setup.params, float(setup.dt)
    n, g = m.n_fluid, m.n_ghosts
    driver = Driver.start(m, params, dt, setup.state, length=100)
    state, step = setup.state, 0
    print(f"dam break dx = {args.dx} m: {n} fluid particles, {g} ghosts and mirror points")
    for target in args.times:
        goal = int(round(target / dt))
        state, step = run_to(driver, state, step, goal), max(step, goal)
        t = step * dt
        x_box = to_box(m.neighbours, point_positions(m, t, state.x, params))
        print(f"t = {t:.3f} s")
        for skin in args.skins:
            spec = m.neighbours._replace(skin=skin * args.dx)
            idx = cell_list_fns(spec, n, g).allocate(x_box).idx
            fluid = (np.asarray(idx.fluid) < n + g).sum(axis=0)
            mirror = (np.asarray(idx.mirror) < n).sum(axis=0)
            print(
                f"  skin {skin:g} dx: fluid table {idx.fluid.shape[0]} slots, widest {int(idx.fluid_width)}, "
                f"mean {fluid.mean():.1f}, p99 {np.percentile(fluid, 99):.0f}; mirror table "
                f"{idx.mirror.shape[0]} slots, widest {int(idx.mirror_width)}, {int(idx.mirror_wet)} wet rows "
                f"with {mirror[mirror > 0].mean():.1f} senders on average"
            )
        x = np.asarray(state.x)
        by_cell = np.lexsort((np.floor(x[:, 0] / 0.045), np.floor(x[:, 1] / 0.045)))
        for name, order in (("in the run's order", np.arange(n)), ("sorted by cell", by_cell)):
            st = State(state.x[order], state.u[order], state.rho[order])
            p = params._replace(mass=params.mass[order])
            nbrs = neighbour_list(m, t, st.x, p)
            f = jax.jit(lambda s, i, p=p, t=t: rhs(m, t, s, (p, i)))
            print(f"  right-hand side, particles {name}: {timed(f, st, nbrs.idx, calls=10)[0]:.2f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
