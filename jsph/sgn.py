"""The Serre–Green–Naghdi (SGN) equations over a flat bed: the reference for a solitary wave
reflecting at a vertical wall (its run-up and the force on the wall), independent of SPH.

The SGN equations are fully nonlinear and weakly dispersive (the velocity uniform over the
depth, the vertical velocity linear in y): for a depth H(x, t) and a depth-averaged velocity
u(x, t),

    H_t + (H u)_x = 0,
    (H u)_t + (H u² + g H²/2 + H² γ / 3)_x = 0,   γ = H (u_x² - u_xt - u u_xx),

and g H²/2 + H² γ/3 is the depth-integrated pressure over ρ. At a vertical wall u = 0, so
γ = H_tt there and the force on the wall per metre of span is

    F = ρ (g H²/2 + H² H_tt / 3)                                                   (N/m).

The second term is what makes the force's history double-peaked for large waves: at the
run-up's top the water at the wall decelerates (H_tt < 0) and the force dips below the
hydrostatic one of the same level. Rayleigh's solitary wave, η = a sech²(κ(x - ct)),
κ = √(3a/(4h²(h + a))), c = √(g(h + a)), u = c η/(h + η), is an exact solution.

Discretisation: the half line [0, L] with the wall at x = 0 (and a second wall at x = L, far
enough not to matter), nodes every Δ; second-order central differences, u odd and H even
about each wall; the momentum equation solved for u_t from the tridiagonal
(H - ∂_x H³ ∂_x / 3) u_t = -H u u_x - g H H_x - ∂_x[H³ (u_x² - u u_xx)] / 3; classical
fourth-order Runge–Kutta in time. Lengths in m, times in s, g in m/s², forces in N/m.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from jsph import wavemaker as wm
from jsph.wavemaker import G


class Reflection(NamedTuple):
    """An SGN solitary wave's reflection at a wall, recorded every few steps."""

    h: float  # still-water depth (m)
    g: float  # m/s²
    t: np.ndarray  # s
    runup: np.ndarray  # H(wall) - h (m)
    gamma: np.ndarray  # γ = H_tt at the wall (m/s²)
    momentum: np.ndarray  # ∫ H u dx over the domain (m³/s per m of span), signed along +x
    x: np.ndarray  # node positions (m)
    depth_start: np.ndarray  # H at t = 0 (m)
    depth_end: np.ndarray  # H at the end (m)

    @property
    def force(self) -> np.ndarray:
        """F / ρ on the wall, g H²/2 + H² γ/3 (m³/s² per m of span; times ρ: N/m)."""
        H = self.h + self.runup
        return self.g * H**2 / 2.0 + H**2 * self.gamma / 3.0

    def pressure(self, y: float) -> np.ndarray:
        """p / ρ on the wall at height ``y`` (m) above the bed, 0 above the water (m²/s²):
        g (H - y) + γ (H² - y²)/(2H), the vertical acceleration being y γ / H."""
        H = self.h + self.runup
        return np.where(y < H, self.g * (H - y) + self.gamma * (H**2 - y**2) / (2.0 * H), 0.0)


def rayleigh_solitary(x, a: float, h: float, x_crest: float, g: float = G, direction: float = -1.0):
    """Rayleigh's solitary wave, SGN's exact one: depth H and velocity u at ``x`` (m), crest
    at ``x_crest``, travelling towards -x (``direction`` = -1) or +x (+1)."""
    kappa = np.sqrt(3.0 * a / (4.0 * h**2 * (h + a)))
    c = np.sqrt(g * (h + a))
    eta = a / np.cosh(kappa * (x - x_crest)) ** 2
    return h + eta, direction * c * eta / (h + eta)


def _odd_ext(f, wall_u=0.0):
    """A velocity f on nodes 0..N with a mirror node on each side: f odd about the wall at
    node N (at rest), and f - ``wall_u`` odd about the wall at node 0 (moving with ``wall_u``)."""
    return jnp.concatenate([2.0 * wall_u - f[1:2], f, -f[-2:-1]])


