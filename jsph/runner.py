"""Running a scene: chunks of compiled steps, neighbour overflow, snapshots, failures.

:func:`run` drives a :class:`jsph.scenes.Setup` in Python: it allocates the neighbour
list, runs chunks of steps (:func:`jsph.solver.make_chunk`), and between chunks

- redoes a chunk whose neighbour list overflowed, from its first state, with a larger list
  (never a silently wrong result, never lost state);
- appends the diagnostics and writes the snapshots that fell due, and flushes the file;
- stops at the first failed step (non-finite state, density out of band, a particle out of
  the domain) with status ``unstable``, saying when and where, keeping all written so far.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Optional

import jax
import numpy as np

from jsph import eos as tait
from jsph.diagnostics import NAMES
from jsph.io import RunFile
from jsph.neighbours import allocate, neighbour_fns, to_box
from jsph.scenes import Setup
from jsph.solver import FAILURES, OK, Model, State, make_chunk, point_positions

log = logging.getLogger(__name__)

MAX_REDOS = 20


@dataclass
class RunResult:
    """What a run produced.

    Attributes:
      status: "completed", "unstable" or "interrupted".
      t: simulated time reached (s).
      steps: time steps taken.
      state: last good state.
      wall_time_s: wall-clock time of the run (s).
      failure: a sentence saying when and where the run failed, or None.
      diagnostics: per-step series, keys t and :data:`jsph.diagnostics.NAMES`.
      snapshots: list of dicts (t, x, u, rho, p) when kept in memory.
      redone_chunks: chunks redone after a neighbour-list overflow.
      capacity: final neighbour-list capacity (slots per row, or pairs).
      path: the HDF5 file, if any.
    """

    status: str
    t: float
    steps: int
    state: State
    wall_time_s: float
    failure: Optional[str]
    diagnostics: dict
    snapshots: list
    redone_chunks: int
    capacity: int
    path: Optional[str]


def _allocate(model: Model, fns, t: float, state: State, params):
    x = point_positions(model, t, state.x, params)
    return allocate(fns, to_box(model.neighbours, x))


def run(
    setup: Setup,
    *,
    out: Optional[str] = None,
    progress: Optional[Callable[[float, int, int, float], None]] = None,
    keep_snapshots: bool = False,
) -> RunResult:
    """Runs ``setup`` to ``setup.t_end``.

    Args:
      setup: from :func:`jsph.scenes.build`.
      out: HDF5 file to write (see :mod:`jsph.io`), or None.
      progress: called after each chunk as ``progress(t, step, n_steps, steps_per_s)``.
      keep_snapshots: also return the snapshots in memory.
    """
    model, params = setup.model, setup.params
    dt = setup.dt
    n_total = int(round(setup.t_end / dt))
    per_snap = max(1, int(round(setup.snapshot_every / dt)))
    length = min(setup.config["chunk_steps"], per_snap)
    chunk = make_chunk(model, length)
    eos = tait.Tait(float(params.physics.rho0), setup.c0, float(params.physics.gamma))

    fns = neighbour_fns(model.neighbours, model.n_fluid, model.n_ghosts)
    state = setup.state
    nbrs = _allocate(model, fns, 0.0, state, params)
    series = {k: [] for k in ("t",) + NAMES}
    snaps: list = []
    f = None
    if out is not None:
        f = RunFile(
            out,
            {
                "scene": setup.scene,
                "config": setup.config,
                "dtype": setup.config["dtype"],
                "dx": setup.dx,
                "dt": dt,
                "c0": setup.c0,
                "n_particles": model.n_fluid,
                "n_ghosts": model.n_ghosts,
            },
        )

    def snapshot(t, s):
        p = np.asarray(tait.pressure(eos, s.rho))
        if f is not None:
            f.snapshot(t, s.x, s.u, s.rho, p)
        if keep_snapshots:
            snaps.append({"t": t, "x": np.asarray(s.x), "u": np.asarray(s.u), "rho": np.asarray(s.rho), "p": p})

    start = time.perf_counter()
    step, status, failure, redone = 0, "completed", None, 0
    mult = model.neighbours.capacity_multiplier
    next_snap = per_snap
    snapshot(0.0, state)
    try:
        while step < n_total:
            n_active = min(length, n_total - step, next_snap - step)
            t_chunk = time.perf_counter()
            res = chunk(state, nbrs, step * dt, n_active, params)
            if bool(res.nbrs.did_buffer_overflow):
                redone += 1
                if redone > MAX_REDOS:
                    raise RuntimeError("neighbour list kept overflowing; the run is stopped")
                mult *= 1.5
                fns = neighbour_fns(model.neighbours._replace(capacity_multiplier=mult), model.n_fluid, model.n_ghosts)
                nbrs = _allocate(model, fns, step * dt, state, params)
                log.info(
                    "neighbour list overflowed at t=%.4f s; redoing the chunk with capacity %s",
                    step * dt,
                    nbrs.idx.shape,
                )
                continue
            valid = np.asarray(res.valid)
            for k in series:
                series[k].append(np.asarray(getattr(res.diag, k))[valid])
            state, nbrs = res.state, res.nbrs
            taken = int(res.steps)
            step += taken
            t = step * dt
            if f is not None:
                f.append_diagnostics({k: series[k][-1] for k in series})
            code = int(res.failure.code)
            if code != OK:
                k = int(res.failure.particle)
                xf = np.asarray(res.failure.x)
                failure = (
                    f"unstable at t = {float(res.failure.t):.6g} s (step {step + 1}): {FAILURES[code]}; "
                    f"first at particle {k}, x = ({xf[0]:.4g}, {xf[1]:.4g}) m"
                )
                log.warning(failure)
                status = "unstable"
                snapshot(t, state)
                break
            if step >= next_snap or step == n_total:
                snapshot(t, state)
                next_snap = step + per_snap
            if f is not None:
                f.set_attrs(wall_time_s=time.perf_counter() - start)
                f.flush()
            if progress is not None:
                progress(t, step, n_total, taken / max(time.perf_counter() - t_chunk, 1e-9))
    except KeyboardInterrupt:
        status = "interrupted"
        raise
    finally:
        wall = time.perf_counter() - start
        if f is not None:
            attrs = {"status": status, "wall_time_s": wall, "steps": step}
            if failure:
                attrs["failure"] = failure
            f.set_attrs(**attrs)
            f.close()
    diag = {k: (np.concatenate(v) if v else np.zeros(0)) for k, v in series.items()}
    jax.block_until_ready(state)
    return RunResult(status, step * dt, step, state, wall, failure, diag, snaps, redone, int(nbrs.idx.shape[-1]), out)
