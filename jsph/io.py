"""HDF5 output of a run (h5py): one file per run, written as the run goes.

Layout (later versions add groups, never rename)::

  /                      attrs: scene, config (JSON), jsph_version, jax_version, provenance
                                (JSON: commit, versions, command, date, device), dtype, dx,
                                dt, c0, n_particles, wall_time_s, status, [failure]
  /diagnostics/{t, mass, kinetic_energy, potential_energy, max_speed, min_rho, max_rho}
  /snapshots/NNNNNN/{x [N,2], u [N,2], rho [N], p [N]}   attr t
  /gauges/NAME/{t, eta, q}         attrs x, bed      free-surface elevation (m), volume flux (m²/s)
  /probes/NAME/{t, p, [p_raw]}     attrs x, y, size, average_steps, average_window_s, wall
                                                     wall pressure (Pa), the mean over the
                                                     sensor's face (size m); p is the moving
                                                     average when one is asked for, p_raw
                                                     the per-step reading
  /probes/NAME/{p_reaction, [p_reaction_raw]}        when the wall's reaction is recorded:
                                                     the face's share of it (Pa), averaged
                                                     alike
  /runup/{t, eta}                                    run-up above still water (m)
  /wall/{t, force, p_max, moment}  attrs y_bottom, y_top, wall
                                                     force (N/m), maximum pressure (Pa),
                                                     moment about the foot y_bottom (N m/m)
  /reaction/WALL/{t, fx, fy, moment}  attrs wall   the force (N/m) and moment about the
                                                     wall's foot (N m/m) the fluid exerts on it

Each observable's groups are laid out by its kind (:mod:`jsph.observables`, ``series``).

Times in s, lengths in m, pressures in Pa. ``status`` is ``interrupted`` until the run
ends, then ``completed`` or ``unstable``; a file is flushed after every chunk of steps, so
a killed run leaves everything it had computed.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from typing import Any

import h5py
import jax
import numpy as np

import jsph
from jsph import provenance
from jsph.diagnostics import NAMES
from jsph.observables import column

STATUSES = ("completed", "unstable", "interrupted")


class RunFile:
    """An open HDF5 run file. Use as a context manager or call :meth:`close`."""

    def __init__(self, path: str, attrs: dict[str, Any]):
        self.path = path
        self.h5 = h5py.File(path, "w")
        a = self.h5.attrs
        a["jsph_version"] = jsph.__version__
        a["jax_version"] = jax.__version__
        a["provenance"] = json.dumps(provenance.record())
        a["status"] = "interrupted"
        a["wall_time_s"] = 0.0
        for k, v in attrs.items():
            a[k] = json.dumps(dict(v)) if isinstance(v, Mapping) else v
        self._series("diagnostics", ("t",) + NAMES)
        self.h5.create_group("snapshots")
        self.n_snapshots = 0
        self.h5.flush()

    def append_diagnostics(self, values: dict[str, np.ndarray]) -> None:
        """Appends equal-length 1D arrays to ``/diagnostics``."""
        for name in ("t",) + NAMES:
            self.append(f"diagnostics/{name}", values[name])

    def _series(self, group: str, names: tuple[str, ...], attrs: dict | None = None) -> None:
        """Creates ``group`` with empty, growable 1D datasets ``names`` and attributes ``attrs``."""
        g = self.h5.require_group(group)
        for k, v in (attrs or {}).items():
            g.attrs[k] = v
        for name in names:
            g.create_dataset(name, shape=(0,), maxshape=(None,), dtype="f8", chunks=(4096,))

    @classmethod
    def reopen(cls, path: str) -> RunFile:
        """Opens an existing run file to continue it; its status is ``interrupted`` until it ends."""
        self = cls.__new__(cls)
        self.path = path
        self.h5 = h5py.File(path, "r+")
        self.n_snapshots = len(self.h5["snapshots"])
        self.h5.attrs["status"] = "interrupted"
        return self

    def write_checkpoint(
        self, state, step: int, t: float, next_snapshot_step: int, capacity_multiplier: float, probe_tail
    ) -> None:
        """Writes (over the last one) ``/checkpoint``: the state and where the run stands."""
        if "checkpoint" in self.h5:
            del self.h5["checkpoint"]
        g = self.h5.create_group("checkpoint")
        for name in ("x", "u", "rho"):
            g.create_dataset(name, data=np.asarray(getattr(state, name)))
        g.create_dataset("probe_tail", data=np.asarray(probe_tail, dtype="f8"))
        g.attrs.update(
            {
                "step": int(step),
                "t": float(t),
                "next_snapshot_step": int(next_snapshot_step),
                "capacity_multiplier": float(capacity_multiplier),
                "n_snapshots": self.n_snapshots,
            }
        )

    def read_checkpoint(self) -> dict[str, Any]:
        if "checkpoint" not in self.h5:
            raise ValueError(f"{self.path} has no checkpoint to resume from")
        g = self.h5["checkpoint"]
        out = {k: g[k][()] for k in g}
        out.update({k: (v.item() if hasattr(v, "item") else v) for k, v in g.attrs.items()})
        return out

    def truncate(self, steps: int) -> None:
        """Cuts every per-step series to its first ``steps`` records and drops the snapshots
        taken after the checkpoint: what a run wrote after its last checkpoint."""

        def cut(name, obj):
            if isinstance(obj, h5py.Dataset) and obj.maxshape and obj.maxshape[0] is None and obj.shape[0] > steps:
                obj.resize((steps,) + obj.shape[1:])

        self.h5.visititems(cut)  # every per-step series; snapshots and checkpoint are fixed-size
        n_keep = int(self.h5["checkpoint"].attrs["n_snapshots"])
        for name in sorted(self.h5["snapshots"]):
            if int(name) >= n_keep:
                del self.h5["snapshots"][name]
        self.n_snapshots = n_keep

    def add_series(self, series) -> None:
        """Creates the groups of a run's observables: each
        :class:`jsph.observables.Series` (path, attributes, columns) with ``t`` and its columns."""
        for s in series:
            self._series(s.path, ("t",) + tuple(name for name, _, _ in s.columns), s.attrs)

    def append_series(self, series, t: np.ndarray, rec: dict) -> None:
        """Appends a chunk's records ``rec`` (by key, [K, ...]) at times ``t`` [K] (s) to the
        groups ``series`` (:class:`jsph.observables.Series`). A group or dataset that the
        file lacks — a resumed file written before it was recorded — is left out."""
        for s in series:
            if not self.has(s.path):
                continue
            self.append(f"{s.path}/t", t)
            for name, key, index in s.columns:
                values = column(rec, key, index)
                if values is not None and self.has(f"{s.path}/{name}"):
                    self.append(f"{s.path}/{name}", values)

    def has(self, path: str) -> bool:
        """Whether the file has the series ``path`` (a file written by an older version may lack
        a series added since)."""
        return path in self.h5

    def append(self, path: str, values: np.ndarray) -> None:
        """Appends a 1D array to the dataset at ``path``."""
        ds = self.h5[path]
        n = len(values)
        ds.resize((ds.shape[0] + n,))
        ds[-n:] = np.asarray(values, dtype="f8")

    def snapshot(self, t: float, x, u, rho, p) -> None:
        """Writes ``/snapshots/NNNNNN`` at time ``t`` (s)."""
        g = self.h5["snapshots"].create_group(f"{self.n_snapshots:06d}")
        g.attrs["t"] = float(t)
        for name, arr in (("x", x), ("u", u), ("rho", rho), ("p", p)):
            g.create_dataset(name, data=np.asarray(arr))
        self.n_snapshots += 1

    def set_attrs(self, **attrs: Any) -> None:
        for k, v in attrs.items():
            if k == "status" and v not in STATUSES:
                raise ValueError(f"status must be one of {STATUSES}, got {v!r}")
            self.h5.attrs[k] = json.dumps(dict(v)) if isinstance(v, Mapping) else v

    def flush(self) -> None:
        self.h5.flush()

    def close(self) -> None:
        if self.h5.id.valid:
            self.h5.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def read_snapshots(path: str) -> list[dict[str, Any]]:
    """All snapshots of a run file as dicts with keys t, x, u, rho, p (numpy arrays)."""
    out = []
    with h5py.File(path, "r") as f:
        for name in sorted(f["snapshots"]):
            g = f["snapshots"][name]
            out.append({"t": float(g.attrs["t"]), **{k: g[k][()] for k in ("x", "u", "rho", "p")}})
    return out


def read_diagnostics(path: str) -> dict[str, np.ndarray]:
    """The ``/diagnostics`` time series of a run file."""
    with h5py.File(path, "r") as f:
        return {k: f["diagnostics"][k][()] for k in f["diagnostics"]}


def read_series(path: str, group: str) -> dict[str, Any]:
    """A group of time series (``gauges/G1``, ``runup``, ``wall``, ...) with its attributes
    under the key ``attrs``; for ``gauges`` or ``probes`` a dict of all of them by name."""
    with h5py.File(path, "r") as f:
        if group not in f:
            raise KeyError(f"{path} has no group {group!r}; it has {sorted(f)}")
        g = f[group]

        def leaf(h):
            return {**{k: h[k][()] for k in h}, "attrs": dict(h.attrs)}

        if group in ("gauges", "probes"):
            return {name: leaf(g[name]) for name in g}
        return leaf(g)


def check_run_file(path: str, what: str) -> None:
    """A one-line :class:`jsph.config.ConfigError` naming ``what`` (the option) unless
    ``path`` is a jsph HDF5 run file (it exists, is HDF5, and has the root ``scene`` and
    ``config`` attributes)."""
    from jsph.config import ConfigError

    if not os.path.isfile(path):
        raise ConfigError(f"{what} {path}: no such file")
    if not h5py.is_hdf5(path):
        raise ConfigError(f"{what} {path}: not an HDF5 file (a jsph run file from 'jsph run --out FILE.h5')")
    with h5py.File(path, "r") as f:
        missing = [k for k in ("scene", "config") if k not in f.attrs]
    if missing:
        raise ConfigError(f"{what} {path}: an HDF5 file but not a jsph run file (no root attribute {missing[0]!r})")


def read_observed(path: str, series) -> dict[str, np.ndarray]:
    """The per-step records of run file ``path`` in the layout a run returns them
    (``RunResult.observables``: ``t`` [K] and each key [K, ...]), read from the groups
    ``series`` (:class:`jsph.observables.Series`, the layout that wrote them): the inverse of
    :meth:`RunFile.append_series`. A key whose columns the file lacks is left out."""
    parts, out = {}, {}
    with h5py.File(path, "r") as f:
        for s in series:
            if s.path not in f:
                continue
            g = f[s.path]
            out.setdefault("t", g["t"][()])
            for name, key, index in s.columns:
                if name in g:
                    parts.setdefault(key, {})[tuple(index)] = g[name][()]
    for key, cols in parts.items():
        if set(cols) == {()}:
            out[key] = cols[()]
            continue
        shape = tuple(max(i[d] for i in cols) + 1 for d in range(len(next(iter(cols)))))
        arr = np.full((len(out["t"]),) + shape, np.nan)
        for i, v in cols.items():
            arr[(slice(None),) + i] = v
        out[key] = arr
    return out


def read_final_state(path: str) -> dict[str, np.ndarray]:
    """The last snapshot of run file ``path``: ``t`` (s), ``x``, ``u`` [N, 2], ``rho`` [N]."""
    with h5py.File(path, "r") as f:
        g = f["snapshots"][sorted(f["snapshots"])[-1]]
        return {"t": float(g.attrs["t"]), **{k: g[k][()] for k in ("x", "u", "rho")}}


def read_attrs(path: str) -> dict[str, Any]:
    """Root attributes of a run file, with ``config`` decoded from JSON."""
    with h5py.File(path, "r") as f:
        a = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    if "config" in a:
        a["config"] = json.loads(a["config"])
    return a
