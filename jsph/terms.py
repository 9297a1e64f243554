"""Right-hand-side terms of the weakly compressible Euler equations, in pair form.

Each term is a small object whose ``__call__(geom, fields, physics)`` returns its
:class:`Rates` contribution for the receiver rows of ``geom`` (the fluid particles). A scene
lists its terms in one tuple (see :func:`sum_rates`); a term not listed is not in the
compiled step. Notation as in ``shared/design.md``: x_ij = x_j - x_i, u_ij = u_j - u_i,
n_ij = x_ij / r, V_j = m_j / ρ_j, ∇_i W_ij the kernel gradient with respect to x_i.

References: Lu et al. (2021) eqs. 2–7; Ferrari et al. (2009) for the Rusanov flux;
Antuono et al. (2010) for δ-SPH; Monaghan (1992) for the artificial viscosity.
"""

from __future__ import annotations

from typing import NamedTuple, Optional

import jax.numpy as jnp

from jsph.pairs import PairGeometry, gather_i, gather_j, reduce

Array = jnp.ndarray


class Physics(NamedTuple):
    """Physical and numerical constants of a run. Fields may be traced arrays.

    Attributes:
      rho0: reference density (kg/m³).
      c0: numerical sound speed (m/s).
      gamma: Tait exponent.
      g: gravitational acceleration, acting along -y (m/s²).
      eps: smoothing length (m).
      alpha: artificial-viscosity coefficient (dimensionless).
      delta: δ-SPH diffusion coefficient (dimensionless).
      level: still-water level (m), the reference height of the hydrostatic density.
    """

    rho0: float
    c0: float
    gamma: float
    g: float
    eps: float
    alpha: float = 0.02
    delta: float = 0.1
    level: float = 0.0


class Fields(NamedTuple):
    """Values on every point a sum can read: fluid particles first, then ghosts.

    Attributes:
      x: [M, 2] positions (m).
      u: [M, 2] velocities (m/s).
      rho: [M] densities (kg/m³).
      p: [M] pressures (Pa).
      c: [M] local sound speeds (m/s).
      vol: [M] volumes m/ρ (m²).
    """

    x: Array
    u: Array
    rho: Array
    p: Array
    c: Array
    vol: Array


class Rates(NamedTuple):
    """Time derivatives of the fluid particles: ``drho`` [N] (kg/m³/s), ``du`` [N, 2] (m/s²)."""

    drho: Optional[Array]
    du: Optional[Array]


def _dot(a: Array, b: Array) -> Array:
    return jnp.sum(a * b, axis=-1)


class Continuity:
    """Dρ_i/Dt = -ρ_i Σ_j u_ij · ∇_i W_ij V_j."""

    name = "continuity"

    def __call__(self, geom: PairGeometry, f: Fields, phys: Physics) -> Rates:
        uij = gather_j(geom, f.u) - gather_i(geom, f.u)
        s = reduce(geom.pairs, _dot(uij, geom.grad_w) * gather_j(geom, f.vol))
        rho_i = f.rho[: geom.pairs.n_rows]
        return Rates(-rho_i * s, None)


def hydrostatic_density(y: Array, phys: Physics) -> Array:
    """ρ_H(y): the Tait-law density of still water at height ``y`` (m) below the level.

    ρ_H = ρ0 (1 + γ g (level - y) / c0²)^(1/γ) (kg/m³), the density whose pressure is
    ρ0 g (level - y): the initial state of every scene at rest.
    """
    base = 1.0 + phys.gamma * phys.g * (phys.level - y) / phys.c0**2
    return phys.rho0 * jnp.clip(base, 1e-6, None) ** (1.0 / phys.gamma)


class RusanovDiffusion:
    """Rusanov density flux (Ferrari et al. 2009): D_i = Σ_j ψ_ij n_ij·∇_i W_ij V_j.

    ψ_ij = c_ij (ρ_j - ρ_i - Δρ_ij), c_ij = max(c_i, c_j). With ``hydrostatic=True`` the
    hydrostatic density difference between the two heights, Δρ_ij = ρ_H(y_j) - ρ_H(y_i)
    (:func:`hydrostatic_density`), is removed from the jump, so still water has no flux
    at all; it is computed per point, not per pair: ρ_j - ρ_i - Δρ_ij = ρ̃_j - ρ̃_i with
    ρ̃ = ρ - ρ_H(y). Without gravity it must be off.
    """

    def __init__(self, hydrostatic: bool = True):
        self.hydrostatic = hydrostatic
        self.name = "rusanov" if hydrostatic else "rusanov-plain"

    def __call__(self, geom: PairGeometry, f: Fields, phys: Physics) -> Rates:
        c_ij = jnp.maximum(gather_i(geom, f.c), gather_j(geom, f.c))
        rho = f.rho - hydrostatic_density(f.x[:, 1], phys) if self.hydrostatic else f.rho
        jump = gather_j(geom, rho) - gather_i(geom, rho)
        n_dot_grad = _dot(geom.xij, geom.grad_w) / geom.r
        s = reduce(geom.pairs, c_ij * jump * n_dot_grad * gather_j(geom, f.vol))
        return Rates(s, None)


