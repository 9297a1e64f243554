"""Ensembles: one scene run several times with other parameters, over processes and devices.

An impact pressure is reported as a laboratory reports it, as a distribution over repeats;
a calibration's line search or a sweep over a/h is a set of runs too. The members of an
ensemble differ only in their configuration:

- round-off twins (:func:`twins`): ρ0 × (1 + k 10⁻⁶), k = 0 … n - 1, the spread that a run's
  own round-off makes (the first member is the scene as configured);
- a sweep (:func:`sweep`): one member per value of one configuration key.

Members are spread over processes with ``jax.distributed`` (one process per host or per job
slot): member k runs in process k mod P, on that process's own devices (its fluid rows split
over them, as a single run's are), and writes its run file ``member_KKK.h5``. When every
process is done they exchange their members' summaries in a collective over the global set
of devices (:func:`gather`), so each process holds the whole ensemble's, and process 0 writes
``ensemble.json``: each member's parameters, status, steps, wall time, the maximum and its
time of each recorded series and each dry probe's impact (first peak, plateau, pressure
impulse), and over the members the mean and standard deviation of each maximum and of each
probe's impact readings (``impacts``). A member's records do not depend on how many processes
ran the ensemble.

Launch, one command per process (the same on every host but ``--process-id``)::

    jsph ensemble impact --twins 4 --out-dir ens --processes 2 --process-id 0 --coordinator host0:12355
    jsph ensemble impact --twins 4 --out-dir ens --processes 2 --process-id 1 --coordinator host0:12355

or one command in each task of a job array whose scheduler ``jax.distributed`` detects
(Slurm, Open MPI): ``jsph ensemble impact --twins 4 --out-dir ens --distributed``. The output
folder must be one folder all processes see (a shared file system across hosts).

The same command with ``--resume`` reads back the members already finished in ``--out-dir``
and continues an interrupted one from its last checkpoint (:func:`member_run`), so a long
ensemble may be stopped and started again without losing what it computed.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import time
from typing import Any, Optional

import numpy as np

from jsph.config import ConfigError

TWIN_STEP = 1e-6  # relative change of ρ0 between consecutive round-off twins


def twins(config: dict, n: int) -> list[dict]:
    """``n`` members: ``config`` with ρ0 × (1 + k 10⁻⁶), k = 0 … n - 1 (ρ0 as configured, or
    the scene's 1000 kg/m³)."""
    if n < 1:
        raise ConfigError(f"--twins {n}: allowed a whole number >= 1")
    rho0 = float(config.get("rho0", 1000.0))
    return [{**config, "rho0": rho0 * (1.0 + k * TWIN_STEP)} if k else dict(config) for k in range(n)]


def sweep(config: dict, key: str, values: list) -> list[dict]:
    """One member per value of configuration key ``key``."""
    if not values:
        raise ConfigError(f"--sweep {key}=: give at least one value")
    return [{**config, key: v} for v in values]


def initialize(coordinator: Optional[str], processes: Optional[int], process_id: Optional[int], auto: bool) -> None:
    """Joins this process to the ensemble's ``jax.distributed`` group (before JAX starts its
    backends); CPU processes exchange data through Gloo. Nothing to do for a single process."""
    if not auto and processes in (None, 1):
        return
    import jax

    if not auto:
        if coordinator is None or process_id is None:
            raise ConfigError("--processes P needs --coordinator HOST:PORT and --process-id (0 … P-1)")
        if not 0 <= process_id < processes:
            raise ConfigError(f"--process-id {process_id}: allowed 0 … {processes - 1}")
    jax.config.update("jax_cpu_collectives_implementation", "gloo")
    if auto:
        jax.distributed.initialize()
    else:
        jax.distributed.initialize(coordinator, num_processes=processes, process_id=process_id)


_GATHERS = itertools.count()
GATHER_TIMEOUT_S = 3600.0  # how long a process that has finished its members waits for the others


def gather(items: list) -> list:
    """Every process's ``items`` (JSON-serialisable), in process order, on every process: an
    all-gather over the processes (their bytes, padded to the longest). The processes meet at
    a barrier first, so one still running its members is waited for up to
    ``GATHER_TIMEOUT_S`` (Gloo's context creation at the first collective waits 30 s only)."""
    import jax

    if jax.process_count() == 1:
        return list(items)
    from jax._src import distributed
    from jax.experimental import multihost_utils

    client = distributed.global_state.client
    if client is not None:
        client.wait_at_barrier(f"jsph-gather-{next(_GATHERS)}", int(GATHER_TIMEOUT_S * 1000))

    blob = np.frombuffer(json.dumps(items).encode(), np.uint8)
    sizes = np.asarray(multihost_utils.process_allgather(np.asarray([blob.size], np.int64))).reshape(-1)
    padded = np.zeros(int(sizes.max()), np.uint8)
    padded[: blob.size] = blob
    every = np.asarray(multihost_utils.process_allgather(padded))
    return [item for p in range(len(sizes)) for item in json.loads(every[p, : sizes[p]].tobytes())]


def digest(series: dict) -> str:
    """SHA-256 of named arrays (names sorted, arrays' bytes, numbers as float64): equal
    digests, equal records, whether held in memory (float32, int32) or read from a run file
    (which may keep a count as a float)."""
    h = hashlib.sha256()
    for k in sorted(series):
        a = np.asarray(series[k])
        a = np.ascontiguousarray(a.astype(np.float64) if a.dtype.kind in "fiu" else a)
        h.update(k.encode() + str(a.dtype).encode() + str(a.shape).encode() + a.tobytes())
    return h.hexdigest()


IMPACT_READINGS = ("probes", "reaction_probes")  # the probes' records an impact is read from, as averaged in the run


def summary(
    k: int, varied: dict, res: Any, path: str, walls: tuple[str, ...] = (), probes: tuple[str, ...] = ()
) -> dict:
    """One member's summary: what was varied, the run's outcome, each series' maximum, and the
    digest of its records (observables, diagnostics, final state). The reaction of the walls
    ``walls`` (their names, in the order recorded) is summarised per wall and component as
    ``reaction/WALL/fx`` (``fy``, ``moment``), by the value largest in magnitude, with its sign.
    Each probe of ``probes`` (their names, in the order recorded) that is dry when the run
    starts has its impact read (:func:`jsph.analysis.impacts`: the time it is wetted, the first
    peak within 5 ms, the plateau 5–25 ms after, the pressure impulse over 50 ms) from its
    record as the run averaged it (``probe_window``), and from its reading of the reaction
    where that is recorded: ``impacts["probes/NAME"]``, ``impacts["reaction_probes/NAME"]``."""
    from jsph import analysis

    o = res.observables
    t = np.asarray(o.get("t", np.zeros(0)))
    maxima = {}
    for name, v in o.items():
        v = np.asarray(v)
        if name == "t" or v.size == 0:
            continue
        cols = v.reshape(len(t), -1)
        for c in range(cols.shape[1]):
            label = name if cols.shape[1] == 1 else f"{name}[{c}]"
            i = int(np.argmax(cols[:, c]))
            if name == "reaction" and len(walls) * 3 == cols.shape[1]:
                label = f"reaction/{walls[c // 3]}/{('fx', 'fy', 'moment')[c % 3]}"
                i = int(np.argmax(np.abs(cols[:, c])))
            maxima[label] = {"max": float(cols[i, c]), "t": float(t[i])}
    impacts = {
        f"{key}/{name}": reading
        for key in IMPACT_READINGS
        if probes and key in o and np.asarray(o[key]).size
        for name, reading in analysis.impacts(t, o[key], probes).items()
    }
    return {
        "member": k,
        "varied": varied,
        "file": os.path.basename(path),
        "status": res.status,
        "t": res.t,
        "steps": res.steps,
        "wall_time_s": res.wall_time_s,
        "maxima": maxima,
        "impacts": impacts,
        # of everything the run recorded and where it ended
        "digest": digest(
            {
                **{f"observables/{k}": v for k, v in o.items()},
                **{f"diagnostics/{k}": v for k, v in res.diagnostics.items()},
                **{f"state/{k}": np.asarray(v) for k, v in res.state._asdict().items()},
            }
        ),
    }


def spread(members: list) -> dict:
    """Over the members: mean, standard deviation (n - 1), min and max of each series' maximum."""
    out = {}
    for label in members[0]["maxima"] if members else []:
        v = np.array([m["maxima"][label]["max"] for m in members if label in m["maxima"]])
        out[label] = {
            "mean": float(v.mean()),
            "sd": float(v.std(ddof=1)) if v.size > 1 else 0.0,
            "min": float(v.min()),
            "max": float(v.max()),
            "members": int(v.size),
        }
    return out


def impact_spread(members: list) -> dict:
    """Over the members: each probe's impact readings (``summary``'s ``impacts``), per quantity
    the :func:`jsph.analysis.spread` (mean, sd, min, max and n of the members that give it)."""
    from jsph import analysis

    labels = sorted({label for m in members for label in m.get("impacts", {})})
    out = {}
    for label in labels:
        readings = [m["impacts"][label] for m in members if label in m.get("impacts", {})]
        out[label] = {
            q: analysis.spread([r[q] for r in readings if r[q] is not None]) for q in analysis.IMPACT_QUANTITIES
        }
    return out


def member_run(setup, path: str, resume: bool) -> tuple[Any, str]:
    """Member ``setup``'s run into file ``path`` and how it was had: ``"ran"`` anew; or, with
    ``resume``, ``"read"`` where the file holds the completed run of this configuration,
    ``"continued"`` from its checkpoint where it holds an interrupted one (then read back
    whole). A file of another configuration is refused with a one-line error that names it
    and leaves it as it is."""
    from jsph import runner
    from jsph.io import read_attrs

    if not (resume and os.path.isfile(path)):
        return runner.run(setup, out=path), "ran"
    what = runner.run_file_difference(setup, read_attrs(path))
    if what is not None:
        raise ConfigError(f"--resume: {path} holds a run of another configuration ({what}); move it or drop --resume")
    res = runner.completed_run(setup, path)
    if res is not None:
        return res, "read"
    res = runner.run(setup, out=path, resume=True)
    return runner.completed_run(setup, path) or res, "continued"


def run(scene: str, configs: list, out_dir: str, progress=None, resume: bool = False) -> dict:
    """Runs this process's share of the members ``configs`` (member k where k mod P is this
    process's index) into ``out_dir``/member_KKK.h5, gathers every member's summary and, in
    process 0, writes ``out_dir``/ensemble.json. Returns the ensemble's record.

    With ``resume`` a member whose file holds its completed run is read, not run again, and
    one whose file holds its interrupted run is continued from its last checkpoint
    (:func:`member_run`): an ensemble stopped part-way goes on where it was. A member read
    back has the digest it had when it ran; a continued one matches an uninterrupted run to
    round-off (see :func:`jsph.runner.resume`)."""
    import jax

    from jsph import provenance, scenes

    os.makedirs(out_dir, exist_ok=True)
    me, count = jax.process_index(), jax.process_count()
    base = configs[0]
    mine = []
    start = time.perf_counter()
    for k in range(me, len(configs), count):
        cfg = configs[k]
        varied = {key: v for key, v in cfg.items() if k and base.get(key) != v}
        setup = scenes.build(scene, cfg)
        path = os.path.join(out_dir, f"member_{k:03d}.h5")
        res, how = member_run(setup, path, resume)
        obs = setup.model.observers
        walls = tuple(obs.wall_name(w) for w in obs.reaction_walls) if obs is not None else ()
        probes = tuple(pr.name for pr in obs.probes) if obs is not None else ()
        mine.append({**summary(k, varied, res, path, walls, probes), "run": how})
        if progress is not None:
            progress(k, res)
    members = sorted(gather(mine), key=lambda m: m["member"])
    record = {
        "scene": scene,
        "config": base,
        "members": members,
        "spread": spread(members),
        "impacts": impact_spread(members),
        "processes": count,
        "devices_per_process": len(jax.local_devices()),
        "wall_time_s": time.perf_counter() - start,
        "provenance": provenance.record(),
    }
    if me == 0:
        with open(os.path.join(out_dir, "ensemble.json"), "w") as f:
            json.dump(record, f, indent=1)
    return record
