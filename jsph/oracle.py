"""All-pairs O(N²) forms of the right-hand-side terms: test oracles, never used in a run.

Each function takes receivers ``x_i`` [n, 2] with their fields and senders ``x_j`` [m, 2]
with theirs, and sums every pair inside the kernel's support directly by broadcasting,
following the formulas of ``shared/design.md`` term by term (no shared code with
:mod:`jsph.terms` but the kernel). Receivers are the first n senders (self pairs skipped).
"""

from __future__ import annotations

import jax.numpy as jnp

from jsph.kernels import Kernel


def _pairs(kernel: Kernel, eps, xi, xj):
    d = xj[None, :, :] - xi[:, None, :]  # x_ij = x_j - x_i, [n, m, 2]
    r = jnp.sqrt(jnp.sum(d**2, axis=-1))
    n = xi.shape[0]
    not_self = jnp.arange(xj.shape[0])[None, :] != jnp.arange(n)[:, None]
    inside = not_self & (r < kernel.support * eps)
    r_safe = jnp.where(inside, r, 1.0)
    grad = jnp.where(inside[..., None], kernel.grad_factor(r_safe, eps)[..., None] * d, 0.0)
    return d, r_safe, grad, inside


def continuity(kernel, eps, xi, ui, rhoi, xj, uj, volj):
    """-ρ_i Σ_j (u_j - u_i)·∇_i W_ij V_j  -> [n]."""
    _, _, grad, _ = _pairs(kernel, eps, xi, xj)
    uij = uj[None, :, :] - ui[:, None, :]
    return -rhoi * jnp.einsum("nmd,nmd,m->n", uij, grad, volj)


def rusanov(kernel, eps, xi, rhoi, ci, xj, rhoj, cj, volj, rho0=None, c0=None, g=None, gamma=7.0, level=0.0, beta=1.0):
    """Σ_j β max(c_i, c_j) (ρ_j - ρ_i - Δρ_ij) n_ij·∇_i W_ij V_j -> [n]; Δρ only when g is given.

    Δρ_ij = ρ_H(y_j) - ρ_H(y_i), ρ_H(y) the Tait density at pressure ρ0 g (level - y).
    """
    d, r, grad, inside = _pairs(kernel, eps, xi, xj)
    jump = rhoj[None, :] - rhoi[:, None]
    if g is not None:

        def rho_h(y):
            return rho0 * (1.0 + gamma * rho0 * g * (level - y) / (rho0 * c0**2)) ** (1.0 / gamma)

        jump = jump - (rho_h(xj[:, 1])[None, :] - rho_h(xi[:, 1])[:, None])
    cij = jnp.maximum(ci[:, None], cj[None, :])
    ndotgrad = jnp.sum(d * grad, axis=-1) / r
    return jnp.sum(jnp.where(inside, beta * cij * jump * ndotgrad * volj[None, :], 0.0), axis=1)


def density_gradient(kernel, eps, xi, rhoi, xj, rhoj, volj):
    """Renormalised ⟨∇ρ⟩ᴸ_i  -> [n, 2]."""
    d, _, grad, _ = _pairs(kernel, eps, xi, xj)
    jump = rhoj[None, :] - rhoi[:, None]
    raw = jnp.einsum("nm,nmd,m->nd", jump, grad, volj)
    mat = jnp.einsum("nma,nmb,m->nab", d, grad, volj)
    return jnp.linalg.solve(mat, raw[..., None])[..., 0]