def _even_ext(f):
    return jnp.concatenate([f[1:2], f, f[-2:-1]])


def _dx(fe, d):
    """Central first derivative on nodes 0..N of an extended array."""
    return (fe[2:] - fe[:-2]) / (2.0 * d)


def _dxx(fe, d):
    return (fe[2:] - 2.0 * fe[1:-1] + fe[:-2]) / d**2


def _rhs(H, u, d, g, wall_u=0.0, wall_a=0.0, node_v=0.0):
    """(H_t, u_t) on nodes 0..N, at fixed x, or following nodes that move with velocity
    ``node_v`` (m/s; the fixed-x rates plus node_v times the slopes). The wall at node N is at
    rest (u = u_t = 0); the wall at node 0 moves with velocity ``wall_u`` (m/s) and
    acceleration ``wall_a`` (m/s²), a piston: u - wall_u odd about it, H even, and u_t there
    wall_a - wall_u u_x (the water moves with the wall)."""
    He = _even_ext(H)
    ue = _odd_ext(u, wall_u)
    ux, uxx, Hx = _dx(ue, d), _dxx(ue, d), _dx(He, d)
    Ht = -_dx(He * ue, d)
    G3 = H**3 * (ux**2 - u * uxx)  # only its interior differences enter the interior nodes
    R = -H * u * ux - g * H * Hx - _dx(_even_ext(G3), d) / 3.0
    # (H w - (H³ w_x)_x / 3) = R on the interior nodes, w given at the walls
    H3 = H**3
    half = 0.5 * (H3[1:] + H3[:-1])  # H³ at i + 1/2, i = 0..N-1
    s = 1.0 / (3.0 * d**2)
    w0 = wall_a - wall_u * ux[0]
    diag = H[1:-1] + s * (half[1:] + half[:-1])
    lower = jnp.concatenate([jnp.zeros(1), -s * half[1:-1]])
    upper = jnp.concatenate([-s * half[1:-1], jnp.zeros(1)])
    R_in = R[1:-1].at[0].add(s * half[0] * w0)
    w = jax.lax.linalg.tridiagonal_solve(lower, diag, upper, R_in[:, None])[:, 0]
    ut = jnp.concatenate([jnp.reshape(w0, (1,)), w, jnp.zeros(1)])
    return Ht + node_v * Hx, ut + node_v * ux


def _wall_gamma(H, u, d, g):
    """γ = H (u_x² - u_xt) at the wall x = 0, where u = 0: H_tt there (m/s²)."""
    _, w = _rhs(H, u, d, g)
    ux0, wx0 = u[1] / d, w[1] / d  # u and u_t odd about the wall: (f_1 - f_-1)/(2Δ) = f_1/Δ
    return H[0] * (ux0**2 - wx0)


