"""Throughput benchmark: compile time, time per RK4 step, particle-steps/s, peak memory.

Each case runs in a fresh subprocess so its peak memory is its own. Cases:

- ``block``: a square block of still water, side 1 m, N ≈ n particles, in a walled tank;
- ``dam-break``: the dam-break scene at spacing dx (column 1 m × 2 m, tank 4 m, c0 = 20√(gH));
- ``soliton``, ``impact``: the flume scenes at spacing dx, observables included; a whole
  soliton run (``--sim-time``) also reports what its speed bought: the crest height at 2 m
  and the celerity's error, from its own gauges (:func:`soliton_accuracy`);
- ``block-jaxmd``: the reference, the same block stepped by a plain jax-md WC-SPH RK4 step
  written the textbook way (:func:`reference_block`): jax-md ``Sparse`` list, ``[P, 2]`` pair
  arrays, ``segment_sum``, continuity + pressure + Rusanov + gravity, no walls. It times
  what jsph's layout (one pass, column by column, structure of arrays) buys on the device.

A chunk of steps from rest never rebuilds its neighbour list, so the rebuild is timed on
its own (``rebuild_s``, a forced rebuild) and charged to every step as
``rebuild_s / rebuild_every``, with ``rebuild_every`` = skin / (2 δt · 0.1 c0): a point
moving at a tenth of the sound speed, the largest flow speed a weakly compressible run
allows, crosses half the skin in that many steps. ``s_per_step`` includes that share.

With ``sim_time`` (``--sim-time T``) a scene is instead run from t = 0 for T simulated
seconds and timed whole: ``wall_s_per_sim_s`` is the measured wall time over T, rebuilds
and host round trips included, and ``rebuilds`` the number the list really did.
"""

from __future__ import annotations

import json
import math
import os
import resource
import subprocess
import sys
import time

import numpy as np

KEYS = (
    "case",
    "n_particles",
    "dx",
    "dtype",
    "device",
    "format",
    "compile_s",
    "s_per_step",
    "particle_steps_per_s",
    "pair_interactions_per_s",
    "wall_s_per_sim_s",
    "peak_mem_mb",
    "rebuild_s",
    "rebuild_every",
    "mem_per_particle_kb",
    "sim_time",
    "rebuilds",
    "redone_chunks",
    "chunk_mem_per_particle_kb",
    "force_pass_s",
    "force_pass_pairs_per_s",
)

# A flow at a tenth of the sound speed: the bound of weak compressibility.
MAX_MACH = 0.1

# Gauges of the soliton case (m from the piston): its whole run (``--sim-time``) reports the
# crest at 2 m and the celerity over the gauges the crest has passed.
SOLITON_GAUGES = (0.5, 1.0, 1.5, 2.0)


def _chunk_memory_kb(chunk, args, n_particles: int):
    """Memory (kB per fluid particle) of one compiled chunk of steps, by XLA's own count:
    its arguments (state, neighbour list, parameters), outputs and temporaries, less what
    outputs share with arguments. None where the backend does not say."""
    try:
        ma = chunk.lower(*args).compile().memory_analysis()
        total = ma.argument_size_in_bytes + ma.output_size_in_bytes + ma.temp_size_in_bytes - ma.alias_size_in_bytes
    except (AttributeError, NotImplementedError, TypeError):
        return None
    return total / 1024.0 / n_particles


def _seconds_per_call(f, *args, calls: int) -> float:
    """Seconds per call of the jitted ``f(*args)``, over ``calls`` calls after one to compile."""
    import jax

    jax.block_until_ready(f(*args))
    t0 = time.perf_counter()
    for _ in range(calls):
        jax.block_until_ready(f(*args))
    return (time.perf_counter() - t0) / calls


def _force_pass_seconds(model, state, params, nbrs) -> float:
    """Seconds per force pass: one right-hand side (wall and ghost values, every pair term,
    the walls' contact force), compiled alone and timed over five calls."""
    import jax

    from jsph.solver import rhs

    f = jax.jit(lambda st, idx: rhs(model, 0.0, st, (params, idx)))
    return _seconds_per_call(f, state, nbrs.idx, calls=5)


def _rebuild_seconds(update, nbrs, x_box, skin: float) -> float:
    """Seconds per forced rebuild of ``nbrs``: every point moved by 0.6 skin and back (two
    rebuilds per call, timed over three calls after compiling)."""
    import jax

    shift = jax.numpy.zeros_like(x_box).at[:, 0].add(0.6 * skin)
    rebuild = jax.jit(lambda nb, x: update(update(nb, x + shift), x))
    return _seconds_per_call(rebuild, nbrs, x_box, calls=3) / 2


