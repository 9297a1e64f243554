"""Piston wave makers: the stroke x_b(t) (m) and its velocity (m/s) as pure functions.

- :func:`regular_stroke`: x_b = a sin(ωt/(4k)) sin(ωt) for t < kT (a ramp of k periods),
  a sin(ωt) after.
- :func:`goring_stroke`: the solitary-wave stroke of Goring (1978),
  x_b = (a/(κh)) [tanh(κ(ct - x_b) - κλ) + tanh(κλ)], κ = sqrt(3a/(4h³)), λ = 3.8/κ,
  solved by Newton's method; differentiable in a and h by the implicit function theorem.
  ``width="rayleigh"`` builds the same stroke for Rayleigh's wider sech², κ = sqrt(3a/(4h²(h + a)))
  (:func:`goring_kappa`).
- :func:`exact_stroke`: the same piston law, u_b = c η/(h + η) at the piston, for the exact
  (fully nonlinear Euler) solitary wave tabulated in ``jsph/data/solitary_wave_exact``, built
  by :func:`permanent_form_stroke` from its profile; :func:`solitary_stroke` picks one of the
  three by name (:data:`SOLITARY_FORMS`).
- :func:`series_stroke`: a measured paddle signal, linearly interpolated.

All take ``t`` (s, any shape) and return ``(x_b, u_b)``.

On the celerity: the extracted text of Lu et al. (2021) reads eq. 16 as
c = sqrt(g h)(1 + a/h), but the paper says eqs. 15 and 16 differ insignificantly for
a/h < 0.4, which holds only for c = sqrt(g h (1 + a/h)) = sqrt(g (h + a)) (Boussinesq,
Rayleigh), the form used here (:func:`solitary_celerity`).
"""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np

Array = jnp.ndarray
G = 9.81


def regular_stroke(t: Array, a: Array, f: Array, ramp_periods: float = 2.0) -> tuple[Array, Array]:
    """Regular-wave piston stroke of amplitude ``a`` (m) and frequency ``f`` (Hz), ramped."""
    w = 2.0 * jnp.pi * f
    k = ramp_periods
    ramp_t = k / f
    s, c = jnp.sin(w * t), jnp.cos(w * t)
    r, dr = jnp.sin(w * t / (4.0 * k)), w / (4.0 * k) * jnp.cos(w * t / (4.0 * k))
    on = t < ramp_t
    x = a * jnp.where(on, r * s, s)
    u = a * jnp.where(on, dr * s + r * w * c, w * c)
    return x, u


def solitary_celerity(a: Array, h: Array, g: float = G) -> Array:
    """First-order solitary-wave celerity c = sqrt(g (h + a)) (m/s), eq. 16 of Lu et al."""
    return jnp.sqrt(g * (h + a))


def solitary_celerity_higher(a: Array, h: Array, g: float = G) -> Array:
    """Wehausen & Laitone's c = sqrt(g h) (1 + a/(2h) - 3/20 (a/h)²) (m/s), eq. 15."""
    e = a / h
    return jnp.sqrt(g * h) * (1.0 + 0.5 * e - 0.15 * e**2)


GORING_WIDTHS = ("kdv", "rayleigh")


def goring_kappa(a: Array, h: Array, width: str = "kdv") -> Array:
    """κ (1/m) of the solitary wave η = a sech²(κ(x - ct)) that Goring's stroke is built for.

    ``"kdv"``: κ = √(3a/(4h³)), the first-order (KdV) soliton of Goring (1978) and Lu et al.
    (2021). ``"rayleigh"``: κ = √(3a/(4h²(h + a))), Rayleigh's (1876) solitary wave, with the
    same celerity √(g(h + a)); it is the Serre–Green–Naghdi equations' exact solitary wave
    and wider by √(1 + a/h). The stroke's form (x_b from u_b = cη/(h + η)) is the same for both.
    """
    if width == "kdv":
        return jnp.sqrt(3.0 * a / (4.0 * h**3))
    if width == "rayleigh":
        return jnp.sqrt(3.0 * a / (4.0 * h**2 * (h + a)))
    raise ValueError(f"width = {width!r}: allowed one of {', '.join(GORING_WIDTHS)}")


