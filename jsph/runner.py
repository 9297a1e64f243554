"""Running a scene: chunks of compiled steps, neighbour overflow, snapshots, failures.

:func:`run` drives a :class:`jsph.scenes.Setup` in Python: it schedules chunks of steps
(:class:`jsph.driver.Driver`, which owns the neighbour list and redoes a chunk that
overflowed it), and between chunks

- appends the diagnostics and writes the snapshots that fell due, and flushes the file;
- stops at the first failed step (non-finite state, density out of band, a particle out of
  the domain) with status ``unstable``, saying when and where, keeping all written so far.
"""

from __future__ import annotations

import json
import logging
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Optional

import jax
import numpy as np

from jsph import eos as tait
from jsph import observables
from jsph.diagnostics import NAMES
from jsph.driver import Driver
from jsph.io import RunFile, read_attrs, read_diagnostics, read_final_state, read_observed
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
      observables: per-step records of the scene's observables (see :mod:`jsph.observables`):
        ``t`` [K] and, where the scene has them, ``eta`` [K, gauges], ``runup`` [K],
        ``probes`` [K, probes] (moving-averaged), ``probes_raw``, ``force`` [K], ``p_max`` [K], ``moment`` [K],
        ``reaction`` [K, walls, 3] (fx, fy (N/m), moment (N m/m) of each recorded wall, the mean
        over the step that ended at t).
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