def measure(
    case: str,
    n: int | None,
    dx: float | None,
    steps: int,
    fmt: str,
    dtype: str = "float32",
    cfl: float | None = None,
    sim_time: float | None = None,
    overrides: dict | None = None,
) -> dict:
    """Times ``steps`` RK4 steps of one case in this process (at the scene's CFL unless ``cfl``),
    or, with ``sim_time`` (s), a whole run of that length from t = 0 in chunks of ``steps``;
    ``overrides`` are scene keys set as ``jsph run --set`` sets them (``skin_over_dx``, ...)."""
    import jax

    from jsph import scenes
    from jsph.driver import Driver, make_chunk, neighbour_list, updated_list

    common = {"neighbour_format": fmt, "dtype": dtype, "t_end": 1.0, "snapshot_every": 1.0}
    if cfl is not None:
        common["cfl"] = cfl
    common.update(overrides or {})
    if case == "block":
        dx = 1.0 / math.sqrt(n)
        setup = scenes.build("still-water", {**common, "length": 1.0, "h": 1.0, "dx": dx})
    elif case == "dam-break":
        setup = scenes.build("dam-break", {**common, "dx": dx, "c0_factor": 20.0})
    elif case == "soliton":
        setup = scenes.build(case, {**common, "dx": dx, "gauges": list(SOLITON_GAUGES)})
    elif case == "impact":
        setup = scenes.build(case, {**common, "dx": dx})
    else:
        raise ValueError(f"bench case {case!r}: allowed block, dam-break, soliton, impact")
    m = setup.model
    nbrs = neighbour_list(m, 0.0, setup.state.x, setup.params)
    # counted on the device: a host copy of the table would count in the peak memory
    senders = m.n_fluid + m.n_ghosts
    if fmt == "cells":
        pairs = int(jax.numpy.sum(nbrs.idx.fluid < senders))
    elif fmt == "dense":
        pairs = int(jax.numpy.sum(nbrs.idx[: m.n_fluid] < senders))
    else:
        pairs = int(jax.numpy.sum((nbrs.idx[0] < m.n_fluid) & (nbrs.idx[1] < senders)))
    chunk = make_chunk(m, steps, donate_list=True)  # as the driver does
    t0 = time.perf_counter()
    out = chunk(setup.state, nbrs, 0.0, steps, setup.params)
    jax.block_until_ready(out.state)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    out = chunk(out.state, out.nbrs, steps * setup.dt, steps, setup.params)
    jax.block_until_ready(out.state)
    run = time.perf_counter() - t0
    # the list passed in was donated to the chunk: go on with the one it returned
    chunk_kb = _chunk_memory_kb(chunk, (out.state, out.nbrs, 0.0, steps, setup.params), m.n_fluid)
    rebuild_s = _rebuild_seconds(
        lambda nb, x: updated_list(m, nb, 0.0, x, setup.params), out.nbrs, out.state.x, m.neighbours.skin
    )
    force_s = _force_pass_seconds(m, out.state, setup.params, out.nbrs)
    rebuild_every = max(1.0, m.neighbours.skin / (2.0 * setup.dt * MAX_MACH * setup.c0))
    s_step = run / steps + rebuild_s / rebuild_every
    rebuilds = redone = None
    if sim_time is not None:
        driver = Driver.start(m, setup.params, setup.dt, setup.state, length=steps, chunk=chunk)
        gauges = [] if case == "soliton" else None
        wall, n_steps, rebuilds, redone, out = _timed_run(driver, setup.state, sim_time, gauges)
        s_step = wall / n_steps
        if rebuilds is not None:
            rebuild_every = n_steps / max(rebuilds, 1)
    n_fluid = m.n_fluid
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return {
        "case": case,
        "n_particles": n_fluid,
        "n_ghosts": m.n_ghosts,
        "dx": setup.dx,
        "dtype": dtype,
        "device": jax.devices()[0].device_kind,
        "format": fmt,
        "row_devices": m.neighbours.row_devices,
        "compile_s": max(first - run, 0.0),
        "s_per_step": s_step,
        "particle_steps_per_s": n_fluid / s_step,
        "pair_interactions_per_s": 4 * pairs / s_step,
        "wall_s_per_sim_s": s_step / setup.dt,
        "peak_mem_mb": peak,
        "rebuild_s": rebuild_s,
        "rebuild_every": rebuild_every,
        "mem_per_particle_kb": None,
        "overflowed": bool(out.nbrs.did_buffer_overflow),
        "cfl": float(setup.config.cfl),
        "sim_time": sim_time,
        "rebuilds": rebuilds,
        "redone_chunks": redone,
        "chunk_mem_per_particle_kb": chunk_kb,
        "force_pass_s": force_s,
        "force_pass_pairs_per_s": pairs / force_s,
        "overrides": dict(overrides or {}),
        **(soliton_accuracy(setup, gauges) if sim_time is not None and case == "soliton" else {}),
    }


