"""Pressure probes on a straight wall: ``/probes/NAME/{t, p, [p_raw]}``.

A probe reads the wall's fitted pressure (:mod:`jsph.observables.wall`) at its point; one
with a size (a sensor's diameter) reads the mean of that fit over its face, a partly dry face
counting its dry part as 0, as a pressure cell does. The host keeps the raw per-step reading
(``p_raw``) and its trailing moving average over a window (``p``), carried across chunks.
Pressures in Pa.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from jsph.analysis import trailing_mean
from jsph.observables.core import Fields, Observable, Observers, Panel, Series, lines_panel


class Probes(Observable):
    """``probes`` [probes] (Pa): each probe's reading, the moving average once finished, the
    raw reading kept as ``probes_raw``."""

    name = "probes"
    reads_wall = True

    def present(self, obs: Observers) -> bool:
        return obs.probe_wall is not None and bool(obs.probes)

    def measure(self, obs: Observers, fields: Fields) -> dict:
        owners, _ = obs.wall_samples()
        n = len(owners)
        pw = fields.wall
        if n == len(obs.probes):  # point probes
            return {"probes": pw[:n]}
        owner = np.asarray(owners)
        weight = np.asarray([1.0 / np.sum(owner == k) for k in owner])
        return {"probes": jnp.zeros(len(obs.probes), pw.dtype).at[owner].add(pw[:n] * jnp.asarray(weight, pw.dtype))}

    def carry0(self, obs: Observers) -> np.ndarray:
        return np.zeros((0, len(obs.probes)))

    def finish(self, obs: Observers, rec: dict, carry: np.ndarray) -> tuple[dict, np.ndarray]:
        rec = dict(rec)
        rec["probes_raw"] = rec["probes"]
        rec["probes"], carry = trailing_mean(rec["probes_raw"], carry, obs.probe_average)
        return rec, carry

    def series(self, obs: Observers, dt: float) -> list[Series]:
        out = []
        for k, probe in enumerate(obs.probes):
            columns = (("p", "probes", (k,)),) + ((("p_raw", "probes_raw", (k,)),) if obs.probe_average > 1 else ())
            attrs = {
                "x": probe.x,
                "y": probe.y,
                "size": probe.size,
                "average_steps": obs.probe_average,
                "average_window_s": obs.probe_average * dt,
                "wall": obs.wall_name(obs.probe_wall),
            }
            out.append(Series(f"probes/{probe.name}", attrs, columns))
        return out

    def panels(self, f) -> list[Panel]:
        if "probes" not in f or not len(f["probes"]):
            return []
        groups = f["probes"]
        lines = [
            (f"{name} (y = {g.attrs['y']:.4g} m)", g["t"][()], g["p"][()] * 0.01)
            for name, g in ((name, groups[name]) for name in groups)
        ]
        return [lines_panel("probes", lines, "p (mbar)", "probes", 3.5)]