def goring_constants(a: Array, h: Array, g: float = G, width: str = "kdv"):
    """(κ (1/m), λ (m), c (m/s), A = a/(κh) (m)) of Goring's stroke (κ of :func:`goring_kappa`)."""
    kappa = goring_kappa(a, h, width)
    lam = 3.8 / kappa
    c = solitary_celerity(a, h, g)
    return kappa, lam, c, a / (kappa * h)


def goring_crest_time(x, a, h, g: float = G, width: str = "kdv") -> float:
    """Time (s) at which the crest of Goring's wave reaches ``x`` (m from the piston at rest):
    (x + λ)/c, the crest starting λ = 3.8/κ behind the piston at t = 0."""
    _, lam, c, _ = goring_constants(a, h, g, width)
    return float((x + lam) / c)


def goring_stroke(
    t: Array, a: Array, h: Array, g: float = G, newton_steps: int = 30, width: str = "kdv"
) -> tuple[Array, Array]:
    """Goring's solitary-wave piston stroke and velocity for amplitude ``a`` and depth ``h`` (m),
    built for the sech² of :func:`goring_kappa` (``width``).

    Newton's method on F(x) = x - A [tanh(κ(ct - x) - κλ) + tanh(κλ)] (F' ≥ 1, so it
    converges from the explicit guess x = A[tanh(κct - κλ) + tanh(κλ)]); the iterations
    carry no derivative and one last Newton step with derivatives gives dx/d(a, h) by the
    implicit function theorem, exact at convergence, in forward and reverse mode. The
    velocity follows by implicit differentiation: u = c (a/h) s / (1 + (a/h) s), s = sech²θ.
    The total stroke is 2A = 2a/(κh).
    """
    kappa, lam, c, amp = goring_constants(a, h, g, width)
    t = jnp.asarray(t)

    def residual(x, kappa, lam, c, amp):
        return x - amp * (jnp.tanh(kappa * (c * t - x) - kappa * lam) + jnp.tanh(kappa * lam))

    def slope(x, kappa, lam, c, amp):
        th = kappa * (c * t - x) - kappa * lam
        return 1.0 + amp * kappa / jnp.cosh(th) ** 2

    consts = jax.lax.stop_gradient((kappa, lam, c, amp))
    x = amp * (jnp.tanh(kappa * c * t - kappa * lam) + jnp.tanh(kappa * lam))
    x = jax.lax.stop_gradient(x)

    def newton(_, x):
        return x - residual(x, *consts) / slope(x, *consts)

    x = jax.lax.fori_loop(0, newton_steps, newton, x)
    x = jax.lax.stop_gradient(x)
    x = x - residual(x, kappa, lam, c, amp) / slope(x, *consts)  # carries d/d(a, h)
    s = 1.0 / jnp.cosh(kappa * (c * t - x) - kappa * lam) ** 2
    e = a / h
    u = c * e * s / (1.0 + e * s)
    return x, u


SOLITARY_FORMS = GORING_WIDTHS + ("exact",)
EXACT_RANGE = (0.1, 0.7)  # a/h of the tabulated exact solitary waves
_FRONT = 1.0 / np.cosh(3.8) ** 2  # η/a where Goring's stroke starts: sech²(κλ) with κλ = 3.8