def soliton_accuracy(setup, gauges: list) -> dict:
    """What a soliton run's speed bought: the crest height at 2 m over a (a sech² fitted over
    its passage, :func:`jsph.analysis.sech2_fit`) and the celerity's error against
    c = √(g(h + a)) (Lu et al. 2021, eq. 16) from the crest times at the gauges
    :data:`SOLITON_GAUGES`, read off the run's own records (``gauges``: (t [K], η [K, 4])
    per chunk). Gauges the crest has not passed by the run's end are left out (None)."""
    from jsph import analysis
    from jsph import wavemaker as wm

    cfg = setup.config
    a, h, length = float(cfg.a), float(cfg.h), float(cfg.length)
    t = np.concatenate([tt for tt, _ in gauges])
    eta = np.concatenate([e for _, e in gauges])
    width = cfg.soliton_width
    t_wall = wm.solitary_crest_time(length, a, h, width=width)
    crests = {}
    for k, x in enumerate(SOLITON_GAUGES):
        # passed: the crest is due a quarter of its width in time before the run ends
        if wm.solitary_crest_time(x, a, h, width=width) + 0.25 < t[-1]:
            crests[x] = analysis.sech2_fit(t, eta[:, k], h, before=t_wall)
    c16 = float(wm.solitary_celerity(a, h))
    passed = sorted(crests)
    celerity = (
        analysis.celerity(np.array(passed), np.array([crests[x][1] for x in passed])) if len(passed) > 1 else None
    )
    return {
        "crest_2m_over_a": crests[2.0][0] / a if 2.0 in crests else None,
        "celerity_m_s": celerity,
        "celerity_error": None if celerity is None else celerity / c16 - 1.0,
        "celerity_gauges_m": passed,
    }


def _timed_run(driver, state, sim_time: float, gauges: list | None = None):
    """Runs ``driver`` from ``state`` at t = 0 for ``sim_time`` (s) in chunks of its length,
    timed whole; with a list ``gauges``, appends each chunk's gauge records (t [K] (s), η [K, n] (m))
    to it (copied to the host in the timing, as a run records them).

    Returns (wall s, steps, list rebuilds during the run — None for a list that does not
    count them, jax-md's —, chunks redone after an overflow, last chunk's output). A chunk that
    overflows the list is redone with a larger one by the driver (its compilation then counts
    in the wall time). Stops early if a step fails.
    """
    import jax

    n_total = max(1, int(round(sim_time / float(driver.dt))))
    step, rebuilds = 0, 0
    t0 = time.perf_counter()
    while step < n_total:
        before = int(getattr(driver.nbrs, "rebuilds", 0))
        redone = driver.redone
        out = driver.advance(state, step, min(driver.length, n_total - step))
        jax.block_until_ready(out.state)
        if driver.redone > redone:
            before = 1  # a fresh list counts its own build
        rebuilds += int(getattr(out.nbrs, "rebuilds", 0)) - before
        if gauges is not None:
            taken = int(out.steps)
            times = (step + 1 + np.arange(taken)) * float(driver.dt)
            gauges.append((times, np.asarray(out.obs["eta"])[np.asarray(out.valid)]))
        state, step = out.state, step + int(out.steps)
        if int(out.failure.code) != 0:
            break
    counted = hasattr(driver.nbrs, "rebuilds")
    return time.perf_counter() - t0, max(step, 1), rebuilds if counted else None, driver.redone, out


