"""Right-hand-side terms of the weakly compressible Euler equations, in pair form.

A term is a small object with up to three parts, all pure functions:

- ``pair(view, physics) -> PairRates``: its contribution from one pair i–j (see
  :class:`jsph.pairs.PairView`), summed over the pairs with every other term's in one pass;
- ``rows(points, physics) -> PairRates``: a per-particle contribution (gravity);
- ``prepare(sum_pairs, points, physics) -> dict``: extra per-point values its pair function
  reads, computed before the pass (the hydrostatic-free density of the Rusanov flux, the
  renormalised density gradient of δ-SPH, which is a pair sum of its own).

A scene lists its terms in one tuple (see :func:`sum_rates`); a term not listed is not in
the compiled step. Notation as in ``shared/design.md``: x_ij = x_j - x_i, u_ij = u_j - u_i,
n_ij = x_ij / r, V_j = m_j / ρ_j, ∇_i W_ij the kernel gradient with respect to x_i.

References: Lu et al. (2021) eqs. 2–7; Ferrari et al. (2009) for the Rusanov flux;
Antuono et al. (2010) for δ-SPH; Monaghan (1992) for the artificial viscosity.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple, Optional

import jax.numpy as jnp

from jsph.kernels import Kernel, truncated_gaussian
from jsph.pairs import Pairs, PairView, pair_sum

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
      shift: particle-shifting coefficient A (dimensionless, see :class:`Shifting`).
      beta: Rusanov flux coefficient β (dimensionless, see :class:`RusanovDiffusion`).
    """

    rho0: float
    c0: float
    gamma: float
    g: float
    eps: float
    alpha: float = 0.02
    delta: float = 0.1
    level: float = 0.0
    shift: float = 2.0
    beta: float = 1.0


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
    """Time derivatives of the fluid particles: ``drho`` [N] (kg/m³/s), ``du`` [N, 2] (m/s²),
    and ``shift`` [N, 2] (m/s), a velocity the particles move with on top of their own (the
    particle shifting of :class:`Shifting`), or None; ``groups`` [N, Q, 2] (m/s²), the part
    of du that each of Q groups of senders exerts, or None (see :func:`sum_rates`)."""

    drho: Optional[Array]
    du: Optional[Array]
    shift: Optional[Array] = None
    groups: Optional[Array] = None


class PairRates(NamedTuple):
    """A term's contribution, per pair or per particle: ``drho`` (kg/m³/s) and the two
    components ``ax``, ``ay`` (m/s²) of Du/Dt; None where the term adds nothing."""

    drho: Optional[Array] = None
    ax: Optional[Array] = None
    ay: Optional[Array] = None


def point_values(f: Fields) -> dict:
    """The per-point values a pair function may read, as 1-D arrays over all senders.

    Keys: ``x, y`` (m), ``u, v`` (m/s), ``rho`` (kg/m³), ``p`` (Pa), ``c`` (m/s), ``vol``
    (m²), ``inv_rho`` (m³/kg).
    """
    return {
        "x": f.x[:, 0],
        "y": f.x[:, 1],
        "u": f.u[:, 0],
        "v": f.u[:, 1],
        "rho": f.rho,
        "p": f.p,
        "c": f.c,
        "vol": f.vol,
        "inv_rho": 1.0 / f.rho,
    }


class Term:
    """Base of the right-hand-side terms: a term overrides the parts it has."""

    name = "term"

    def prepare(self, sum_pairs: Callable, points: dict, phys: Physics) -> dict:
        """Extra per-point values (dict of [M] arrays) for :meth:`pair`; none by default."""
        return {}

    def pair(self, v: PairView, phys: Physics) -> Optional[PairRates]:
        """The contribution of the pairs in ``v`` (or a dict of the term's own named sums, for
        its :meth:`finish`); None when the term has no pair part."""
        return None

    def rows(self, points: dict, phys: Physics) -> Optional[PairRates]:
        """A per-particle contribution from the receivers' values; None by default."""
        return None

    def finish(self, total: dict, points: dict, phys: Physics) -> dict:
        """The summed rates after the pass (``total``: name -> [rows] array, the term's own
        sums among them) with the term's sums turned into what it adds; unchanged by default."""
        return total