def permanent_form_stroke(t: Array, xi: Array, eta: Array, c: Array, h: Array) -> tuple[Array, Array]:
    """The piston stroke that makes a wave of permanent form η(ξ) (m, on the increasing grid
    ``xi`` (m) from the wave's front to its back, ξ measured toward the back) travel at ``c``
    (m/s) in water ``h`` (m) deep: Goring's law u_b = c η/(h + η), η taken at the piston.

    With θ the piston's place in the wave (θ = ξ[0] at t = 0), dθ/dt = c − u_b = c h/(h + η),
    so dx_b/dθ = η/h: the stroke is x_b(θ) = (1/h) ∫ η dθ (trapezoids on the grid) reached
    at t(θ) = (θ − ξ[0] + x_b(θ))/c, and x_b(t), u_b(t) are read off these by linear
    interpolation (x_b stays at its last value, u_b = 0, after the grid's end). Differentiable
    in ``eta``, ``c`` and ``h`` (the interpolation's nodes move with them).
    """
    t = jnp.asarray(t)
    xb = jnp.concatenate([jnp.zeros(1, eta.dtype), jnp.cumsum(0.5 * (eta[1:] + eta[:-1]) * jnp.diff(xi))]) / h
    tb = (xi - xi[0] + xb) / c
    ub = c * eta / (h + eta)
    x = jnp.interp(t, tb, xb)
    u = jnp.where(t > tb[-1], 0.0, jnp.interp(t, tb, ub))
    return x, u


@functools.lru_cache(maxsize=1)
def exact_table() -> np.ndarray:
    """The table of the exact Euler solitary waves shipped in ``jsph/data/solitary_wave_exact``
    (a structured array, a row per a/h: ``a_over_h``, ``Fr_exact_Euler``, ``mass_exact``,
    ``halfwidth_at_half_max_exact``, ``x_where_eta5pct_of_a_exact``, …; lengths over h)."""
    from jsph import data

    name = "solitary_wave_exact/exact_solitary_wave_euler_table.csv"
    return np.genfromtxt(data.path(name), delimiter=",", names=True)


@functools.lru_cache(maxsize=1)
def _exact_table():
    """The exact waves' profiles and table as :func:`_exact_eta_over_h` reads them: (a/h [7] of
    the profiles, x/h [601] (every 0.05 over ±15), η/a [601, 7] of each profile, half-width at
    half maximum over h [7] of each, a/h [R] of the table's rows, Froude number c/√(gh) [R],
    half-width over h [R])."""
    from jsph import data

    prof = np.genfromtxt(data.path("solitary_wave_exact/exact_solitary_wave_euler_profiles.csv"), delimiter=",")
    table = exact_table()
    ratios = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7])
    rows, widths = table["a_over_h"], table["halfwidth_at_half_max_exact"]
    shapes = prof[1:, 1:] / ratios
    return ratios, prof[1:, 0], shapes, np.interp(ratios, rows, widths), rows, table["Fr_exact_Euler"], widths


def _exact_eta_over_h(e: Array) -> tuple[Array, Array]:
    """(η/h [601] on the tabulated x/h grid, Fr = c/√(gh)) of the exact wave of a/h = ``e``.

    Between two tabulated profiles each one's shape (η/a) is stretched to the half-width of
    a/h = e (the table's half-widths, every 0.05 in a/h, linear in between) and the two are
    blended linearly in a/h, times e: the crest is a and the half-width the table's, and on a
    tabulated a/h the profile is the tabulated one. Differentiable in e, piecewise: the
    half-width and Fr are linear between the table's rows (derivatives one-sided on a row)."""
    ratios, xs, shapes, col_widths, rows, frs, widths = _exact_table()
    k = jnp.clip(jnp.searchsorted(jnp.asarray(ratios), e, side="right") - 1, 0, len(ratios) - 2)
    w = (e - jnp.asarray(ratios)[k]) / (ratios[1] - ratios[0])
    width = jnp.interp(e, jnp.asarray(rows), jnp.asarray(widths))
    x, table, cw = jnp.asarray(xs), jnp.asarray(shapes), jnp.asarray(col_widths)

    def stretched(j):
        return jnp.interp(x * cw[j] / width, x, table[:, j])

    eta = e * ((1.0 - w) * stretched(k) + w * stretched(k + 1))
    return eta, jnp.interp(e, jnp.asarray(rows), jnp.asarray(frs))