def reference_block(n: int, steps: int) -> dict:
    """Times ``steps`` RK4 steps of the plain jax-md reference on a block of about ``n`` particles.

    Same kernel (truncated Gaussian, ε = 1.33 δx, support 3ε), skin δx/2, c0 = 10√(gH) and
    CFL 0.5 as the ``block`` case; float32. The list is updated after every step (jax-md
    rebuilds it past half the skin; from rest it does not), and a forced rebuild is timed
    and charged as in :func:`measure`.
    """
    import jax
    import jax.numpy as jnp
    import numpy as np
    from jax_md import partition, space

    from jsph.integrate import rk4_step
    from jsph.kernels import truncated_gaussian

    side = int(round(math.sqrt(n)))
    dx = 1.0 / side
    eps, rho0, g = 1.33 * dx, 1000.0, 9.81
    c0 = 10.0 * math.sqrt(g * 1.0)
    dt = 0.5 * eps / c0
    kernel = truncated_gaussian()
    grid = (np.stack(np.meshgrid(np.arange(side), np.arange(side), indexing="ij"), -1).reshape(-1, 2) + 0.5) * dx
    x0 = jnp.asarray(grid + 4.0 * eps, jnp.float32)
    box = 1.0 + 8.0 * eps
    displacement, _ = space.free()
    fns = partition.neighbor_list(
        displacement, box, r_cutoff=3.0 * eps, dr_threshold=0.5 * dx, format=partition.Sparse, capacity_multiplier=1.25
    )
    mass = jnp.full((side * side,), rho0 * dx * dx, jnp.float32)

    def rhs(t, y, idx):
        x, u, rho = y
        j, i = idx[0], idx[1]
        real = (i < x.shape[0]) & (j < x.shape[0])
        i, j = jnp.where(real, i, 0), jnp.where(real, j, 0)
        d = x[j] - x[i]
        r = jnp.sqrt(jnp.sum(d**2, axis=-1) + 1e-12)
        grad = (kernel.grad_factor(r, eps) * real)[:, None] * d
        vol = mass / rho
        p = rho0 * c0**2 / 7.0 * ((rho / rho0) ** 7 - 1.0)
        c = c0 * (rho / rho0) ** 3
        cont = -rho[i] * jnp.sum((u[j] - u[i]) * grad, axis=-1) * vol[j]
        rus = jnp.maximum(c[i], c[j]) * (rho[j] - rho[i]) * jnp.sum(d * grad, axis=-1) / r * vol[j]
        drho = jax.ops.segment_sum(cont + rus, i, x.shape[0])
        force = -((p[i] + p[j]) * vol[j] / rho[i])[:, None] * grad
        du = jax.ops.segment_sum(force, i, x.shape[0]) + jnp.asarray([0.0, -g], jnp.float32)
        return u, du, drho

    @jax.jit
    def chunk(y, nbrs):
        def one(carry, _):
            y, nbrs = carry
            y = rk4_step(rhs, 0.0, y, jnp.float32(dt), nbrs.idx)
            return (y, nbrs.update(y[0])), None

        return jax.lax.scan(one, (y, nbrs), None, length=steps)[0]

    with jax.numpy_rank_promotion("allow"):
        nbrs = fns.allocate(x0)
        y = (x0, jnp.zeros_like(x0), jnp.full((x0.shape[0],), rho0, jnp.float32))
        t0 = time.perf_counter()
        jax.block_until_ready(chunk(y, nbrs))
        first = time.perf_counter() - t0
        t0 = time.perf_counter()
        y, nbrs = jax.block_until_ready(chunk(y, nbrs))
        run = time.perf_counter() - t0
        rebuild_s = _rebuild_seconds(lambda nb, x: nb.update(x), nbrs, y[0], 0.5 * dx)
        force_s = _seconds_per_call(jax.jit(lambda y, idx: rhs(0.0, y, idx)), y, nbrs.idx, calls=5)
    idx = np.asarray(nbrs.idx)
    pairs = int(np.sum((idx[0] < x0.shape[0]) & (idx[1] < x0.shape[0])))
    rebuild_every = max(1.0, 0.5 * dx / (2.0 * dt * MAX_MACH * c0))
    s_step = run / steps + rebuild_s / rebuild_every
    return {
        "case": "block-jaxmd",
        "n_particles": int(x0.shape[0]),
        "n_ghosts": 0,
        "dx": dx,
        "dtype": "float32",
        "device": jax.devices()[0].device_kind,
        "format": "jax-md sparse",
        "compile_s": max(first - run, 0.0),
        "s_per_step": s_step,
        "particle_steps_per_s": x0.shape[0] / s_step,
        "pair_interactions_per_s": 4 * pairs / s_step,
        "wall_s_per_sim_s": s_step / dt,
        "peak_mem_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "rebuild_s": rebuild_s,
        "rebuild_every": rebuild_every,
        "mem_per_particle_kb": None,
        "overflowed": bool(nbrs.did_buffer_overflow),
        "cfl": 0.5,
        "sim_time": None,
        "rebuilds": None,
        "redone_chunks": None,
        "chunk_mem_per_particle_kb": None,
        "force_pass_s": force_s,
        "force_pass_pairs_per_s": pairs / force_s,
    }


