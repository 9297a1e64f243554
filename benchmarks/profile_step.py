"""Where one RK4 step goes: the pieces of a step timed alone, each compiled on its own.

    python benchmarks/profile_step.py [--case dam-break] [--dx 0.01] [--cfl 1.2] [--calls 30]
    PYTHONPATH=../wt-REV python benchmarks/profile_step.py ...   # the same pieces at an older commit

From a state some steps after rest (``--warm`` steps), each piece is compiled, called
``--calls`` times and its minimum and median printed (ms): one right-hand side; of it the
fields (the ghost values by MLS at the mirror points) and the fluid rows' pair pass (with
``--slots``, that pass reading only the positions, then the kernel too: a slot's cost
before its terms); the walls' contact force; the step's check; the neighbour list's update
when nothing moved (the test alone) and its rebuild; the diagnostics and the observables of
a state; and one step of a compiled chunk (the chunk's time over its length), which is what
a run pays. (The update compiled alone costs more than its test: it returns a copy of the
list, which the chunk's compiled program does not make.)
"""

from __future__ import annotations

import argparse
import inspect
import statistics
import time

import jax
import jax.numpy as jnp


def timed(f, *args, calls: int) -> tuple[float, float]:
    """(min, median) ms of ``calls`` calls of ``f(*args)`` after one to compile."""
    jax.block_until_ready(f(*args))
    times = []
    for _ in range(calls):
        t0 = time.perf_counter()
        jax.block_until_ready(f(*args))
        times.append(1e3 * (time.perf_counter() - t0))
    return min(times), statistics.median(times)


