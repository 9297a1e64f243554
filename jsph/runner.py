"""Running a scene: chunks of compiled steps, neighbour overflow, snapshots, failures.

:func:`run` drives a :class:`jsph.scenes.Setup` in Python: it schedules chunks of steps
(:class:`jsph.driver.Driver`, which owns the neighbour list and redoes a chunk that
overflowed it), and between chunks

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
from jsph.driver import Driver
from jsph.io import RunFile, read_attrs
from jsph.scenes import Setup, build, scene_from_toml
from jsph.solver import FAILURES, OK, State

log = logging.getLogger(__name__)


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
      observables: per-step records of the scene's observables (see :func:`observables_of`):
        ``t`` [K] and, where the scene has them, ``eta`` [K, gauges], ``runup`` [K],
        ``probes`` [K, probes] (moving-averaged), ``probes_raw``, ``force`` [K], ``p_max`` [K], ``moment`` [K].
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
    observables: dict
    snapshots: list
    redone_chunks: int
    capacity: int
    path: Optional[str]


def trailing_mean(raw: np.ndarray, tail: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Moving average over the last ``n`` samples of ``raw`` [K, ...], continuing from the
    ``tail`` of earlier samples (fewer than n at the start). Returns (mean [K, ...], new tail)."""
    if n <= 1:
        return raw, tail[:0]
    both = np.concatenate([tail, raw], axis=0)
    c = np.concatenate([np.zeros((1,) + both.shape[1:]), np.cumsum(both, axis=0)], axis=0)
    idx = np.arange(len(tail), len(both))
    lo = np.maximum(idx + 1 - n, 0)
    mean = (c[idx + 1] - c[lo]) / (idx + 1 - lo).reshape((-1,) + (1,) * (both.ndim - 1))
    return mean, both[-(n - 1) :]