def chunk_length(most: int, interval: int) -> int:
    """The steps of a compiled chunk: at most ``most``, and a near divisor of ``interval`` (the
    steps between snapshots or checkpoints), so that each interval is made of whole chunks.

    A chunk's masked steps (past the interval's end) still record the scene's observables, a
    good part of a step's cost where the wall's load line is long (the dam break on a wall at
    H/80): 243 steps in chunks of 200 scan 400 steps, in chunks of 122, 244.
    """
    pieces = -(-interval // most)  # ceil
    return -(-interval // pieces)


@dataclass(frozen=True)
class Schedule:
    """When a run does what, in steps of δt.

    Attributes:
      n_total: steps to ``t_end``.
      per_snapshot: steps between snapshots.
      per_checkpoint: steps between checkpoints.
      length: steps of a compiled chunk (:func:`chunk_length`).
      first_snapshot: the step of the first snapshot after the initial one
        (``snapshot_start``; default ``per_snapshot``).
    """

    n_total: int
    per_snapshot: int
    per_checkpoint: int
    length: int
    first_snapshot: int

    @classmethod
    def of(cls, setup: Setup) -> Schedule:
        dt = setup.dt
        per_snap = max(1, int(round(setup.snapshot_every / dt)))
        ckpt_every = setup.config.checkpoint_every or setup.snapshot_every
        per_ckpt = max(1, int(round(ckpt_every / dt)))
        length = chunk_length(setup.config.chunk_steps, min(per_snap, per_ckpt))
        start = setup.config.snapshot_start
        first = per_snap if start is None else max(1, int(round(start / dt)))
        return cls(int(round(setup.t_end / dt)), per_snap, per_ckpt, length, first)

    def next_chunk(self, step: int, next_snapshot: int, next_checkpoint: int) -> int:
        """Steps of the chunk from ``step``: up to the chunk's length, the end, or the next
        snapshot or checkpoint, whichever comes first."""
        return min(self.length, self.n_total - step, next_snapshot - step, next_checkpoint - step)


class Recorder:
    """What a run keeps: the per-step series (diagnostics, observables with the probes'
    moving average), the snapshots and checkpoints, in memory and in the HDF5 file.

    ``Recorder.open`` starts the file (or reopens it to resume); :meth:`record` takes a
    chunk's records; :meth:`close` writes the run's status; :meth:`series` returns what was
    kept, as :class:`RunResult` holds it.
    """

    def __init__(self, setup: Setup, f: Optional[RunFile], keep_snapshots: bool, probe_tail: Optional[np.ndarray]):
        params = setup.params
        self.file = f
        self.observers = setup.model.observers
        self.eos = tait.Tait(float(params.physics.rho0), setup.c0, float(params.physics.gamma))
        self.keep_snapshots = keep_snapshots
        self.kinds = observables.recorded(self.observers)
        self.series_layout = observables.layout(self.observers, setup.dt)
        self.carries = {k.name: k.carry0(self.observers) for k in self.kinds}
        if "probes" in self.carries and probe_tail is not None:
            self.carries["probes"] = probe_tail
        self.diagnostics: dict[str, list] = {k: [] for k in ("t",) + NAMES}
        self.observed: dict[str, list] = {}
        self.snapshots: list = []

    @classmethod
    def open(
        cls, setup: Setup, out: Optional[str], keep_snapshots: bool, resume: bool
    ) -> tuple[Recorder, State, int, int, float]:
        """A recorder for ``setup`` writing to ``out`` (or None), and where the run starts:
        (recorder, state, step, next snapshot's step, the neighbour list's head-room)."""
        model = setup.model
        obs = model.observers
        state, step, mult = setup.state, 0, model.neighbours.capacity_multiplier
        next_snap = Schedule.of(setup).first_snapshot
        tail = None
        f = None
        if resume:
            if out is None:
                raise ValueError("resume needs the run file (out)")
            f = RunFile.reopen(out)
            ck = f.read_checkpoint()
            dtype = setup.state.x.dtype
            state = State(*(jax.numpy.asarray(ck[k], dtype) for k in ("x", "u", "rho")))
            step, next_snap, mult = ck["step"], ck["next_snapshot_step"], ck["capacity_multiplier"]
            if obs is not None and obs.probes:  # a scene without probes keeps its empty tail
                tail = ck["probe_tail"].reshape((-1, obs.probe_columns))
            f.truncate(step)
        elif out is not None:
            f = RunFile(
                out,
                {
                    "scene": setup.scene,
                    "scene_file": setup.scene_file,
                    "config": setup.config,
                    "dtype": setup.config.dtype,
                    "dx": setup.dx,
                    "dt": setup.dt,
                    "c0": setup.c0,
                    "n_particles": model.n_fluid,
                    "n_ghosts": model.n_ghosts,
                },
            )
        recorder = cls(setup, f, keep_snapshots, tail)
        if f is not None and not resume:
            f.add_series(recorder.series_layout)
        return recorder, state, step, next_snap, mult

    def record(self, res) -> None:
        """Appends the valid steps of a chunk's result (:meth:`jsph.driver.Driver.advance`)."""
        valid = np.asarray(res.valid)
        for k in self.diagnostics:
            self.diagnostics[k].append(np.asarray(getattr(res.diag, k))[valid])
        obs, f = self.observers, self.file
        if obs is not None:
            rec = {k: np.asarray(v)[valid] for k, v in res.obs.items()}
            for kind in self.kinds:
                rec, self.carries[kind.name] = kind.finish(obs, rec, self.carries[kind.name])
            rec["t"] = self.diagnostics["t"][-1]
            for k, v in rec.items():
                self.observed.setdefault(k, []).append(v)
            if f is not None:
                f.append_series(self.series_layout, rec["t"], rec)
        if f is not None:
            f.append_diagnostics({k: v[-1] for k, v in self.diagnostics.items()})

    def snapshot(self, t: float, s: State) -> None:
        p = np.asarray(tait.pressure(self.eos, s.rho))
        if self.file is not None:
            self.file.snapshot(t, s.x, s.u, s.rho, p)
        if self.keep_snapshots:
            self.snapshots.append(
                {"t": t, "x": np.asarray(s.x), "u": np.asarray(s.u), "rho": np.asarray(s.rho), "p": p}
            )

    def checkpoint(self, state: State, step: int, t: float, next_snap: int, multiplier: float) -> None:
        if self.file is not None:
            tail = self.carries.get("probes", np.zeros((0, 0)))
            self.file.write_checkpoint(state, step, t, next_snap, multiplier, tail)
            self.file.flush()

    def progress(self, wall_s: float) -> None:
        """The file's wall time so far, flushed (after each chunk)."""
        if self.file is not None:
            self.file.set_attrs(wall_time_s=wall_s)
            self.file.flush()

    def close(self, status: str, wall_s: float, steps: int, failure: Optional[str]) -> None:
        if self.file is not None:
            attrs = {"status": status, "wall_time_s": wall_s, "steps": steps}
            if failure:
                attrs["failure"] = failure
            self.file.set_attrs(**attrs)
            self.file.close()

    def series(self) -> tuple[dict, dict]:
        """(diagnostics, observables), each a dict of the whole run's arrays."""
        diag = {k: (np.concatenate(v) if v else np.zeros(0)) for k, v in self.diagnostics.items()}
        return diag, {k: np.concatenate(v) for k, v in self.observed.items()}


def run_file_difference(setup, attrs: dict) -> Optional[str]:
    """How the run whose file has root attributes ``attrs`` (:func:`jsph.io.read_attrs`) is
    not a run of ``setup``: its scene, or the first configuration key that differs, as a
    phrase (``"rho0 = 1000.0, this one's 1000.001"``); None when it is a run of ``setup``."""
    if attrs.get("scene") != setup.scene:
        return f"scene {attrs.get('scene')!r}, this one's {setup.scene!r}"
    mine, theirs = json.loads(json.dumps(dict(setup.config))), attrs.get("config") or {}
    diff = sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
    return f"{diff[0]} = {theirs.get(diff[0])!r}, this one's {mine.get(diff[0])!r}" if diff else None


def completed_run(setup, path: Optional[str]):
    """The run in file ``path`` as :func:`jsph.runner.run` would return it, when the file
    holds a completed run of ``setup``'s scene and configuration; None otherwise. Its
    records come back in float64 (the file's), its state is its last snapshot, and its wall
    time is the one it took."""
    if path is None or not os.path.isfile(path):
        return None
    attrs = read_attrs(path)
    if run_file_difference(setup, attrs) is not None or attrs.get("status") != "completed":
        return None
    obs = read_observed(path, observables.layout(setup.model.observers, setup.dt))
    for key in ("probes", "reaction_probes"):  # not averaged (one step): the file keeps one
        if key in obs and f"{key}_raw" not in obs:
            obs[f"{key}_raw"] = obs[key]
    last = read_final_state(path)
    dtype = setup.state.x.dtype
    state = State(*(np.asarray(last[k], dtype) for k in ("x", "u", "rho")))
    steps = int(attrs["steps"])
    return RunResult(
        status="completed",
        t=steps * setup.dt,
        steps=steps,
        state=state,
        wall_time_s=float(attrs["wall_time_s"]),
        failure=attrs.get("failure") or None,
        diagnostics=read_diagnostics(path),
        observables=obs,
        snapshots=[],
        redone_chunks=0,
        capacity=None,
        path=path,
    )


def failure_text(failure, step: int) -> str:
    """The sentence saying when and where a chunk's step failed (``failure``: its
    :class:`jsph.solver.Failure`; ``step``: the steps taken before it)."""
    k, xf = int(failure.particle), np.asarray(failure.x)
    return (
        f"unstable at t = {float(failure.t):.6g} s (step {step + 1}): {FAILURES[int(failure.code)]}; "
        f"first at particle {k}, x = ({xf[0]:.4g}, {xf[1]:.4g}) m"
    )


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
        of starting a new file; the wall time then counts the earlier part too (to the
        last chunk it finished, past the checkpoint).

    A checkpoint (the full state, the neighbour list's head-room and the records' place)
    is written to the file every ``checkpoint_every`` s of simulated time (default: at every
    snapshot), and when the run is interrupted (Ctrl-C) or goes unstable. The loop is this
    function's; when what happens is :class:`Schedule`'s, what is kept :class:`Recorder`'s,
    and the neighbour list :class:`jsph.driver.Driver`'s.
    """
    dt = setup.dt
    plan = Schedule.of(setup)
    earlier = float(read_attrs(out).get("wall_time_s", 0.0)) if resume and out is not None else 0.0
    rec, state, step, next_snap, mult = Recorder.open(setup, out, keep_snapshots, resume)
    driver = Driver.start(setup.model, setup.params, dt, state, step * dt, length=plan.length, multiplier=mult)
    start = time.perf_counter() - earlier  # a resumed run's wall time counts its earlier part
    status, failure = "interrupted", None
    next_ckpt = (step // plan.per_checkpoint + 1) * plan.per_checkpoint
    if not resume:
        rec.snapshot(0.0, state)
        rec.checkpoint(state, step, 0.0, next_snap, driver.multiplier)
    try:
        while step < plan.n_total:
            t_chunk = time.perf_counter()
            res = driver.advance(state, step, plan.next_chunk(step, next_snap, next_ckpt))
            rec.record(res)
            state = res.state
            taken = int(res.steps)
            step += taken
            t = step * dt
            if int(res.failure.code) != OK:
                failure = failure_text(res.failure, step)
                log.warning(failure)
                status = "unstable"
                rec.snapshot(t, state)
                rec.checkpoint(state, step, t, next_snap, driver.multiplier)
                break
            if step >= next_snap or step == plan.n_total:
                rec.snapshot(t, state)
                next_snap = step + plan.per_snapshot
            if step >= next_ckpt or step == plan.n_total:
                rec.checkpoint(state, step, t, next_snap, driver.multiplier)
                next_ckpt = step + plan.per_checkpoint
            rec.progress(time.perf_counter() - start)
            if progress is not None:
                progress(t, step, plan.n_total, taken / max(time.perf_counter() - t_chunk, 1e-9))
        else:
            status = "completed"
    except KeyboardInterrupt:
        rec.checkpoint(state, step, step * dt, next_snap, driver.multiplier)
        raise
    finally:
        wall = time.perf_counter() - start
        rec.close(status, wall, step, failure)
    diag, observed = rec.series()
    jax.block_until_ready(state)
    snaps, redone, capacity = rec.snapshots, driver.redone, driver.capacity
    return RunResult(status, step * dt, step, state, wall, failure, diag, observed, snaps, redone, capacity, out)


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