def reflect(
    a: float,
    h: float,
    *,
    spacing: float | None = None,
    length: float | None = None,
    start: float | None = None,
    duration: float | None = None,
    cfl: float = 0.5,
    every: int = 4,
    g: float = G,
) -> Reflection:
    """A Rayleigh solitary wave of amplitude ``a`` over depth ``h`` (m) starting with its crest
    ``start`` (m, default 15 h / √(a/h) from the wall: its elevation there below 10⁻⁵ a),
    reflecting at the wall x = 0 and run for ``duration`` (s, default until the reflected
    crest is back at ``start``). ``spacing`` Δ (m, default h/20), ``length`` of the domain
    (m, default 2 × start), time step cfl Δ / √(g(h + a)). Computed in float64."""
    if not 0.0 < a / h <= 0.7 * (1.0 + 1e-12):  # 0.07 / 0.1 is 0.7000000000000001 in floating point
        raise ValueError(f"a/h = {a / h:g}: allowed 0 < a/h ≤ 0.7 (the SGN wave is smooth and does not break there)")
    spacing = h / 20.0 if spacing is None else spacing
    start = 15.0 * h / np.sqrt(a / h) if start is None else start
    length = 2.0 * start if length is None else length
    c = np.sqrt(g * (h + a))
    duration = 2.0 * start / c if duration is None else duration
    n = int(round(length / spacing))
    d = length / n
    x = np.arange(n + 1) * d
    H0, u0 = rayleigh_solitary(x, a, h, start, g)
    u0[0] = u0[-1] = 0.0
    dt = cfl * d / c
    steps = int(np.ceil(duration / dt))
    records = steps // every + 1

    with jax.enable_x64(True):
        H = jnp.asarray(H0, jnp.float64)
        u = jnp.asarray(u0, jnp.float64)

        def rk4(state, _):
            H, u = state
            k1 = _rhs(H, u, d, g)
            k2 = _rhs(H + 0.5 * dt * k1[0], u + 0.5 * dt * k1[1], d, g)
            k3 = _rhs(H + 0.5 * dt * k2[0], u + 0.5 * dt * k2[1], d, g)
            k4 = _rhs(H + dt * k3[0], u + dt * k3[1], d, g)
            H = H + dt / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            u = u + dt / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            return (H, u), None

        def record(H, u):
            q = H * u
            mom = d * (jnp.sum(q) - 0.5 * (q[0] + q[-1]))
            return H[0] - h, _wall_gamma(H, u, d, g), mom

        def chunk(state, _):
            state, _ = jax.lax.scan(rk4, state, None, length=every)
            return state, record(*state)

        first = record(H, u)
        (H, u), recs = jax.jit(lambda s: jax.lax.scan(chunk, s, None, length=records - 1))((H, u))
        runup, gamma, mom = (np.concatenate([[np.asarray(f)], np.asarray(r)]) for f, r in zip(first, recs))
    t = np.arange(records) * every * dt
    return Reflection(h, g, t, runup, gamma, mom, x, H0, np.asarray(H))


class PaddleRun(NamedTuple):
    """Waves made by a piston paddle in a flat flume, as SGN makes them, at fixed gauges."""

    h: float  # still-water depth (m)
    t: np.ndarray  # s, the stroke's clock
    positions: np.ndarray  # gauges (m from the paddle at rest)
    eta: np.ndarray  # [len(t), len(positions)] elevation at each gauge (m)
    paddle: np.ndarray  # the paddle's displacement (m), at t
    volume_error: np.ndarray  # (∫ H dx over the water) / (h L) - 1, at t: mass conservation