def chunk_length(most: int, interval: int) -> int:
    """The steps of a compiled chunk: at most ``most``, and a near divisor of ``interval`` (the
    steps between snapshots or checkpoints), so that each interval is made of whole chunks.

    A chunk's masked steps (past the interval's end) still record the scene's observables, a
    good part of a step's cost where the wall's load line is long (the dam break on a wall at
    H/80): 243 steps in chunks of 200 scan 400 steps, in chunks of 122, 244.
    """
    pieces = -(-interval // most)  # ceil
    return -(-interval // pieces)


def _write_observables(f, obs, t: np.ndarray, rec: dict) -> None:
    for k, gauge in enumerate(obs.gauges):
        f.append(f"gauges/{gauge.name}/t", t)
        f.append(f"gauges/{gauge.name}/eta", rec["eta"][:, k])
        if "q" in rec and f.has(f"gauges/{gauge.name}/q"):  # a resumed file from before q has none
            f.append(f"gauges/{gauge.name}/q", rec["q"][:, k])
    for k, probe in enumerate(obs.probes):
        f.append(f"probes/{probe.name}/t", t)
        f.append(f"probes/{probe.name}/p", rec["probes"][:, k])
        if obs.probe_average > 1:
            f.append(f"probes/{probe.name}/p_raw", rec["probes_raw"][:, k])
    if obs.runup_wall is not None:
        f.append("runup/t", t)
        f.append("runup/eta", rec["runup"])
    if obs.wall_line is not None:
        f.append("wall/t", t)
        f.append("wall/force", rec["force"])
        f.append("wall/p_max", rec["p_max"])
        if f.has("wall/moment"):  # a resumed file from before the moment was recorded has none
            f.append("wall/moment", rec["moment"])


def run(
    setup: Setup,
    *,
    out: Optional[str] = None,
    progress: Optional[Callable[[float, int, int, float], None]] = None,
    keep_snapshots: bool = False,
    resume: bool = False,
) -> RunResult:
    """Runs ``setup`` to ``setup.t_end``.

    Args:
      setup: from :func:`jsph.scenes.build`.
      out: HDF5 file to write (see :mod:`jsph.io`), or None.
      progress: called after each chunk as ``progress(t, step, n_steps, steps_per_s)``.
      keep_snapshots: also return the snapshots in memory.
      resume: continue the run in ``out`` from its checkpoint (see :func:`resume`) instead
        of starting a new file.

    A checkpoint (the full state, the neighbour list's head-room and the records' place)
    is written to the file every ``checkpoint_every`` s of simulated time (default: at every
    snapshot), and when the run is interrupted (Ctrl-C) or goes unstable.
    """
    model, params = setup.model, setup.params
    dt = setup.dt
    n_total = int(round(setup.t_end / dt))
    per_snap = max(1, int(round(setup.snapshot_every / dt)))
    ckpt_every = setup.config.get("checkpoint_every") or setup.snapshot_every
    per_ckpt = max(1, int(round(ckpt_every / dt)))
    length = chunk_length(setup.config["chunk_steps"], min(per_snap, per_ckpt))
    eos = tait.Tait(float(params.physics.rho0), setup.c0, float(params.physics.gamma))
    obs = model.observers
    mult = model.neighbours.capacity_multiplier
    state, step, next_snap = setup.state, 0, per_snap
    probe_tail = np.zeros((0, len(obs.probes) if obs else 0))
    f = None
    if resume:
        if out is None:
            raise ValueError("resume needs the run file (out)")
        f = RunFile.reopen(out)
        ck = f.read_checkpoint()
        dtype = setup.state.x.dtype
        state = State(*(jax.numpy.asarray(ck[k], dtype) for k in ("x", "u", "rho")))
        step, next_snap, mult = ck["step"], ck["next_snapshot_step"], ck["capacity_multiplier"]
        if probe_tail.shape[1]:  # a scene without probes keeps its empty tail
            probe_tail = ck["probe_tail"].reshape((-1, probe_tail.shape[1]))
        f.truncate(step)
    elif out is not None:
        f = RunFile(
            out,
            {
                "scene": setup.scene,
                "scene_file": setup.scene_file,
                "config": setup.config,
                "dtype": setup.config["dtype"],
                "dx": setup.dx,
                "dt": dt,
                "c0": setup.c0,
                "n_particles": model.n_fluid,
                "n_ghosts": model.n_ghosts,
            },
        )
        if obs is not None:
            f.add_observers(obs, dt)
    driver = Driver.start(model, params, dt, state, step * dt, length=length, multiplier=mult)
    series = {k: [] for k in ("t",) + NAMES}
    obs_series: dict[str, list] = {}
    snaps: list = []

    def snapshot(t, s):
        p = np.asarray(tait.pressure(eos, s.rho))
        if f is not None:
            f.snapshot(t, s.x, s.u, s.rho, p)
        if keep_snapshots:
            snaps.append({"t": t, "x": np.asarray(s.x), "u": np.asarray(s.u), "rho": np.asarray(s.rho), "p": p})

    def checkpoint():
        if f is not None:
            f.write_checkpoint(state, step, step * dt, next_snap, driver.multiplier, probe_tail)
            f.flush()

    start = time.perf_counter()
    status, failure = "interrupted", None
    next_ckpt = (step // per_ckpt + 1) * per_ckpt
    if not resume:
        snapshot(0.0, state)
        checkpoint()
    try:
        while step < n_total:
            n_active = min(length, n_total - step, next_snap - step, next_ckpt - step)
            t_chunk = time.perf_counter()
            res = driver.advance(state, step, n_active)
            valid = np.asarray(res.valid)
            for k in series:
                series[k].append(np.asarray(getattr(res.diag, k))[valid])
            if obs is not None:
                rec = {k: np.asarray(v)[valid] for k, v in res.obs.items()}
                if "probes" in rec:
                    rec["probes_raw"] = rec["probes"]
                    rec["probes"], probe_tail = trailing_mean(rec["probes_raw"], probe_tail, obs.probe_average)
                rec["t"] = series["t"][-1]
                for k, v in rec.items():
                    obs_series.setdefault(k, []).append(v)
                if f is not None:
                    _write_observables(f, obs, rec["t"], rec)
            if f is not None:
                f.append_diagnostics({k: series[k][-1] for k in series})
            state = res.state
            taken = int(res.steps)
            step += taken
            t = step * dt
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
                checkpoint()
                break
            if step >= next_snap or step == n_total:
                snapshot(t, state)
                next_snap = step + per_snap
            if step >= next_ckpt or step == n_total:
                checkpoint()
                next_ckpt = step + per_ckpt
            if f is not None:
                f.set_attrs(wall_time_s=time.perf_counter() - start)
                f.flush()
            if progress is not None:
                progress(t, step, n_total, taken / max(time.perf_counter() - t_chunk, 1e-9))
        else:
            status = "completed"
    except KeyboardInterrupt:
        checkpoint()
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
    observed = {k: np.concatenate(v) for k, v in obs_series.items()}
    jax.block_until_ready(state)
    return RunResult(
        status, step * dt, step, state, wall, failure, diag, observed, snaps, driver.redone, driver.capacity, out
    )


def resume_setup(path: str, t_end: Optional[float] = None) -> Setup:
    """The :class:`Setup` of the run in ``path``, rebuilt from its configuration (optionally
    to a later ``t_end``, s), ready for ``run(setup, out=path, resume=True)``."""
    attrs = read_attrs(path)
    cfg = dict(attrs["config"])
    if t_end is not None:
        cfg["t_end"] = t_end
    # the scene file the run was built from, so a run of a user's scene file resumes too
    scene = scene_from_toml(attrs["scene_file"], path) if attrs.get("scene_file") else attrs["scene"]
    return build(scene, cfg)


def resume(
    path: str,
    *,
    t_end: Optional[float] = None,
    progress: Optional[Callable[[float, int, int, float], None]] = None,
    keep_snapshots: bool = False,
) -> RunResult:
    """Continues the run in ``path`` from its last checkpoint, in the same file.

    Records written after the checkpoint are dropped and made again, so the file ends as
    an uninterrupted run would (to round-off: the neighbour list is rebuilt, which may
    change the order of the sums).
    """
    setup = resume_setup(path, t_end)
    return run(setup, out=path, progress=progress, keep_snapshots=keep_snapshots, resume=True)