class Continuity(Term):
    """Dρ_i/Dt = -ρ_i Σ_j u_ij · ∇_i W_ij V_j."""

    name = "continuity"

    def pair(self, v: PairView, phys: Physics) -> PairRates:
        uij_dot_x = (v.j["u"] - v.i["u"]) * v.dx + (v.j["v"] - v.i["v"]) * v.dy
        return PairRates(drho=-v.i["rho"] * uij_dot_x * v.grad * v.j["vol"])


def hydrostatic_density(y: Array, phys: Physics) -> Array:
    """ρ_H(y): the Tait-law density of still water at height ``y`` (m) below the level.

    ρ_H = ρ0 (1 + γ g (level - y) / c0²)^(1/γ) (kg/m³), the density whose pressure is
    ρ0 g (level - y): the initial state of every scene at rest.
    """
    base = 1.0 + phys.gamma * phys.g * (phys.level - y) / phys.c0**2
    return phys.rho0 * jnp.clip(base, 1e-6, None) ** (1.0 / phys.gamma)


class RusanovDiffusion(Term):
    """Rusanov density flux (Ferrari et al. 2009): D_i = Σ_j ψ_ij n_ij·∇_i W_ij V_j.

    ψ_ij = β c_ij (ρ_j - ρ_i - Δρ_ij), c_ij = max(c_i, c_j), β = ``phys.beta`` (1 in Ferrari
    et al.; the flux c0 Δρ is Δp/c0, so a smaller β is a weaker diffusion, as δ-SPH's
    δ c0 ε 2Δρ/r is β ≈ 2δε/r ≈ 0.27 for δ = 0.1 at r = δx, ε = 1.33 δx). With ``hydrostatic=True`` the
    hydrostatic density difference between the two heights, Δρ_ij = ρ_H(y_j) - ρ_H(y_i)
    (:func:`hydrostatic_density`), is removed from the jump, so still water has no flux
    at all; it is computed per point, not per pair: ρ_j - ρ_i - Δρ_ij = ρ̃_j - ρ̃_i with
    ρ̃ = ρ - ρ_H(y). Without gravity it must be off. n_ij·∇_i W_ij = F(r) r.
    """

    def __init__(self, hydrostatic: bool = True):
        self.hydrostatic = hydrostatic
        self.name = "rusanov" if hydrostatic else "rusanov-plain"

    def prepare(self, sum_pairs, points, phys):
        rho = points["rho"] - hydrostatic_density(points["y"], phys) if self.hydrostatic else points["rho"]
        return {"rho_jump": rho}

    def pair(self, v, phys):
        c_ij = jnp.maximum(v.i["c"], v.j["c"])
        jump = v.j["rho_jump"] - v.i["rho_jump"]
        return PairRates(drho=phys.beta * c_ij * jump * v.grad * v.r * v.j["vol"])


def renormalised_density_gradient(sum_pairs: Callable, points: dict) -> tuple[Array, Array]:
    """⟨∇ρ⟩ᴸ_i = L_i Σ_j (ρ_j - ρ_i) ∇_i W_ij V_j, L_i = [Σ_j x_ij ⊗ ∇_i W_ij V_j]⁻¹.

    ``sum_pairs(fn)`` sums a pair function over the receivers' pairs. Where the matrix is
    near singular (isolated particles) the identity replaces L_i. Returns the two
    components, [rows] each (kg/m⁴).
    """

    def moments(v: PairView):
        gv = v.grad * v.j["vol"]
        jump = (v.j["rho"] - v.i["rho"]) * gv
        # m_ab = Σ x_ij,a (∇W)_b V_j = Σ F V_j x_ij,a x_ij,b (symmetric)
        return jump * v.dx, jump * v.dy, gv * v.dx * v.dx, gv * v.dx * v.dy, gv * v.dy * v.dy

    bx, by, mxx, mxy, myy = sum_pairs(moments)
    det = mxx * myy - mxy * mxy
    ok = jnp.abs(det) > 1e-2
    det_safe = jnp.where(ok, det, 1.0)
    gx = jnp.where(ok, (myy * bx - mxy * by) / det_safe, bx)
    gy = jnp.where(ok, (mxx * by - mxy * bx) / det_safe, by)
    return gx, gy


