"""Free-surface gauges: ``/gauges/NAME/{t, eta, q}``.

A gauge at x_g reads the water column's height from a 1D kernel sum over the particles,
d(x_g) = Σ_j V_j w₁(x_g - x_j), with w₁ the truncated 1D Gaussian of width ε (integral 1);
η = d + y_bed(x_g) - h. Every particle counts with its volume spread over its column, so for
a layer of thickness d the sum is d to the accuracy of the lattice sum (no y-resolution
quantisation) and η is differentiable in the particle positions. Particles are mirrored
across the vertical walls (piston, end wall) so a gauge near a wall is not cut off. The same
column sum weighted by the horizontal velocity is the volume flux q (m²/s). Lengths in m.
"""

from __future__ import annotations

import math

import jax.numpy as jnp
import numpy as np

from jsph.observables.core import Fields, Observable, Observers, Panel, Series, lines_panel

Array = jnp.ndarray

_CUT = 3.0
_NORM_1D = 1.0 / (math.sqrt(math.pi) * math.erf(_CUT) - 42.0 * math.exp(-(_CUT**2)))  # ∫ of the bracket, -3..3


def column_kernel(r: Array, eps: Array) -> Array:
    """1D truncated Gaussian w₁ = [exp(-q²) - e⁻⁹ (10 - q²)] / (ε (√π erf 3 - 42 e⁻⁹)) (1/m), q = r/ε < 3:
    zero with its slope at the cut, so a particle entering the gauge's column adds smoothly."""
    q2 = (r / eps) ** 2
    cut = math.exp(-(_CUT**2))
    return jnp.where(q2 < _CUT**2, _NORM_1D / eps * (jnp.exp(-q2) - cut * (1.0 + _CUT**2 - q2)), 0.0)


def column_height(x_gauge: Array, x: Array, vol: Array, eps: Array, mirrors: Array) -> Array:
    """Σ_j V_j w₁(x_g - x_j) (m) for gauges ``x_gauge`` [M], with images across ``mirrors`` [K] (m)."""
    xs = x[:, 0]
    d = jnp.sum(vol[None, :] * column_kernel(x_gauge[:, None] - xs[None, :], eps), axis=1)
    for k in range(mirrors.shape[0]):
        image = 2.0 * mirrors[k] - xs
        d = d + jnp.sum(vol[None, :] * column_kernel(x_gauge[:, None] - image[None, :], eps), axis=1)
    return d


def column_flux(x_gauge: Array, x: Array, u: Array, vol: Array, eps: Array, mirrors: Array) -> Array:
    """Horizontal volume flux (m²/s per metre of span) through the columns at ``x_gauge`` [M]:
    q = Σ_j V_j u_j w₁(x_g - x_j), the column sum of :func:`column_height` weighted by the
    horizontal velocities ``u`` [N] (m/s), so q / d is the depth-averaged velocity. Images
    across ``mirrors`` [K] (m, walls at rest) carry -u."""
    xs = x[:, 0]
    q = jnp.sum((vol * u)[None, :] * column_kernel(x_gauge[:, None] - xs[None, :], eps), axis=1)
    for k in range(mirrors.shape[0]):
        image = 2.0 * mirrors[k] - xs
        q = q - jnp.sum((vol * u)[None, :] * column_kernel(x_gauge[:, None] - image[None, :], eps), axis=1)
    return q


class Gauges(Observable):
    """``eta`` [gauges] (m) and, with the velocities, ``q`` [gauges] (m²/s)."""

    name = "gauges"

    def present(self, obs: Observers) -> bool:
        return bool(obs.gauges)

    def measure(self, obs: Observers, fields: Fields) -> dict:
        x = fields.x
        xg = jnp.asarray([g.x for g in obs.gauges], x.dtype)
        bed = jnp.asarray([g.bed for g in obs.gauges], x.dtype)
        wp = fields.wall_points
        mirrors = jnp.stack([wp[w, 0] for w in obs.mirror_walls]) if obs.mirror_walls else jnp.zeros(0)
        out = {"eta": column_height(xg, x, fields.vol, fields.eps, mirrors) + bed - obs.h}
        if fields.u is not None:
            out["q"] = column_flux(xg, x, fields.u[:, 0], fields.vol, fields.eps, mirrors)
        return out

    def series(self, obs: Observers, dt: float) -> list[Series]:
        return [
            Series(f"gauges/{g.name}", {"x": g.x, "bed": g.bed}, (("eta", "eta", (k,)), ("q", "q", (k,))))
            for k, g in enumerate(obs.gauges)
        ]

    def panels(self, f) -> list[Panel]:
        if "gauges" not in f or not len(f["gauges"]):
            return []
        groups = f["gauges"]
        lines = [(name, groups[name]["t"][()], groups[name]["eta"][()], groups[name].attrs["x"]) for name in groups]
        labelled = [(f"{name} (x = {x:g} m)", t, eta) for name, t, eta, x in lines]
        out = [lines_panel("gauges", labelled, "η (m)", "gauges", 3.5)]
        if len(lines) >= 3:
            ordered = sorted(lines, key=lambda line: line[3])
            xs = np.array([line[3] for line in ordered])
            t = ordered[0][1]
            eta = np.stack([line[2] for line in ordered], axis=1)

            def space_time(fig, ax):
                lim = float(np.max(np.abs(eta))) or 1.0
                mesh = ax.pcolormesh(xs, t, eta, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="nearest")
                ax.set_ylabel("t (s)")
                fig.colorbar(mesh, ax=ax, label="η (m)")

            out.append(Panel("space_time", space_time, 4.5, "η over x and t", "x (m)"))
        return out