def paddle(
    t_samples,
    x_samples,
    h: float,
    positions,
    *,
    length: float,
    duration: float,
    spacing: float | None = None,
    cfl: float = 0.5,
    every: int = 4,
    g: float = G,
) -> PaddleRun:
    """The SGN equations in a flat flume of depth ``h`` (m) and ``length`` L (m, to a wall at
    rest), driven at x = 0 by a piston whose displacement is the series ``x_samples`` (m) at
    ``t_samples`` (s), as the SPH scenes' paddle is (:func:`jsph.wavemaker.series_stroke`:
    linear in between samples, the velocity the interpolated central difference), for
    ``duration`` (s) from the first sample; the elevation recorded at ``positions`` (m from
    the paddle at rest) every ``every`` steps.

    The nodes 0..N span the water between the paddle X(t) and the wall, x_j = X + (j/N)(L - X),
    and move with it (velocity (1 - j/N) dX/dt): the fixed-x rates of :func:`_rhs`, with the
    paddle as a moving wall, plus that velocity times the slopes. X is integrated from the
    stroke's velocity, so the nodes move as the water at the paddle does. ``spacing`` Δ (m,
    default h/20) at rest; time step cfl Δ / √(2 g h), the celerity of a wave as high as the
    depth. Computed in float64. A reference for the wave a recorded paddle motion makes on the
    flat part of a flume, independent of SPH (weakly dispersive: kh small)."""
    positions = np.atleast_1d(np.asarray(positions, float))
    if not np.all((positions > 0.0) & (positions < length)):
        raise ValueError(f"positions: allowed 0 < x < length = {length:g} m, got {positions.tolist()}")
    if duration <= 0.0:
        raise ValueError(f"duration = {duration:g} s: allowed > 0")
    spacing = h / 20.0 if spacing is None else spacing
    n = int(round(length / spacing))
    xi = np.arange(n + 1) / n
    dt = cfl * (length / n) / np.sqrt(2.0 * g * h)
    steps = int(np.ceil(duration / dt))
    records = steps // every + 1
    t_first = float(np.asarray(t_samples, float)[0])

    with jax.enable_x64(True):
        stroke = wm.series_stroke(t_samples, x_samples)
        xi_j = jnp.asarray(xi)

        def wall(t):
            """The paddle's velocity and acceleration (m/s, m/s²) at time t."""
            u_b, a_b = jax.jvp(lambda s: stroke(s)[1], (t,), (jnp.ones_like(t),))
            return u_b, a_b

        def rates(state, t):
            H, u, X = state
            d = (length - X) / n
            U, A = wall(t)
            u = u.at[0].set(U)  # the water at the paddle moves with it (its u[0] is not used)
            Ht, ut = _rhs(H, u, d, g, U, A, node_v=U * (1.0 - xi_j))
            return Ht, ut, U

        def rk4(carry, _):
            state, t = carry

            def add(s, k, f):
                return tuple(a + f * b for a, b in zip(s, k))

            k1 = rates(state, t)
            k2 = rates(add(state, k1, 0.5 * dt), t + 0.5 * dt)
            k3 = rates(add(state, k2, 0.5 * dt), t + 0.5 * dt)
            k4 = rates(add(state, k3, dt), t + dt)
            state = tuple(s + dt / 6.0 * (a + 2 * b + 2 * c + e) for s, a, b, c, e in zip(state, k1, k2, k3, k4))
            return (state, t + dt), None

        def record(state):
            H, _, X = state
            x = X + xi_j * (length - X)
            d = (length - X) / n
            volume = d * (jnp.sum(H) - 0.5 * (H[0] + H[-1]))
            return jnp.interp(jnp.asarray(positions), x, H) - h, X, volume / (h * length) - 1.0

        def chunk(carry, _):
            carry, _ = jax.lax.scan(rk4, carry, None, length=every)
            return carry, record(carry[0])

        t0 = jnp.asarray(t_first, jnp.float64)
        state = (jnp.full(n + 1, h, jnp.float64), jnp.zeros(n + 1, jnp.float64), jnp.asarray(0.0, jnp.float64))
        first = record(state)
        _, recs = jax.jit(lambda c: jax.lax.scan(chunk, c, None, length=records - 1))((state, t0))
        eta, X, vol = (np.concatenate([np.asarray(f)[None], np.asarray(r)]) for f, r in zip(first, recs))
    t = t_first + np.arange(records) * every * dt
    return PaddleRun(h, t, positions, eta, X, vol)


def peaks(t: np.ndarray, x: np.ndarray, dip: float = 0.05, above: float = 0.2) -> list[tuple[float, float]]:
    """The maxima of a record ``x(t)`` separated by dips: a maximum counts once the record has
    fallen ``dip`` × max(x) below it, and the next one once the record has risen as much
    above the low between them (hysteresis, so noise smaller than the dip makes no peak);
    maxima below ``above`` × max(x) are left out. [(t, x)] in time order: one for a small
    solitary wave's force on a wall, two (before and after the run-up's top) for a large
    one's foot pressure."""
    x = np.asarray(x, float)
    top = float(np.max(x))
    found, hi, lo, rising = [], -np.inf, np.inf, True
    for ti, xi in zip(t, x):
        if rising:
            if xi > hi:
                hi, t_hi = xi, float(ti)
            elif xi < hi - dip * top:
                if hi >= above * top:
                    found.append((t_hi, float(hi)))
                rising, lo = False, xi
        else:
            lo = min(lo, xi)
            if xi > lo + dip * top:
                rising, hi, t_hi = True, xi, float(ti)
    if rising and hi >= above * top and hi > x[-1] + dip * top:
        found.append((t_hi, float(hi)))
    return found