class DeltaSPHDiffusion(Term):
    """δ-SPH density diffusion (Antuono et al. 2010): D_i = Σ_j ψ_ij n_ij·∇_i W_ij V_j.

    ψ_ij = δ c0 ε (2(ρ_j - ρ_i)/r - (⟨∇ρ⟩ᴸ_i + ⟨∇ρ⟩ᴸ_j)·n_ij). A ghost sender has no
    gradient of its own; it takes its receiver's.
    """

    name = "delta-sph"

    def prepare(self, sum_pairs, points, phys):
        gx, gy = renormalised_density_gradient(sum_pairs, points)
        n_rows, m = gx.shape[0], points["x"].shape[0]
        pad = jnp.zeros((m - n_rows,), gx.dtype)
        own = jnp.concatenate([jnp.ones((n_rows,), gx.dtype), pad])
        return {"grad_rho_x": jnp.concatenate([gx, pad]), "grad_rho_y": jnp.concatenate([gy, pad]), "own_grad": own}

    def pair(self, v, phys):
        own = v.j["own_grad"]
        gx = v.i["grad_rho_x"] + own * v.j["grad_rho_x"] + (1.0 - own) * v.i["grad_rho_x"]
        gy = v.i["grad_rho_y"] + own * v.j["grad_rho_y"] + (1.0 - own) * v.i["grad_rho_y"]
        g_dot_n = (gx * v.dx + gy * v.dy) / v.r
        psi = phys.delta * phys.c0 * phys.eps * (2.0 * (v.j["rho"] - v.i["rho"]) / v.r - g_dot_n)
        return PairRates(drho=psi * v.grad * v.r * v.j["vol"])


class PressureForce(Term):
    """Du_i/Dt = -(1/ρ_i) Σ_j (P_i + P_j) ∇_i W_ij V_j."""

    name = "pressure"

    def pair(self, v, phys):
        s = -(v.i["p"] + v.j["p"]) * v.j["vol"] * v.grad * v.i["inv_rho"]
        return PairRates(ax=s * v.dx, ay=s * v.dy)


class ArtificialViscosity(Term):
    """Du_i/Dt += α ε c0 ρ0/ρ_i Σ_j π_ij ∇_i W_ij V_j, π_ij = u_ij·x_ij / r² (Monaghan)."""

    name = "viscosity"

    def pair(self, v, phys):
        pi = ((v.j["u"] - v.i["u"]) * v.dx + (v.j["v"] - v.i["v"]) * v.dy) / v.r**2
        coef = phys.alpha * phys.eps * phys.c0 * phys.rho0
        s = coef * pi * v.j["vol"] * v.grad * v.i["inv_rho"]
        return PairRates(ax=s * v.dx, ay=s * v.dy)