def exact_front(a: float, h: float) -> int:
    """Index into the tabulated x/h grid of the exact wave's front: the last point ahead of the
    crest where η < sech²(3.8) a (where Goring's stroke starts), for a/h in :data:`EXACT_RANGE`
    (static: the stroke's grid starts there whatever a and h are traced to later)."""
    e = float(a) / float(h)
    lo, hi = EXACT_RANGE
    if not lo - 1e-9 <= e <= hi + 1e-9:
        raise ValueError(
            f"soliton_width = 'exact' tabulates a/h from {lo} to {hi}; a/h = {e:.4g}: allowed a in "
            f"[{lo * float(h):.4g}, {hi * float(h):.4g}] m for h = {float(h)} m"
        )
    eta, _ = _exact_eta_over_h(jnp.asarray(e))
    xs = _exact_table()[1]
    return int(np.max(np.nonzero((xs < 0.0) & (np.asarray(eta) < _FRONT * e))[0]))


def exact_profile(a: Array, h: Array, g: float = G, front: int | None = None) -> tuple[Array, Array, Array]:
    """(ξ [K] (m, from the front, grid point ``front`` of :func:`exact_front` — by default that
    of these a and h —, to 15 h behind the crest), η(ξ) [K] (m), c (m/s)) of the exact Euler
    solitary wave of amplitude ``a`` in water ``h`` deep, a/h in :data:`EXACT_RANGE`
    (:func:`_exact_eta_over_h` between the tabulated a/h)."""
    if front is None:
        front = exact_front(a, h)
    eta, fr = _exact_eta_over_h(a / h)
    return jnp.asarray(_exact_table()[1][front:]) * h, eta[front:] * h, fr * jnp.sqrt(g * h)


def exact_stroke(t: Array, a: Array, h: Array, g: float = G, front: int | None = None) -> tuple[Array, Array]:
    """The piston stroke (m) and velocity (m/s) of Goring's law for the exact Euler solitary wave
    of amplitude ``a`` in water ``h`` (m) (:func:`exact_profile`, :func:`permanent_form_stroke`):
    the piston starts, as Goring's does, where η = sech²(3.8) a in front of the crest."""
    xi, eta, c = exact_profile(a, h, g, front)
    return permanent_form_stroke(t, xi, eta, c, h)


def exact_constants(a: float, h: float, g: float = G) -> tuple[float, float, float]:
    """(λ (m): from the piston's start to the crest, c (m/s), total stroke (m)) of :func:`exact_stroke`."""
    a, h = jnp.asarray(float(a)), jnp.asarray(float(h))
    xi, eta, c = exact_profile(a, h, g)
    x_end, _ = permanent_form_stroke(jnp.asarray(1e9, xi.dtype), xi, eta, c, h)
    return -float(xi[0]), float(c), float(x_end)


def solitary_stroke(
    t: Array, a: Array, h: Array, g: float = G, width: str = "kdv", front: int | None = None
) -> tuple[Array, Array]:
    """The solitary-wave piston stroke of :data:`SOLITARY_FORMS` ``width``: Goring's for a sech²
    (``"kdv"``, ``"rayleigh"``, :func:`goring_stroke`) or for the exact wave (:func:`exact_stroke`,
    starting at ``front``)."""
    if width == "exact":
        return exact_stroke(t, a, h, g, front)
    return goring_stroke(t, a, h, g, width=width)


def solitary_crest_time(x, a, h, g: float = G, width: str = "kdv") -> float:
    """Time (s) at which the crest of :func:`solitary_stroke`'s wave reaches ``x`` (m from the
    piston at rest): (x + λ)/c, λ from the piston's start to the crest."""
    if width == "exact":
        lam, c, _ = exact_constants(a, h, g)
        return float((x + lam) / c)
    return goring_crest_time(x, a, h, g, width)