def run_to(driver, state, step: int, goal: int):
    """The state at step ``goal``, run by ``driver`` (a :class:`jsph.driver.Driver`) from
    ``state`` at step ``step``, chunk by chunk; stops the script if a step fails."""
    while step < goal:
        out = driver.advance(state, step, min(driver.length, goal - step))
        state, step = out.state, step + int(out.steps)
        if int(out.failure.code) != 0 or int(out.steps) == 0:
            raise SystemExit(f"the run stopped at step {step}: failure code {int(out.failure.code)}")
    return state


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--case", default="dam-break", help="dam-break (c0 = 20 √(gH)), soliton or impact")
    parser.add_argument("--dx", type=float, default=0.01)
    parser.add_argument("--cfl", type=float, default=1.2)
    parser.add_argument("--calls", type=int, default=30)
    parser.add_argument("--warm", type=int, default=20, help="steps from rest before timing")
    parser.add_argument("--chunk", type=int, default=20, help="steps of the timed chunk")
    parser.add_argument(
        "--slots",
        action="store_true",
        help="also time the fluid rows' pass reading only the positions (and r), then with the kernel: what a "
        "pair slot costs before its terms",
    )
    args = parser.parse_args(argv)

    from jsph import scenes
    from jsph import walls as wl
    from jsph.diagnostics import diagnostics
    from jsph.neighbours import pairs_of
    from jsph.solver import check, fields, observables, point_positions, rhs

    try:
        from jsph.driver import make_chunk, neighbour_list, updated_list
    except ImportError:  # a commit before jsph.driver (6bf4996 and older): the same three, from their parts
        from jsph.neighbours import allocate, neighbour_fns, to_box, update
        from jsph.solver import make_chunk

        def neighbour_list(m, t, x, params):
            return allocate(
                neighbour_fns(m.neighbours, m.n_fluid, m.n_ghosts),
                to_box(m.neighbours, point_positions(m, t, x, params)),
            )

        def updated_list(m, nbrs, t, x, params):
            return update(nbrs, to_box(m.neighbours, point_positions(m, t, x, params)))

    from jsph.terms import sum_rates

    config = {"dx": args.dx, "cfl": args.cfl, "t_end": 1.0, "snapshot_every": 1.0}
    if args.case == "dam-break":
        config["c0_factor"] = 20.0
    setup = scenes.build(args.case, config)
    m, params = setup.model, setup.params
    try:  # the driver redoes a chunk whose list overflowed, with a larger list, as a run does
        from jsph.driver import Driver

        driver = Driver.start(m, params, setup.dt, setup.state, length=max(1, min(args.warm, 200)))
        state = run_to(driver, setup.state, 0, args.warm)
        nbrs, t = driver.nbrs, args.warm * setup.dt
    except ImportError:  # before jsph.driver: one chunk on the list allocated at rest
        nbrs = neighbour_list(m, 0.0, setup.state.x, params)
        warm = make_chunk(m, args.warm)(setup.state, nbrs, 0.0, args.warm, params)
        state, nbrs, t = warm.state, warm.nbrs, warm.t
    if bool(nbrs.did_buffer_overflow):
        raise SystemExit(f"the list overflowed in the {args.warm} warm-up steps: the pieces would time a wrong list")
    n, g = m.n_fluid, m.n_ghosts
    devices = getattr(m.neighbours, "row_devices", 1)  # 1 before the rows were split (096101e)
    print(f"{args.case} dx = {args.dx} m: {n} fluid particles, {g} ghosts, {devices} row device(s)")

    def pass_only(state, idx):
        f, _ = fields(m, t, state, params, idx)
        return sum_rates(m.terms, pairs_of(m.neighbours, idx, 0, n, n + g), f, params.physics, m.kernel)

    def contact(s):
        ws_t = wl.wall_state(m.walls, t, params.walls, s.x.dtype)
        if "ws" in inspect.signature(wl.contact_acceleration).parameters:
            return wl.contact_acceleration(m.walls, ws_t, s.x, params.physics.c0)
        return wl.contact_acceleration(ws_t, s.x, m.walls.dx, params.physics.c0)  # before walls were chains

    # the fluid moved by 1.2 skins against the walls: a rebuild under every commit's rule (half
    # a skin of any point's displacement before commit bc45118, a skin of two points' after)
    shift = jnp.zeros_like(state.x).at[:, 0].add(1.2 * m.neighbours.skin)
    pieces = {
        "right-hand side": (jax.jit(lambda s, i: rhs(m, t, s, (params, i))), state, nbrs.idx),
        "  fields and ghost values": (jax.jit(lambda s, i: fields(m, t, s, params, i)[0]), state, nbrs.idx),
        "  fields + fluid pair pass": (jax.jit(pass_only), state, nbrs.idx),
        "  contact force": (jax.jit(contact), state),
        "check": (jax.jit(lambda s: check(m, t, s, params)), state),
        "list update, nothing moved": (jax.jit(lambda nb, x: updated_list(m, nb, t, x, params)), nbrs, state.x),
        "list rebuild": (
            jax.jit(lambda nb, x: updated_list(m, nb, t, x + shift, params)),
            nbrs,
            state.x,
        ),
        "point positions": (jax.jit(lambda x: point_positions(m, t, x, params)), state.x),
        "diagnostics": (jax.jit(lambda s: diagnostics(s, t, params, m.gravity, 0)), state),
        "observables": (jax.jit(lambda s: observables(m, t, s, params)), state),
    }
    if args.slots:
        from jsph.pairs import pair_sum
        from jsph.terms import point_values

        def slots_only(fn):
            def go(s, i):
                f, _ = fields(m, t, s, params, i)
                pts = point_values(f)
                rec = {k: a[:n] for k, a in pts.items()}
                return pair_sum(pairs_of(m.neighbours, i, 0, n, n + g), rec, pts, m.kernel, params.physics.eps, fn)

            return jax.jit(go)

        # the fields these read are the positions only: XLA leaves the ghost values out
        pieces["  fluid slots: x, y and r"] = (slots_only(lambda v: v.dx * v.dy + v.r), state, nbrs.idx)
        pieces["  fluid slots: and the kernel"] = (slots_only(lambda v: (v.w, v.grad)), state, nbrs.idx)
    if hasattr(nbrs, "rebuilds"):  # jsph's cell list counts its builds: the rebuild must be one
        f, *a = pieces["list rebuild"]
        if int(f(*a).rebuilds) != int(nbrs.rebuilds) + 1:
            raise SystemExit("the timed 'list rebuild' did not rebuild the list")
    print(f"{'piece':34s} {'min ms':>8s} {'median ms':>10s}")
    for name, (f, *a) in pieces.items():
        lo, med = timed(f, *a, calls=args.calls)
        print(f"{name:34s} {lo:8.2f} {med:10.2f}", flush=True)
    chunk = make_chunk(m, args.chunk)
    times = []
    for _ in range(max(3, args.calls // 5)):
        t0 = time.perf_counter()
        out = chunk(state, nbrs, float(t), args.chunk, params)
        jax.block_until_ready(out.state)
        times.append(1e3 * (time.perf_counter() - t0) / args.chunk)
    rebuilds = int(out.nbrs.rebuilds) - int(nbrs.rebuilds) if hasattr(nbrs, "rebuilds") else None
    print(
        f"{'one step of a ' + str(args.chunk) + '-step chunk':34s} {min(times[1:]):8.2f} "
        f"{statistics.median(times[1:]):10.2f}   ({rebuilds} rebuilds in the chunk)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