class Shifting(Term):
    """Particle shifting: the particles move with u + δu, δu down the gradient of their
    concentration, so a disordered distribution relaxes towards a uniform one.

    δu_i = -A ε U ∇C'_i,  ∇C'_i = Σ_j [1 + R (W_ij / W(δx))⁴] ∇_i W_ij V_j,

    A the coefficient ``phys.shift``, U the largest fluid speed (the δ⁺-SPH scale of Sun et
    al. 2017, whose δr = δt δu has this form), R = 0.2 the anti-clumping factor of Monaghan
    (2000) as in Lind et al. (2012) and Sun et al. (2017). Ghosts are senders, so a wall's
    side is complete. At the free surface the concentration falls off by itself, not by
    disorder, so there the shift keeps only its part along the surface where it points out
    of the water: with the divergence of position ∇·r_i = Σ_j F(r) r² V_j (2 inside, about 1
    on a flat surface) and the outward normal n = -∇C/|∇C| (the plain gradient), δu loses
    max(δu·n, 0) n by the weight 1 - clip((∇·r - 1.8)/0.18, 0, 1) (the band a few δx deep
    where the kernel is cut by the surface: with the weight starting at 1.5 instead, the
    particles there were pushed up, and a still tank's wall force read 4.9 % high against
    1.3 % without shifting at h/8, `benchmarks/rebound_resolution.py`), and fades to zero
    for ∇·r from 1 to 0.5 (splashes). By default the density and the velocity are not
    corrected for the shift (Sun et al. 2017 leave it out too: in still water δu ∝ U is
    small); with ``ale`` a particle carries the fields of where it is moved to, the
    arbitrary-Lagrangian-Eulerian terms of Sun et al. (2019):

    Dρ_i/Dt += δu_i · ∇ρ_i,  Du_i/Dt += (δu_i · ∇) u_i,  ∇f_i = Σ_j (f_j - f_i) ∇_i W_ij V_j.

    Args:
      spacing_over_eps: δx/ε, where W(δx) is taken (default: ε = 1.33 δx, the scenes' default).
      kernel: the scene's kernel (default: the truncated Gaussian).
      ale: move the density and the velocity with the shift (default False).
    """

    name = "shifting"
    clump = 0.2  # R
    surface = (1.8, 1.98)  # ∇·r from which the outward part is kept in full
    splash = (0.5, 1.0)  # ∇·r over which the shift fades in

    def __init__(self, spacing_over_eps: float = 1.0 / 1.33, kernel: Optional[Kernel] = None, ale: bool = False):
        self.spacing_over_eps = float(spacing_over_eps)
        self.kernel = kernel if kernel is not None else truncated_gaussian()
        self.ale = bool(ale)

    def pair(self, v, phys):
        w0 = self.kernel.w(jnp.asarray(self.spacing_over_eps) * phys.eps, phys.eps)
        gv = v.grad * v.j["vol"]
        boost = 1.0 + self.clump * (v.w / w0) ** 4
        out = {
            "shift_cx": gv * v.dx,
            "shift_cy": gv * v.dy,
            "shift_sx": boost * gv * v.dx,
            "shift_sy": boost * gv * v.dy,
            "shift_div": gv * v.r * v.r,
        }
        if self.ale:  # the gradients of ρ, u and v, each component (f_j - f_i) ∇_i W_ij V_j
            for name in ("rho", "u", "v"):
                jump = (v.j[name] - v.i[name]) * gv
                out[f"shift_{name}_x"], out[f"shift_{name}_y"] = jump * v.dx, jump * v.dy
        return out

    def finish(self, total, points, phys):
        total = dict(total)
        cx, cy = total.pop("shift_cx"), total.pop("shift_cy")
        sx, sy, div = total.pop("shift_sx"), total.pop("shift_sy"), total.pop("shift_div")
        speed = _sqrt0(jnp.max(points["u"] ** 2 + points["v"] ** 2))
        scale = -phys.shift * phys.eps * speed
        ux, uy = scale * sx, scale * sy
        norm = _sqrt0(cx * cx + cy * cy)
        safe = jnp.where(norm > 0.0, norm, 1.0)
        nx, ny = jnp.where(norm > 0.0, -cx / safe, 0.0), jnp.where(norm > 0.0, -cy / safe, 0.0)
        out = jnp.maximum(ux * nx + uy * ny, 0.0)
        lo, hi = self.surface
        keep = jnp.clip((div - lo) / (hi - lo), 0.0, 1.0)
        a, b = self.splash
        fade = jnp.clip((div - a) / (b - a), 0.0, 1.0)
        total["sx"] = fade * (ux - (1.0 - keep) * out * nx)
        total["sy"] = fade * (uy - (1.0 - keep) * out * ny)
        if self.ale:
            along = {name: total.pop(f"shift_{name}_x") * total["sx"] + total.pop(f"shift_{name}_y") * total["sy"]
                     for name in ("rho", "u", "v")}  # fmt: skip
            zero = jnp.zeros_like(total["sx"])
            total["drho"] = total.get("drho", zero) + along["rho"]
            total["ax"] = total.get("ax", zero) + along["u"]
            total["ay"] = total.get("ay", zero) + along["v"]
        return total