def renormalised_density_gradient(geom: PairGeometry, f: Fields) -> Array:
    """⟨∇ρ⟩ᴸ_i = L_i Σ_j (ρ_j - ρ_i) ∇_i W_ij V_j, L_i = [Σ_j x_ij ⊗ ∇_i W_ij V_j]⁻¹.

    Where the matrix is near singular (isolated particles) the identity replaces L_i.
    Returns [rows, 2] (kg/m⁴).
    """
    vol_j = gather_j(geom, f.vol)
    jump = gather_j(geom, f.rho) - gather_i(geom, f.rho)
    raw = reduce(geom.pairs, (jump * vol_j)[..., None] * geom.grad_w)
    m = reduce(geom.pairs, vol_j[..., None, None] * geom.xij[..., :, None] * geom.grad_w[..., None, :])
    det = m[:, 0, 0] * m[:, 1, 1] - m[:, 0, 1] * m[:, 1, 0]
    ok = jnp.abs(det) > 1e-2
    det_safe = jnp.where(ok, det, 1.0)
    inv = (
        jnp.stack(
            [
                jnp.stack([m[:, 1, 1], -m[:, 0, 1]], axis=-1),
                jnp.stack([-m[:, 1, 0], m[:, 0, 0]], axis=-1),
            ],
            axis=-2,
        )
        / det_safe[:, None, None]
    )
    inv = jnp.where(ok[:, None, None], inv, jnp.broadcast_to(jnp.eye(2, dtype=m.dtype), inv.shape))
    return jnp.einsum("nab,nb->na", inv, raw)


class DeltaSPHDiffusion:
    """δ-SPH density diffusion (Antuono et al. 2010): D_i = Σ_j ψ_ij n_ij·∇_i W_ij V_j.

    ψ_ij = δ c0 ε (2(ρ_j - ρ_i)/r - (⟨∇ρ⟩ᴸ_i + ⟨∇ρ⟩ᴸ_j)·n_ij). A ghost sender has no
    gradient of its own; it takes its receiver's.
    """

    name = "delta-sph"

    def __call__(self, geom: PairGeometry, f: Fields, phys: Physics) -> Rates:
        n_rows = geom.pairs.n_rows
        grad_rho = renormalised_density_gradient(geom, f)
        grad_i = grad_rho[geom.pairs.row]
        j = geom.pairs.j
        grad_j = jnp.where((j < n_rows)[..., None], grad_rho[jnp.clip(j, 0, n_rows - 1)], grad_i)
        nij = geom.xij / geom.r[..., None]
        jump = gather_j(geom, f.rho) - gather_i(geom, f.rho)
        psi = phys.delta * phys.c0 * phys.eps * (2.0 * jump / geom.r - _dot(grad_i + grad_j, nij))
        s = reduce(geom.pairs, psi * _dot(nij, geom.grad_w) * gather_j(geom, f.vol))
        return Rates(s, None)


class PressureForce:
    """Du_i/Dt = -(1/ρ_i) Σ_j (P_i + P_j) ∇_i W_ij V_j."""

    name = "pressure"

    def __call__(self, geom: PairGeometry, f: Fields, phys: Physics) -> Rates:
        psum = gather_i(geom, f.p) + gather_j(geom, f.p)
        s = reduce(geom.pairs, (psum * gather_j(geom, f.vol))[..., None] * geom.grad_w)
        return Rates(None, -s / f.rho[: geom.pairs.n_rows, None])


class ArtificialViscosity:
    """Du_i/Dt += α ε c0 ρ0/ρ_i Σ_j π_ij ∇_i W_ij V_j, π_ij = u_ij·x_ij / r² (Monaghan)."""

    name = "viscosity"

    def __call__(self, geom: PairGeometry, f: Fields, phys: Physics) -> Rates:
        uij = gather_j(geom, f.u) - gather_i(geom, f.u)
        pi = _dot(uij, geom.xij) / geom.r**2
        s = reduce(geom.pairs, (pi * gather_j(geom, f.vol))[..., None] * geom.grad_w)
        coef = phys.alpha * phys.eps * phys.c0 * phys.rho0
        return Rates(None, coef * s / f.rho[: geom.pairs.n_rows, None])


class Gravity:
    """Du_i/Dt += (0, -g)."""

    name = "gravity"

    def __call__(self, geom: PairGeometry, f: Fields, phys: Physics) -> Rates:
        n = geom.pairs.n_rows
        g = jnp.stack([jnp.zeros((), f.u.dtype), -jnp.asarray(phys.g, f.u.dtype)])
        return Rates(None, jnp.broadcast_to(g, (n, 2)))


TERMS = {
    "continuity": Continuity,
    "rusanov": lambda: RusanovDiffusion(hydrostatic=True),
    "rusanov-plain": lambda: RusanovDiffusion(hydrostatic=False),
    "delta-sph": DeltaSPHDiffusion,
    "pressure": PressureForce,
    "viscosity": ArtificialViscosity,
    "gravity": Gravity,
}


def sum_rates(terms: tuple, geom: PairGeometry, f: Fields, phys: Physics) -> Rates:
    """Adds the contributions of ``terms`` (the scene's tuple) for the receiver rows."""
    n = geom.pairs.n_rows
    drho = jnp.zeros((n,), f.rho.dtype)
    du = jnp.zeros((n, 2), f.u.dtype)
    for term in terms:
        r = term(geom, f, phys)
        if r.drho is not None:
            drho = drho + r.drho
        if r.du is not None:
            du = du + r.du
    return Rates(drho, du)