def solitary_stroke_length(a, h, g: float = G, width: str = "kdv") -> float:
    """Total stroke (m) of :func:`solitary_stroke`: 2a/(κh) for a sech², (1/h)∫η dξ for the exact wave."""
    if width == "exact":
        return exact_constants(a, h, g)[2]
    _, _, _, amp = goring_constants(a, h, g, width)
    return 2.0 * float(amp)


def series_stroke(t_samples, x_samples):
    """A stroke from a measured signal: ``stroke(t) -> (x_b, u_b)``, linear in between samples.

    ``x_samples`` are displacements (m) from the first sample; the velocity is the slope
    of the central-difference derivative, also interpolated. Raises ValueError on unsorted
    or repeated times.
    """
    ts = np.asarray(t_samples, dtype=float)
    xs = np.asarray(x_samples, dtype=float)
    if ts.ndim != 1 or ts.shape != xs.shape or len(ts) < 2:
        raise ValueError("stroke series: t and x must be 1D arrays of the same length >= 2")
    if not np.all(np.diff(ts) > 0):
        raise ValueError("stroke series: times must be strictly increasing")
    us = np.gradient(xs, ts)
    ts_j, xs_j, us_j = jnp.asarray(ts), jnp.asarray(xs - xs[0]), jnp.asarray(us)

    def stroke(t):
        return jnp.interp(t, ts_j, xs_j), jnp.interp(t, ts_j, us_j)

    return stroke


def damping_factor(x: Array, end: float, length: Array) -> Array:
    """Damping-zone factor A(x): 1 before ``end - length``, sin²((end - x) π / (2 length)) after."""
    inside = x > end - length
    return jnp.where(inside, jnp.sin(jnp.clip(end - x, 0.0, None) * jnp.pi / (2.0 * length)) ** 2, 1.0)


def linear_wavelength(period: float, depth: float, g: float = G) -> float:
    """Wavelength L (m) of linear dispersion, L = g T²/(2π) tanh(2π H / L), by Newton's method."""
    big = g * period**2 / (2 * np.pi)
    wl = big * np.sqrt(np.tanh(2 * np.pi * depth / big))  # a close first guess
    for _ in range(50):
        th = np.tanh(2 * np.pi * depth / wl)
        f = wl - big * th
        df = 1 + big * (1 - th**2) * 2 * np.pi * depth / wl**2
        wl -= f / df
    return float(wl)


def third_order_wavelength(period: float, depth: float, amplitude: float, g: float = G) -> float:
    """Third-order Stokes wavelength: the linear relation with its right-hand side times
    1 + (2π a / L)² (9 + 8 cosh⁴κ - 8 cosh²κ) / (8 sinh⁴κ), κ = 2π H / L (fixed point)."""
    wl = linear_wavelength(period, depth, g)
    for _ in range(100):
        kap = 2 * np.pi * depth / wl
        corr = 1 + (2 * np.pi * amplitude / wl) ** 2 * (9 + 8 * np.cosh(kap) ** 4 - 8 * np.cosh(kap) ** 2) / (
            8 * np.sinh(kap) ** 4
        )
        wl = g * period**2 / (2 * np.pi) * np.tanh(kap) * corr
    return float(wl)


def piston_transfer(wavelength: float, depth: float) -> float:
    """Linear piston wave-maker theory (Biésel & Suquet 1951; Dean & Dalrymple 1991, sec. 6.2):
    the wave height over the stroke, H/S = 2 (cosh 2kh - 1) / (sinh 2kh + 2kh), k = 2π/L. A
    piston moving as a sin(ωt) (stroke S = 2a) makes waves of amplitude a H/S."""
    kh2 = 4 * np.pi * depth / wavelength
    if kh2 > 50.0:  # deep water: divide through by cosh, which would overflow
        e = np.exp(-kh2)
        return float(2 * (1 - 2 * e + e * e) / (1 - e * e + 2 * kh2 * e))
    return float(2 * (np.cosh(kh2) - 1) / (np.sinh(kh2) + kh2))