def main(
    cases, n=None, dx=None, steps=5, formats=("cells", "dense"), cfl=None, sim_time=None, overrides=None
) -> list[dict]:
    """Runs every case and format in a subprocess; prints a table; returns the records.
    ``overrides``: scene keys for every case (see :func:`measure`).

    ``mem_per_particle_kb`` is the growth of peak memory per particle between the
    smallest and the largest block of the same format (JAX's own footprint cancels);
    the time-per-step slope is a least-squares fit of log s/step on log N over the blocks.
    """
    jobs = []
    for case in cases:
        if case == "block":
            for nn in n or [10_000, 100_000, 400_000]:
                jobs += [(case, nn, None, f) for f in formats]
        elif case == "block-jaxmd":
            jobs += [(case, nn, None, "jax-md sparse") for nn in n or [10_000, 100_000]]
        else:
            default = {"dam-break": 0.01, "soliton": 0.01, "impact": 0.02}[case]
            jobs += [(case, None, dx or default, f) for f in formats]
    records = []
    print(
        f"{'case':10s} {'format':6s} {'N':>8s} {'compile s':>9s} {'s/step':>9s} {'part-steps/s':>12s} "
        f"{'pairs/s':>9s} {'wall s/sim s':>12s} {'peak MB':>8s} {'pass s':>8s} {'pass pairs/s':>12s}"
    )
    for case, nn, d, fmt in jobs:
        if case == "block-jaxmd":
            call = f"reference_block({nn!r}, {steps})"
        else:
            run = sim_time if case != "block" else None
            call = (
                f"measure({case!r}, {nn!r}, {d!r}, {steps}, {fmt!r}, cfl={cfl!r}, sim_time={run!r}, "
                f"overrides={overrides!r})"
            )
        code = f"import json,sys; from jsph.bench import measure, reference_block; print(json.dumps({call}))"
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=os.environ.copy())
        if proc.returncode != 0:
            last = (proc.stderr.strip().splitlines() or [""])[-1]
            config_error = last.startswith("jsph.config.ConfigError: ")
            why = last.removeprefix("jsph.config.ConfigError: ") if config_error else "\n" + proc.stderr[-2000:]
            print(f"{case} {fmt} N={nn}: failed: {why}")
            continue
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        records.append(r)
        print(
            f"{r['case']:10s} {r['format']:6s} {r['n_particles']:8d} {r['compile_s']:9.2f} {r['s_per_step']:9.4f} "
            f"{r['particle_steps_per_s']:12.3g} {r['pair_interactions_per_s']:9.3g} {r['wall_s_per_sim_s']:12.1f} "
            f"{r['peak_mem_mb']:8.0f} {r['force_pass_s']:8.4f} {r['force_pass_pairs_per_s']:12.3g}",
            flush=True,
        )
        if r.get("crest_2m_over_a") is not None or r.get("celerity_error") is not None:
            crest, cel = r.get("crest_2m_over_a"), r.get("celerity_error")
            print(
                f"{'':10s} crest at 2 m {'-' if crest is None else f'{crest:.3f}'} a; celerity "
                f"{'-' if cel is None else f'{100 * cel:+.2f} %'} against √(g(h + a)) "
                f"(gauges {', '.join(f'{x:g}' for x in r['celerity_gauges_m'])} m)",
                flush=True,
            )
    for fmt in formats:
        blocks = [r for r in records if r["case"] == "block" and r["format"] == fmt]
        blocks.sort(key=lambda r: r["n_particles"])
        if len(blocks) >= 2:
            a, b = blocks[0], blocks[-1]
            per = (b["peak_mem_mb"] - a["peak_mem_mb"]) * 1024.0 / (b["n_particles"] - a["n_particles"])
            for r in blocks:
                r["mem_per_particle_kb"] = per
            logs = [(math.log(r["n_particles"]), math.log(r["s_per_step"])) for r in blocks]
            mx, my = sum(x for x, _ in logs) / len(logs), sum(y for _, y in logs) / len(logs)
            slope = sum((x - mx) * (y - my) for x, y in logs) / sum((x - mx) ** 2 for x, _ in logs)
            chunk_kb = ", ".join(f"{r['chunk_mem_per_particle_kb'] or float('nan'):.2f}" for r in blocks)
            print(
                f"{fmt}: peak memory growth {per:.2f} kB per particle; compiled chunk {chunk_kb} kB per particle; "
                f"time per step ~ N^{slope:.2f} (least squares over {len(blocks)} sizes)"
            )
    return records