def delta_sph(kernel, eps, xi, rhoi, gradi, xj, rhoj, gradj, volj, delta, c0):
    """Σ_j δ c0 ε (2(ρ_j - ρ_i)/r - (G_i + G_j)·n_ij) n_ij·∇_i W_ij V_j -> [n].

    ``gradj`` [m, 2] holds the senders' gradients for the first len(gradj) senders; the
    others (ghosts) take their receiver's.
    """
    d, r, grad, inside = _pairs(kernel, eps, xi, xj)
    nij = d / r[..., None]
    own = jnp.arange(xj.shape[0]) < gradj.shape[0]
    gj = jnp.concatenate([gradj, jnp.zeros((xj.shape[0] - gradj.shape[0], 2), gradj.dtype)])
    gradj = jnp.where(own[None, :, None], gj[None, :, :], gradi[:, None, :])
    psi = (
        delta
        * c0
        * eps
        * (2.0 * (rhoj[None, :] - rhoi[:, None]) / r - jnp.sum((gradi[:, None, :] + gradj) * nij, axis=-1))
    )
    return jnp.sum(jnp.where(inside, psi * jnp.sum(nij * grad, axis=-1) * volj[None, :], 0.0), axis=1)


def pressure_force(kernel, eps, xi, pi, rhoi, xj, pj, volj):
    """-(1/ρ_i) Σ_j (P_i + P_j) ∇_i W_ij V_j  -> [n, 2]."""
    _, _, grad, _ = _pairs(kernel, eps, xi, xj)
    return -jnp.einsum("nm,nmd,m->nd", pi[:, None] + pj[None, :], grad, volj) / rhoi[:, None]


def viscosity(kernel, eps, xi, ui, rhoi, xj, uj, volj, alpha, c0, rho0):
    """α ε c0 ρ0/ρ_i Σ_j (u_ij·x_ij / r²) ∇_i W_ij V_j  -> [n, 2]."""
    d, r, grad, inside = _pairs(kernel, eps, xi, xj)
    uij = uj[None, :, :] - ui[:, None, :]
    pi = jnp.where(inside, jnp.sum(uij * d, axis=-1) / r**2, 0.0)
    return alpha * eps * c0 * rho0 * jnp.einsum("nm,nmd,m->nd", pi, grad, volj) / rhoi[:, None]


def gradient(kernel, eps, xi, fi, xj, fj, volj):
    """∇f_i = Σ_j (f_j - f_i) ∇_i W_ij V_j -> [n, 2] (the plain SPH gradient)."""
    d, r, grad, inside = _pairs(kernel, eps, xi, xj)
    return jnp.einsum("nm,nmd,m->nd", fj[None, :] - fi[:, None], grad, volj)


def shifting(kernel, eps, xi, ui, xj, volj, shift, spacing):
    """The particle-shifting velocity -A ε U ∇C' with its free-surface treatment -> [n, 2].

    ∇C'_i = Σ_j (1 + 0.2 (W_ij / W(δx))⁴) ∇_i W_ij V_j; U = max |u_i|; where ∇·r_i =
    Σ_j x_ij·∇_i W_ij V_j is below 1.98 the outward part (along -∇C/|∇C|, ∇C without the
    factor) is taken off by the weight 1 - (∇·r - 1.8)/0.18 (all of it below 1.8), and below
    ∇·r = 1 the shift fades linearly to 0 at 0.5.
    """
    d, r, grad, inside = _pairs(kernel, eps, xi, xj)
    w = jnp.where(inside, kernel.w(r, eps), 0.0)
    factor = 1.0 + 0.2 * (w / kernel.w(jnp.asarray(spacing), eps)) ** 4
    plain = jnp.einsum("nmd,m->nd", grad, volj)
    boosted = jnp.einsum("nm,nmd,m->nd", factor, grad, volj)
    div = jnp.einsum("nmd,nmd,m->n", d, grad, volj)
    speed = jnp.max(jnp.sqrt(jnp.sum(ui**2, axis=1)))
    du = -shift * eps * speed * boosted
    normal = -plain / jnp.linalg.norm(plain, axis=1, keepdims=True)
    outward = jnp.maximum(jnp.sum(du * normal, axis=1), 0.0)
    taken = 1.0 - jnp.clip((div - 1.8) / 0.18, 0.0, 1.0)
    fade = jnp.clip((div - 0.5) / 0.5, 0.0, 1.0)
    return fade[:, None] * (du - (taken * outward)[:, None] * normal)
