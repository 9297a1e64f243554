"""Pressure probes on a straight wall: ``/probes/NAME/{t, p, [p_raw], [p_reaction, p_reaction_raw]}``.

A probe reads the wall's fitted pressure (:mod:`jsph.observables.wall`) at its point; one
with a size (a sensor's diameter) reads the mean of that fit over its face, a partly dry face
counting its dry part as 0, as a pressure cell does. The host keeps the raw per-step reading
(``p_raw``) and its trailing moving average over a window (``p``), carried across chunks.

When the wall's reaction is recorded, a probe also reads the reaction's share of its face
(``p_reaction``, :func:`reaction_reading`): the force each particle takes from the wall's
ghosts, spread along the wall and averaged over the face. Summed over faces that tile the
wall it is the wall's normal reaction — the load that changes the fluid's momentum —
whereas the fitted pressure reads that load over the kernel completeness G of the wall's
layer (:func:`jsph.walls.kernel_completeness`). Pressures in Pa.
"""

from __future__ import annotations

import math

import jax.numpy as jnp
import numpy as np
from jax.scipy.special import ndtr

from jsph.analysis import trailing_mean
from jsph.observables.core import Fields, Observable, Observers, Panel, Series, lines_panel

Array = jnp.ndarray


def spread_along(u: Array, size: np.ndarray, sigma) -> Array:
    """The share (1/m) of a point load at distance ``u`` (m) along a wall that a face ``size``
    (m) across, centred at 0, takes when the load is spread along the wall by a normal
    distribution of deviation ``sigma`` (m): [Φ((u + D/2)/σ) − Φ((u − D/2)/σ)] / D, the
    normal density itself for a point (D = 0). Its integral over the face's centre is 1."""
    half = 0.5 * jnp.asarray(size, u.dtype)
    point = size <= 0.0
    face = (ndtr((u + half) / sigma) - ndtr((u - half) / sigma)) / jnp.where(point, 1.0, 2.0 * half)
    density = jnp.exp(-0.5 * (u / sigma) ** 2) / (math.sqrt(2.0 * math.pi) * sigma)
    return jnp.where(point, density, face)


def reaction_reading(obs: Observers, x: Array, load: Array, eps, offset: Array) -> Array:
    """[P] each probe's reading (Pa) of the wall's reaction.

    ``load`` [N] (N/m) is the force normal to the probes' wall that each particle at ``x``
    [N, 2] (m) exerts on it through the wall's ghosts and contact force (the wall's normal
    reaction is Σ load); ``offset`` [2] (m) is the wall's displacement from rest. Particle
    i's load acts at its position s_i along the wall and is spread along it by a normal
    distribution of the kernel's own deviation along a line, σ = ε/√2 (ε the smoothing
    length, m), reflected at the wall's ends so that none of it leaves the wall; a probe
    reads the mean over its face, Σ_i load_i K(s_i − s_p) (:func:`spread_along`). A dry face
    reads 0, and faces that tile the wall sum to its normal reaction.
    """
    (xa, ya), (xb, yb) = obs.probe_wall_ends
    length = math.hypot(xb - xa, yb - ya)
    along = jnp.asarray([(xb - xa) / length, (yb - ya) / length], x.dtype)
    start = jnp.asarray([xa, ya], x.dtype) + offset
    s = (x - start[None, :]) @ along  # [N]
    centre = np.asarray([((pr.x - xa) * (xb - xa) + (pr.y - ya) * (yb - ya)) / length for pr in obs.probes])
    size = np.asarray([pr.size for pr in obs.probes], float)
    sigma = jnp.asarray(eps, x.dtype) / math.sqrt(2.0)
    c = jnp.asarray(centre, x.dtype)[None, :]
    images = (s[:, None] - c, -s[:, None] - c, 2.0 * length - s[:, None] - c)  # the load and its mirrors at the ends
    weight = sum(spread_along(u, size[None, :], sigma) for u in images)
    return load @ weight


class Probes(Observable):
    """``probes`` [probes] (Pa): each probe's reading, the moving average once finished, the
    raw reading kept as ``probes_raw``; with the wall's reaction recorded, ``reaction_probes``
    (from the step, :func:`reaction_reading`) averaged alike, its raw reading
    ``reaction_probes_raw``."""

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
        return np.zeros((0, obs.probe_columns))

    def finish(self, obs: Observers, rec: dict, carry: np.ndarray) -> tuple[dict, np.ndarray]:
        rec = dict(rec)
        keys = ("probes", "reaction_probes") if obs.reads_reaction else ("probes",)
        raw = np.concatenate([np.asarray(rec[k]) for k in keys], axis=1)
        mean, carry = trailing_mean(raw, carry, obs.probe_average)
        for j, k in enumerate(keys):
            rec[f"{k}_raw"] = raw[:, j * len(obs.probes) : (j + 1) * len(obs.probes)]
            rec[k] = mean[:, j * len(obs.probes) : (j + 1) * len(obs.probes)]
        return rec, carry

    def series(self, obs: Observers, dt: float) -> list[Series]:
        out = []
        for k, probe in enumerate(obs.probes):
            columns = (("p", "probes", (k,)),) + ((("p_raw", "probes_raw", (k,)),) if obs.probe_average > 1 else ())
            if obs.reads_reaction:
                columns += (("p_reaction", "reaction_probes", (k,)),)
                columns += (("p_reaction_raw", "reaction_probes_raw", (k,)),) if obs.probe_average > 1 else ()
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
            (f"{name} (y = {g.attrs['y']:.4g} m){tag}", g["t"][()], g[key][()] * 0.01)
            for name, g in ((name, groups[name]) for name in groups)
            for key, tag in (("p", ""), ("p_reaction", ", reaction"))
            if key in g
        ]
        return [lines_panel("probes", lines, "p (mbar)", "probes", 3.5)]
