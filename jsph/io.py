"""HDF5 output of a run (h5py): one file per run, written as the run goes.

Layout (later versions add groups, never rename)::

  /                      attrs: scene, config (JSON), jsph_version, jax_version, dtype, dx,
                                dt, c0, n_particles, wall_time_s, status, [failure]
  /diagnostics/{t, mass, kinetic_energy, potential_energy, max_speed, min_rho, max_rho}
  /snapshots/NNNNNN/{x [N,2], u [N,2], rho [N], p [N]}   attr t

Times in s, lengths in m, pressures in Pa. ``status`` is ``interrupted`` until the run
ends, then ``completed`` or ``unstable``; a file is flushed after every chunk of steps, so
a killed run leaves everything it had computed.
"""

from __future__ import annotations

import json
from typing import Any

import h5py
import jax
import numpy as np

import jsph
from jsph.diagnostics import NAMES

STATUSES = ("completed", "unstable", "interrupted")


class RunFile:
    """An open HDF5 run file. Use as a context manager or call :meth:`close`."""

    def __init__(self, path: str, attrs: dict[str, Any]):
        self.path = path
        self.h5 = h5py.File(path, "w")
        a = self.h5.attrs
        a["jsph_version"] = jsph.__version__
        a["jax_version"] = jax.__version__
        a["status"] = "interrupted"
        a["wall_time_s"] = 0.0
        for k, v in attrs.items():
            a[k] = json.dumps(v) if isinstance(v, dict) else v
        g = self.h5.create_group("diagnostics")
        for name in ("t",) + NAMES:
            g.create_dataset(name, shape=(0,), maxshape=(None,), dtype="f8", chunks=(4096,))
        self.h5.create_group("snapshots")
        self.n_snapshots = 0
        self.h5.flush()

    def append_diagnostics(self, values: dict[str, np.ndarray]) -> None:
        """Appends equal-length 1D arrays to ``/diagnostics``."""
        g = self.h5["diagnostics"]
        n = len(values["t"])
        for name in ("t",) + NAMES:
            ds = g[name]
            ds.resize((ds.shape[0] + n,))
            ds[-n:] = np.asarray(values[name], dtype="f8")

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
            self.h5.attrs[k] = json.dumps(v) if isinstance(v, dict) else v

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


def read_attrs(path: str) -> dict[str, Any]:
    """Root attributes of a run file, with ``config`` decoded from JSON."""
    with h5py.File(path, "r") as f:
        a = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    if "config" in a:
        a["config"] = json.loads(a["config"])
    return a