def _sqrt0(x):
    """√x for x ≥ 0 whose derivative at 0 is 0, not ∞ (a run from rest, differentiated,
    would otherwise get 0 · ∞ = NaN)."""
    positive = x > 0.0
    return jnp.where(positive, jnp.sqrt(jnp.where(positive, x, 1.0)), 0.0)


class Gravity(Term):
    """Du_i/Dt += (0, -g)."""

    name = "gravity"

    def rows(self, points, phys):
        return PairRates(ay=jnp.full_like(points["y"], -phys.g))


TERMS = {
    "continuity": Continuity,
    "rusanov": lambda: RusanovDiffusion(hydrostatic=True),
    "rusanov-plain": lambda: RusanovDiffusion(hydrostatic=False),
    "delta-sph": DeltaSPHDiffusion,
    "pressure": PressureForce,
    "viscosity": ArtificialViscosity,
    "gravity": Gravity,
    "shifting": Shifting,
}


def _add(total: dict, part) -> dict:
    """``total`` plus ``part``: a :class:`PairRates` or a dict of a term's own named sums."""
    if part is not None:
        items = part.items() if isinstance(part, dict) else part._asdict().items()
        for key, value in items:
            if value is not None:
                total[key] = value if key not in total else total[key] + value
    return total


def sum_rates(
    terms: tuple,
    pairs: Pairs,
    f: Fields,
    phys: Physics,
    kernel: Kernel,
    groups: Optional[tuple[Array, tuple[int, ...]]] = None,
) -> Rates:
    """Adds the contributions of ``terms`` (the scene's tuple) for the receiver rows of
    ``pairs`` (the first ``pairs.n_rows`` points of ``f``), in one pass over the pairs.

    With ``groups = (group [M], ids)`` (each sender's group, and the Q groups wanted), the
    same pass also sums the pair accelerations (every term's) that each group's senders
    exert into ``Rates.groups``: since every pair force is antisymmetric
    (m_i a_ij = -m_j a_ji), what the fluid exerts on itself cancels, and Σ_i m_i du_i is the
    ghosts' force (by group, :class:`jsph.walls.GhostGroups`) plus the rows' terms."""
    n = pairs.n_rows
    points = point_values(f)
    ids = () if groups is None else tuple(groups[1])
    if ids:
        points["sender_group"] = groups[0]

    def sum_pairs(fn):  # over the current ``points``, the receivers their first n rows
        return pair_sum(pairs, {k: a[:n] for k, a in points.items()}, points, kernel, phys.eps, fn)

    for term in terms:
        points = {**points, **term.prepare(sum_pairs, points, phys)}

    def all_pairs(v: PairView) -> dict:
        total: dict = {}
        for term in terms:
            total = _add(total, term.pair(v, phys))
        ax, ay = total.get("ax"), total.get("ay")
        for q in ids if ax is not None else ():
            mine = (v.j["sender_group"] == q).astype(ax.dtype)
            total[f"group{q}_ax"], total[f"group{q}_ay"] = mine * ax, mine * ay
        return total

    total = sum_pairs(all_pairs)
    receivers = {k: a[:n] for k, a in points.items()}
    for term in terms:
        total = _add(total, term.rows(receivers, phys))
    for term in terms:
        total = term.finish(total, receivers, phys)
    zero = jnp.zeros((n,), f.rho.dtype)
    drho = total.get("drho", zero)
    du = jnp.stack([total.get("ax", zero), total.get("ay", zero)], axis=-1)
    shift = jnp.stack([total["sx"], total["sy"]], axis=-1) if "sx" in total else None
    by_group = None
    if ids:
        parts = [jnp.stack([total.get(f"group{q}_ax", zero), total.get(f"group{q}_ay", zero)], -1) for q in ids]
        by_group = jnp.stack(parts, axis=1)
    return Rates(drho, du, shift, by_group)
