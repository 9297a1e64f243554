"""Differentiable calibration: fit a solitary wave's (a, h) to a measured gauge trace.

The forward model is the whole simulation, (a, h, t0, offset) → Goring stroke → SPH flume
→ η at one gauge, as a pure JAX function of traced values — or, for a paddle driven by its
recorded motion (a ``series`` wave maker), (gain, h, t0, offset) → the recorded stroke
times the gain → SPH flume → η:

- the flume is built once, at the initial guess (a₀, h₀); its sound speed, time step, step
  count, particle count and neighbour-list capacity are fixed for the whole fit, so every
  candidate runs the same compiled program;
- h enters the initial layout by stretching each particle's column between the bed under
  it, b(x), and the surface (y → b + (y − b)(h − b)/(h₀ − b), the masses with it, the
  densities hydrostatic below h: over a flat bed y h/h₀), and the piston law and the
  hydrostatic reference of the density diffusion; the walls stay where they are, so a
  beach, a composite bed or a step is calibrated in the flume it is;
- a enters the piston law (Goring's stroke is differentiable in a and h); with a recorded
  paddle, ``gain`` multiplies its displacement and velocity (the stroke the water felt:
  leakage past the paddle, a calibration error of its transducer);
- ``alpha``, the artificial viscosity's coefficient, may be fitted too (with ``viscosity``
  on): it is a traced constant of the run, as h is;
- t0 shifts the simulated trace in time and ``offset`` adds a constant to it. With a recorded
  paddle the run's t = 0 is the paddle file's ``stroke_t0``, so a trace on the laboratory's
  clock starts at t0 = ``stroke_t0``; a fitted t0 is the gauge's clock against the paddle's.

Derivatives: forward mode (``jax.jacfwd``: a few tangents, no stored tape) by default;
reverse mode (``jax.jacrev``) through chunks of steps each wrapped in ``jax.checkpoint``,
so only the chunk boundaries are stored.

The fit minimises ½ Σ (η_sim(t_k) − η_meas(t_k))² over a time window, by Gauss–Newton /
Levenberg–Marquardt on the Jacobian (default), or with optax's Adam or L-BFGS. Bounds are
kept by a transform: h = exp(z_h), a = 0.78 h σ(z_a) (0 < a/h < 0.78), gain = exp(z_gain),
alpha = exp(z_alpha).
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Optional

import jax
import jax.numpy as jnp
import numpy as np

from jsph import eos as tait
from jsph import scenes
from jsph import wavemaker as wm
from jsph.config import ConfigError, freeze, read_csv_columns
from jsph.driver import make_chunk, neighbour_list
from jsph.solver import State

# what each wave maker's run depends on (the rest act after the run on its record)
IN_RUN = {"goring": ("a", "h"), "series": ("gain", "h")}
# constants of the model a fit may free, with the scene key each needs on
IN_PHYSICS = {"alpha": "viscosity"}
A_OVER_H_MAX = scenes.SOLITARY_LIMIT


# --------------------------------------------------------------------------------------
# Traces


@dataclass
class Trace:
    """A measured free-surface record: times ``t`` (s), elevations ``eta`` (m)."""

    t: np.ndarray
    eta: np.ndarray
    source: str = ""

    def __post_init__(self):
        self.t = np.asarray(self.t, dtype=float)
        self.eta = np.asarray(self.eta, dtype=float)
        where = f"trace {self.source}" if self.source else "trace"
        if self.t.ndim != 1 or self.t.shape != self.eta.shape or len(self.t) < 3:
            raise ConfigError(f"{where}: t and eta must be 1D, of the same length, at least 3 samples")
        if not (np.all(np.isfinite(self.t)) and np.all(np.isfinite(self.eta))):
            raise ConfigError(f"{where}: NaN or infinite values")
        if not np.all(np.diff(self.t) > 0):
            raise ConfigError(f"{where}: times must be strictly increasing (unsorted or repeated times)")

    def window(self, t0: Optional[float], t1: Optional[float]) -> Trace:
        """The samples with t0 ≤ t ≤ t1 (s)."""
        lo = -np.inf if t0 is None else t0
        hi = np.inf if t1 is None else t1
        keep = (self.t >= lo) & (self.t <= hi)
        if keep.sum() < 3:
            raise ConfigError(f"--window {t0} {t1}: holds {int(keep.sum())} samples of the trace; needs at least 3")
        return Trace(self.t[keep], self.eta[keep], self.source)


def read_trace(path: str, gauge: Optional[str] = None) -> Trace:
    """A trace from a CSV file (header, columns ``t`` in s and ``eta`` in m) or from a jsph
    HDF5 file and a gauge name (``gauge``, e.g. "G1")."""
    if path.endswith((".h5", ".hdf5")):
        from jsph.io import read_series

        try:
            gauges = read_series(path, "gauges")
        except (OSError, KeyError) as e:
            raise ConfigError(f"--trace {path}: {e}") from None
        if gauge is None or gauge not in gauges:
            raise ConfigError(f"--trace {path}: name a gauge with --trace-gauge; it has {sorted(gauges)}")
        return Trace(gauges[gauge]["t"], gauges[gauge]["eta"], f"{path}:{gauge}")
    column = gauge or "eta"
    t, eta = read_csv_columns(path, ("t", column), f"--trace {path}")
    return Trace(t, eta, f"{path}:{gauge}" if gauge else path)


def noise_level(trace: Trace) -> float:
    """The trace's noise (m), from its second differences: for white noise σ on a signal
    smooth over a few samples, η_{k+1} - 2η_k + η_{k-1} has the standard deviation √6 σ;
    its median absolute deviation (× 1.4826) is used, so a crest's curvature does not count."""
    d2 = np.diff(np.asarray(trace.eta, dtype=float), 2)
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / math.sqrt(6.0))


# --------------------------------------------------------------------------------------
# Analytic first guess


def sech2_fit(trace: Trace) -> tuple[float, float, float]:
    """(a (m), t_c (s), τ (s)) of η ≈ a sech²((t - t_c)/τ) fitted to the trace's main crest."""
    t, eta = trace.t, trace.eta
    k = int(np.argmax(eta))
    a, tc = float(eta[k]), float(t[k])
    above = eta > 0.42 * a  # sech²(1) = 0.42: the crest's half-width τ is where η falls to it
    lo, hi = k, k
    while lo > 0 and above[lo - 1]:
        lo -= 1
    while hi < len(t) - 1 and above[hi + 1]:
        hi += 1
    tau = max(0.5 * (t[hi] - t[lo]), 1e-6)
    p = np.array([a, tc, tau])
    sel = (t > tc - 4 * tau) & (t < tc + 4 * tau)
    for _ in range(20):  # Gauss–Newton on the three shape parameters
        s = 1.0 / np.cosh((t[sel] - p[1]) / p[2]) ** 2
        th = np.tanh((t[sel] - p[1]) / p[2])
        r = p[0] * s - eta[sel]
        jac = np.stack([s, 2 * p[0] * s * th / p[2], 2 * p[0] * s * th * (t[sel] - p[1]) / p[2] ** 2], axis=1)
        step = np.linalg.lstsq(jac, -r, rcond=None)[0]
        p = p + step
        p[2] = max(p[2], 1e-6)
        if np.all(np.abs(step) < 1e-10 * (1 + np.abs(p))):
            break
    return float(p[0]), float(p[1]), float(p[2])


def analytic_guess(trace: Trace, gauge_x: float, g: float = wm.G, width: str = "kdv") -> dict:
    """(a, h, t0) of the solitary wave whose sech² crest matches the trace, before any SPH run.

    At a fixed gauge η(t) = a sech²(κ c (t - t_c)) with κ = √(3a/(4h³)) (``width="kdv"``;
    √(3a/(4h²(h + a))) for ``"rayleigh"``, :func:`jsph.wavemaker.goring_kappa`) and
    c = √(g(h + a)), so the crest's duration τ = 1/(κc) gives h for the fitted a (bisection:
    κc falls monotonically with h). The crest of Goring's wave reaches x at (x + λ)/c,
    λ = 3.8/κ; t0 is the measured arrival minus that. For ``width="exact"`` (no sech²) the
    guess is Rayleigh's, the sech² closest to the exact wave, and t0 the exact wave's arrival.
    """
    sech2 = "rayleigh" if width == "exact" else width
    a, tc, tau = sech2_fit(trace)
    if a <= 0:
        raise ConfigError("trace: its highest crest is not above the still-water level")

    def rate(h):
        return float(wm.goring_kappa(a, h, sech2)) * math.sqrt(g * (h + a))

    lo, hi = a / A_OVER_H_MAX, 1e3 * a
    target = 1.0 / tau
    if rate(lo) < target:
        h = lo
    else:
        for _ in range(200):
            mid = math.sqrt(lo * hi)
            lo, hi = (mid, hi) if rate(mid) > target else (lo, mid)
        h = math.sqrt(lo * hi)
    if width == "exact":
        lo, hi = wm.EXACT_RANGE
        h = min(max(h, a / hi), a / lo)  # the exact wave's table holds a/h in EXACT_RANGE
    return {"a": a, "h": h, "t0": tc - wm.solitary_crest_time(gauge_x, a, h, g, width)}


# --------------------------------------------------------------------------------------
# The forward model


@dataclass
class ForwardModel:
    """A flume compiled once, at the initial guess, for every candidate (a, h) — or (gain,
    h) with a recorded paddle.

    Attributes:
      setup: the scene's :class:`jsph.scenes.Setup` at (a₀, h₀) with the one gauge.
      a0, h0: the guess it was built at (m; a0 NaN with a recorded paddle).
      bed: [N] the bed's height under each particle at rest (m).
      n_steps: steps per evaluation (fixed).
      chunk_steps: steps per checkpointed chunk (reverse mode).
      nbrs: the neighbour list allocated at h₀ (its capacity is fixed).
      gauge_x: the gauges' positions (m from the piston at rest), in the order of the
        columns of :func:`simulate_gauges`.
    """

    setup: scenes.Setup
    a0: float
    h0: float
    n_steps: int
    chunk_steps: int
    nbrs: Any
    bed: Any = None
    gauge_x: tuple = ()
    maker: str = "goring"
    _chunk: Callable = field(repr=False, default=None)
    _chunk_remat: Callable = field(repr=False, default=None)

    @property
    def t(self) -> np.ndarray:
        """Times of the simulated samples (s): after each step."""
        return (np.arange(self.n_steps) + 1) * self.setup.dt


def forward_model(
    scene: str,
    gauge_x: float | Sequence[float],
    t_end: float,
    init: dict,
    overrides: Optional[dict] = None,
    *,
    chunk_steps: int = 100,
    capacity_multiplier: float = 1.6,
) -> ForwardModel:
    """Builds the :class:`ForwardModel` of ``scene`` (any bed, its water still below one level
    ``h``, a Goring piston or a recorded paddle) with a gauge at ``gauge_x`` (m; or one at
    each of a list), run to ``t_end`` (s), at ``init`` = {a, h} (m) — {gain, h} with a
    recorded paddle."""
    xs = tuple(float(x) for x in np.atleast_1d(np.asarray(gauge_x, dtype=float)))
    sc = scenes.load(scene)
    kind = wave_maker_of(sc)
    if (overrides or {}).get("window_start") is not None:
        raise ConfigError(
            "calibrate: window_start: a nested window is driven by its coarse run, not by a wave to fit; "
            "calibrate the whole flume"
        )
    if len(sc.fluid) != 1 or sc.fluid[0].get("below") != "h":
        raise ConfigError(f'calibrate: scene {sc.name!r} needs one [[fluid]] region, still water below = "h"')
    defaults = {k: v for k, v in sc.defaults.items() if k not in ("probes", "probe_average")}
    no_walls = {"probes": None, "runup": None, "load": None}
    only_gauge = dataclasses.replace(sc, gauges={"x": "gauges"}, defaults=defaults, **no_walls)
    wave = {"a": init["a"]} if kind == "goring" else {"stroke_gain": init.get("gain", 1.0)}
    cfg = {
        **(overrides or {}),
        **wave,
        "h": init["h"],
        "gauges": list(xs),
        "t_end": t_end,
        "snapshot_every": t_end,
        "capacity_multiplier": capacity_multiplier,
    }
    try:
        setup = scenes.build(only_gauge, cfg)
    except ConfigError as e:
        if "gauge at x" in str(e):
            raise ConfigError(f"--gauge-x {gauge_x}: {str(e).split(': ', 1)[1]}") from None
        raise
    m = setup.model
    bed = [scenes.bed_at(m.walls.walls, x, y) for x, y in np.asarray(setup.state.x, dtype=float)]  # under each
    nbrs = neighbour_list(m, 0.0, setup.state.x, setup.params)
    n_steps = int(round(t_end / setup.dt))
    chunk_steps = max(1, min(chunk_steps, n_steps))
    bed = jnp.asarray(bed, setup.state.x.dtype)
    a0 = float(init["a"]) if kind == "goring" else float("nan")
    fm = ForwardModel(setup, a0, float(init["h"]), n_steps, chunk_steps, nbrs, bed, xs, kind)
    fm._chunk = make_chunk(m, chunk_steps)
    fm._chunk_remat = make_chunk(m, chunk_steps, remat_steps=True)  # compiled only if reverse mode uses it
    return fm


def wave_maker_of(sc) -> str:
    """The calibratable wave maker of scene ``sc``: "goring" or "series" (a recorded paddle);
    any other is refused with a one-line error."""
    kind = sc.wave_maker["kind"] if sc.wave_maker else None
    if kind not in IN_RUN:
        raise ConfigError(
            f"calibrate: scene {sc.name!r} needs a Goring piston (fit a, h) or a recorded paddle (kind "
            f'"series": fit gain, h); it has {kind}'
        )
    return kind


def initial_state(fm: ForwardModel, h: Any) -> tuple[State, Any]:
    """The still flume at level ``h`` (m): each particle's column at h₀ stretched between the
    bed under it and the surface; (state, masses)."""
    s = fm.setup
    x0 = s.state.x
    scale = (h - fm.bed) / (fm.h0 - fm.bed)
    x = jnp.stack([x0[:, 0], fm.bed + (x0[:, 1] - fm.bed) * scale], axis=1)
    phys = s.params.physics
    eos = tait.Tait(phys.rho0, phys.c0, phys.gamma)
    rho = tait.hydrostatic_density(eos, phys.g, h - x[:, 1])
    mass = s.params.mass / s.state.rho * rho * scale  # cell area scales with h
    return State(x, jnp.zeros_like(s.state.u), rho), mass


def simulate(fm: ForwardModel, a: Any, h: Any, *, checkpoint: bool = False) -> tuple[Any, Any]:
    """η (m) at the (first) gauge after each step, [n_steps], and the failure flag
    (:func:`simulate_gauges`' first column)."""
    eta, bad = simulate_gauges(fm, a, h, checkpoint=checkpoint)
    return eta[:, 0], bad


def simulate_gauges(
    fm: ForwardModel, a: Any, h: Any, *, checkpoint: bool = False, gain: Any = 1.0, alpha: Any = None
) -> tuple[Any, Any]:
    """η (m) at each gauge after each step, [n_steps, gauges], and the neighbour-overflow/failure flag.

    Pure in (a, h) — in (gain, h) with a recorded paddle, ``a`` then unused: differentiable
    in both, forward or reverse mode; and in the artificial viscosity's ``alpha`` (default:
    the scene's) where the run has the viscosity. ``checkpoint=True``
    wraps each chunk of steps in ``jax.checkpoint`` and each step inside it too, so reverse
    mode stores the chunks' end states, one chunk's step states, and one step's
    intermediates at a time (each step is recomputed twice).
    """
    s = fm.setup
    dtype = s.state.x.dtype
    h = jnp.asarray(h, dtype)
    state, mass = initial_state(fm, h)
    if fm.maker == "goring":
        stroke = {"a": jnp.asarray(a, dtype), "h": h}
    else:
        stroke = {"gain": jnp.asarray(gain, dtype)}
    physics = s.params.physics._replace(level=h)
    if alpha is not None:
        physics = physics._replace(alpha=jnp.asarray(alpha, dtype))
    params = s.params._replace(mass=mass, walls=stroke, physics=physics)
    n_chunks = -(-fm.n_steps // fm.chunk_steps)
    k = jnp.arange(n_chunks)
    n_active = jnp.minimum(fm.chunk_steps, fm.n_steps - k * fm.chunk_steps)

    def one_chunk(carry, xs):
        state, nbrs, bad = carry
        k, n = xs
        chunk = fm._chunk_remat if checkpoint else fm._chunk
        out = chunk(state, nbrs, k * fm.chunk_steps * jnp.asarray(s.dt, dtype), n, params)
        bad = bad | out.nbrs.did_buffer_overflow | (out.failure.code != 0)
        return (out.state, out.nbrs, bad), out.obs["eta"]

    body = jax.checkpoint(one_chunk) if checkpoint else one_chunk
    (_, _, bad), etas = jax.lax.scan(body, (state, fm.nbrs, jnp.asarray(False)), (k, n_active))
    # the gauges measure from the h₀ level the model was built at; η is from h
    return etas.reshape(-1, etas.shape[-1])[: fm.n_steps] + (fm.h0 - h), bad


def simulate_theta(fm: ForwardModel, theta: dict, *, checkpoint: bool = False) -> tuple[Any, Any]:
    """:func:`simulate_gauges` at the parameters ``theta`` (a, h; gain, h with a recorded
    paddle; alpha where given)."""
    return simulate_gauges(
        fm, theta.get("a"), theta["h"], checkpoint=checkpoint, gain=theta.get("gain", 1.0), alpha=theta.get("alpha")
    )


def at_times(fm: ForwardModel, eta: Any, t_meas: Any, t0: Any = 0.0, offset: Any = 0.0) -> Any:
    """η_sim(t_meas - t0) + offset (m): a simulated record ``eta`` (after each step, still at
    t = 0) interpolated linearly to the measured times (s)."""
    t_sim = jnp.concatenate([jnp.zeros(1, eta.dtype), jnp.asarray(fm.t, eta.dtype)])
    eta = jnp.concatenate([jnp.zeros(1, eta.dtype), eta])
    return jnp.interp(jnp.asarray(t_meas, eta.dtype) - t0, t_sim, eta) + offset


def predict(fm: ForwardModel, theta: dict, t_meas: Any, *, checkpoint: bool = False) -> tuple[Any, Any]:
    """η_sim(t_meas - t0) + offset (m) for parameters ``theta`` (a, h and optionally t0, offset)."""
    eta, bad = simulate_theta(fm, theta, checkpoint=checkpoint)
    return at_times(fm, eta[:, 0], t_meas, theta.get("t0", 0.0), theta.get("offset", 0.0)), bad


def simulate_batch(fm: ForwardModel, a: Any, h: Any, *, devices: Optional[Sequence] = None) -> tuple[Any, Any]:
    """η (m) at the gauge for a batch of candidates: ``a``, ``h`` of shape [B] give [B, n_steps]
    and the [B] failure flags; :func:`simulate` vmapped over the batch (:func:`batch_fn`)."""
    dtype = fm.setup.state.x.dtype
    a = jnp.atleast_1d(jnp.asarray(a, dtype))
    h = jnp.atleast_1d(jnp.asarray(h, dtype))
    if a.shape != h.shape or a.ndim != 1:
        raise ConfigError(f"simulate_batch: a and h must be 1D of the same length, got {a.shape} and {h.shape}")
    return batch_fn(fm, simulate, devices=devices)(a, h)


def batch_fn(fm: ForwardModel, member: Callable, *, devices: Optional[Sequence] = None) -> Callable:
    """``f(*args)``: ``member(fm, *one candidate's args)`` vmapped over the args' leading axis
    (the candidates), compiled once for each shape of batch.

    With more than one device (``devices``, default all of ``jax.devices()``), the batch is
    sharded over them along its axis (padded by repeating the last candidate to a multiple
    of the device count, the padding dropped from the outputs); the compiled flume (lattice,
    list, parameters) is replicated, and each candidate's pair passes keep their rows on its
    own device (``row_devices`` = 1).
    """
    devices = list(jax.devices() if devices is None else devices)
    if len(devices) > 1:
        fm = _rows_on_one_device(fm)
    batched = jax.vmap(lambda *xs: member(fm, *xs))
    if len(devices) == 1:
        return jax.jit(batched)
    from jax.sharding import Mesh, NamedSharding, PartitionSpec

    along = NamedSharding(Mesh(np.asarray(devices), ("batch",)), PartitionSpec("batch"))
    compiled = jax.jit(batched, in_shardings=along, out_shardings=along)
    d = len(devices)

    def call(*args):
        n = args[0].shape[0]
        pad = -n % d
        # placed along the batch whatever their sharding (a fit's candidates come from its
        # replicated Jacobian)
        padded = [jax.device_put(jnp.concatenate([x, jnp.repeat(x[-1:], pad, axis=0)]), along) for x in args]
        return jax.tree.map(lambda y: y[:n], compiled(*padded))

    return call


def _rows_on_one_device(fm: ForwardModel) -> ForwardModel:
    """``fm`` with its pair passes' rows on one device (``row_devices`` = 1), its chunks rebuilt."""
    m = fm.setup.model
    if m.neighbours.row_devices == 1:
        return fm
    m = replace(m, neighbours=m.neighbours._replace(row_devices=1))
    setup = replace(fm.setup, model=m, config=fm.setup.config.replace(row_devices=1))
    chunk, remat = make_chunk(m, fm.chunk_steps), make_chunk(m, fm.chunk_steps, remat_steps=True)
    return replace(fm, setup=setup, _chunk=chunk, _chunk_remat=remat)


def grid_search(fm: ForwardModel, trace: Trace, a_values: Sequence, h_values: Sequence, **theta) -> dict:
    """Least-squares loss ½ Σ (η_sim − η_meas)² (m²) of every (a, h) of a grid, in one batch.

    ``theta`` may hold ``t0`` (s) and ``offset`` (m). Returns {"a": [A], "h": [H],
    "loss": [A, H], "best": {a, h}}; a candidate whose run failed has loss inf.
    """
    aa, hh = np.meshgrid(np.asarray(a_values, float), np.asarray(h_values, float), indexing="ij")
    eta, bad = simulate_batch(fm, aa.ravel(), hh.ravel())
    pred = jax.vmap(lambda e: at_times(fm, e, trace.t, theta.get("t0", 0.0), theta.get("offset", 0.0)))(eta)
    loss = 0.5 * np.sum((np.asarray(pred) - trace.eta[None, :]) ** 2, axis=1)
    loss = np.where(np.asarray(bad), np.inf, loss).reshape(aa.shape)
    i, j = np.unravel_index(np.argmin(loss), loss.shape)
    return {"a": aa[:, 0], "h": hh[0], "loss": loss, "best": {"a": float(aa[i, j]), "h": float(hh[i, j])}}


# --------------------------------------------------------------------------------------
# Bounds by transform


def to_free(theta: dict) -> dict:
    """Unbounded coordinates z of θ: z_h = log h, z_a = logit(a / (0.78 h)), z_gain = log gain,
    z_alpha = log alpha (those of θ's keys present)."""
    z = dict(theta)
    if "a" in theta:
        r = theta["a"] / (A_OVER_H_MAX * theta["h"])
        z["a"] = jnp.log(r) - jnp.log1p(-r)
    for name in ("gain", "alpha"):
        if name in theta:
            z[name] = jnp.log(theta[name])
    z["h"] = jnp.log(theta["h"])
    return z


def from_free(z: dict) -> dict:
    """θ of the unbounded coordinates z (see :func:`to_free`): h > 0, 0 < a/h < 0.78, gain > 0,
    alpha > 0."""
    theta = dict(z)
    theta["h"] = jnp.exp(z["h"])
    if "a" in z:
        theta["a"] = A_OVER_H_MAX * theta["h"] * jax.nn.sigmoid(z["a"])
    for name in ("gain", "alpha"):
        if name in z:
            theta[name] = jnp.exp(z[name])
    return theta


# --------------------------------------------------------------------------------------
# The fit


@dataclass
class FitResult:
    """Outcome of :func:`fit`.

    Attributes:
      params: fitted values (m for a, h and offset; s for t0).
      stderr: their standard errors from the Gauss–Newton Hessian and the residual noise,
        the residuals taken as independent.
      stderr_correlated: the same for residuals that are correlated (a model error spans
        many samples): multiplied by √(n / n_eff), n_eff their effective sample size. Neither
        covers the model's own error (its δx, its round-off twins): fit twice to see that.
      samples, effective_samples: the residuals' count and effective sample size
        (:func:`effective_samples`, summed over the gauges).
      gauges: with several traces, one entry per gauge: its ``x`` (m), ``samples``, ``noise``
        (m), ``weight`` and ``rms_residual`` (m); empty for one. ``t``, ``eta_measured`` and
        ``eta_fitted`` then hold the gauges' windows one after the other, in this order.
      rms_residual: root-mean-square misfit in the window (m).
      iterations: iterations taken.
      loss_history: ½ Σ r² after each iteration, the first entry at the start (m²).
      wall_time_s: wall-clock time of the fit (s).
      t, eta_measured, eta_fitted: the window's samples and the fitted trace (m).
      init: the starting values.
      builds: one entry per compiled flume of the fit (see :func:`fit`'s ``rebuilds``).
      bounds: the bounds the fit kept its parameters in, {name: [lo, hi]}.
      at_bounds: the fitted parameters that ended on a bound: the data would take them
        further, and their standard errors are not error bars.
      line_searches: each batched line search's losses (m², without tangents), the first
        that of the point its candidates step from (see :func:`fit_once`'s ``line_search``).
      correlation: {p: {q: ρ}} the fitted parameters' correlations.
      variance_inflation: {p: VIF} (:func:`variance_inflation`): how far the others being
        free widens p's error bar, squared (1: not at all).
      unconstrained: the parameters the trace does not constrain by themselves (VIF ≥
        :data:`UNCONSTRAINED_VIF`, or infinite): only a combination of them with the others
        is fitted, and their standard errors are not error bars.
    """

    params: dict
    stderr: dict
    rms_residual: float
    iterations: int
    loss_history: list
    wall_time_s: float
    t: np.ndarray
    eta_measured: np.ndarray
    eta_fitted: np.ndarray
    init: dict
    builds: list = field(default_factory=list)
    stderr_correlated: dict = field(default_factory=dict)
    samples: int = 0
    effective_samples: float = float("nan")
    gauges: list = field(default_factory=list)
    bounds: dict = field(default_factory=dict)
    at_bounds: list = field(default_factory=list)
    line_searches: list = field(default_factory=list)
    correlation: dict = field(default_factory=dict)
    variance_inflation: dict = field(default_factory=dict)
    unconstrained: list = field(default_factory=list)

    def to_json(self) -> dict:
        return {
            "builds": self.builds,
            "bounds": self.bounds,
            "at_bounds": self.at_bounds,
            "line_searches": self.line_searches,
            "correlation": self.correlation,
            "variance_inflation": {k: (v if math.isfinite(v) else None) for k, v in self.variance_inflation.items()},
            "unconstrained": self.unconstrained,
            "params": self.params,
            "stderr": self.stderr,
            "stderr_correlated": self.stderr_correlated,
            "samples": self.samples,
            "effective_samples": self.effective_samples,
            "gauges": self.gauges,
            "rms_residual": self.rms_residual,
            "iterations": self.iterations,
            "wall_time_s": self.wall_time_s,
            "loss_history": self.loss_history,
            "init": self.init,
        }

    def write_hdf5(self, path: str, **attrs) -> None:
        """Writes the window's times ``t`` (s), ``eta_measured`` and ``eta_fitted`` (m), the
        ``loss_history`` (m²) and, as attributes, ``result`` (the JSON of :meth:`to_json`)
        and ``attrs`` (such as the trace's path and the scene's name)."""
        import h5py

        with h5py.File(path, "w") as f:
            for k in ("t", "eta_measured", "eta_fitted"):
                f[k] = np.asarray(getattr(self, k))
            f["loss_history"] = np.asarray(self.loss_history)
            f.attrs["result"] = json.dumps(self.to_json())
            for k, v in attrs.items():
                f.attrs[k] = v


def _traces(trace) -> list:
    """A trace or a sequence of traces, as a list."""
    return [trace] if isinstance(trace, Trace) else list(trace)


def _compare(fm: ForwardModel, traces: list, weights: Optional[Sequence[float]]) -> Callable:
    """``fn(eta, theta) -> r``: the weighted residuals w_g (η_sim,g(t - t0) + offset − η_meas,g)
    of every gauge g, concatenated in order, for the simulated records ``eta`` [n_steps, G]."""
    if len(traces) != len(fm.gauge_x):
        raise ConfigError(f"calibrate: {len(traces)} traces for {len(fm.gauge_x)} gauges (--gauge-x); give one each")
    dtype = fm.setup.state.x.dtype
    weights = [1.0] * len(traces) if weights is None else list(weights)
    measured = [(jnp.asarray(tr.t, dtype), jnp.asarray(tr.eta, dtype), float(w)) for tr, w in zip(traces, weights)]

    def fn(eta, theta):
        t0, offset = theta.get("t0", 0.0), theta.get("offset", 0.0)
        parts = [w * (at_times(fm, eta[:, g], t, t0, offset) - e) for g, (t, e, w) in enumerate(measured)]
        return jnp.concatenate(parts)

    return fn


def residual_fn(fm: ForwardModel, trace, names: Sequence[str], fixed: dict, *, checkpoint=False, weights=None):
    """r(z) = η_sim − η_meas on the trace's samples, as a function of the free coordinates of
    the fitted ``names`` (the others held at ``fixed``). ``trace``: one trace per gauge of
    ``fm`` (a :class:`Trace` for one), their residuals multiplied by ``weights`` (default 1)
    and concatenated."""
    compare = _compare(fm, _traces(trace), weights)

    def residual(zv):
        theta = _theta_from(zv, names, fixed)
        eta, bad = simulate_theta(fm, theta, checkpoint=checkpoint)
        return compare(eta, theta), bad

    return residual


def residual_batch_fn(
    fm: ForwardModel, trace, names: Sequence[str], fixed: dict, *, weights=None, devices=None
) -> Callable:
    """``fn(Z) -> (R, bad)``: :func:`residual_fn`'s residuals at each row of ``Z`` [B, len(names)]
    (free coordinates), [B, samples], and the [B] failure flags, the candidates run as one
    batch (:func:`batch_fn`: vmapped, sharded over the devices)."""
    return batch_fn(fm, lambda fm, zv: residual_fn(fm, trace, names, fixed, weights=weights)(zv), devices=devices)


def best_of_batch(losses: Sequence[float]) -> Optional[int]:
    """The index of the lowest of ``losses[1:]`` if it is below ``losses[0]`` (the point the
    candidates step from, evaluated in the same batch), else None (NaN counts as no loss)."""
    values = np.where(np.isfinite(np.asarray(losses, float)), np.asarray(losses, float), np.inf)
    k = 1 + int(np.argmin(values[1:])) if len(values) > 1 else None
    return k if k is not None and values[k] < values[0] else None


def forward_jacobian_fn(fm: ForwardModel, trace, names: Sequence[str], fixed: dict, *, weights=None):
    """``fn(z) -> (r, ∂r/∂z, bad)`` in forward mode, pushing tangents through the SPH run only
    for the coordinates it depends on (z_a, z_h; z_gain, z_h with a recorded paddle; z_alpha); t0
    and offset act after the run (a time
    shift and a constant), so their columns come from the cheap interpolation alone. Fitting
    (a, h, t0) costs two tangents through the flume instead of three, whatever the number of
    gauges. ``trace``, ``weights``: as :func:`residual_fn`'s."""
    dtype = fm.setup.state.x.dtype
    compare = _compare(fm, _traces(trace), weights)
    in_run = [i for i, k in enumerate(names) if k in IN_RUN[fm.maker] or k in IN_PHYSICS]

    def run_of(zv):  # η after each step, as a function of all coordinates (only the run's matter)
        return simulate_theta(fm, _theta_from(zv, names, fixed))

    def after_run(eta, zv):
        return compare(eta, _theta_from(zv, names, fixed))

    def fn(zv):
        basis = jnp.eye(len(names), dtype=dtype)[jnp.asarray(in_run, dtype=jnp.int32)] if in_run else None
        if in_run:
            (eta, bad), (d_eta, _) = jax.vmap(lambda v: jax.jvp(run_of, (zv,), (v,)), out_axes=(None, 0))(basis)
        else:
            eta, bad = run_of(zv)
        r = after_run(eta, zv)
        J = jax.jacfwd(lambda z: after_run(eta, z))(zv)  # direct: t0, offset (a, h columns are 0 here)
        if in_run:
            through = jax.vmap(lambda de: jax.jvp(lambda e: after_run(e, zv), (eta,), (de,))[1])(d_eta)
            J = J.at[:, jnp.asarray(in_run)].add(through.T)
        return r, J, bad

    return fn


def jacobian(residual, zv, mode: str = "forward"):
    """(r, ∂r/∂z, bad flag) at ``zv``: forward (``jax.jacfwd``) or reverse (``jax.jacrev``) mode."""
    jac = jax.jacfwd if mode == "forward" else jax.jacrev

    def with_value(z):
        r, bad = residual(z)
        return r, (r, bad)

    J, (r, bad) = jac(with_value, has_aux=True)(zv)
    return r, J, bad


def fit(trace: Trace | Sequence[Trace], scene: str = "soliton", *, rebuilds: int = 0, **options) -> FitResult:
    """Fits as :func:`fit_once` does (``options`` are its keywords), then ``rebuilds`` times
    builds the flume again at the fitted values and fits on from there.

    The flume a fit runs is compiled at its start: its c0, δt and lattice (stretched to each
    h) are the start's, so a fit that moved h far runs a flume that is not the one it
    arrived at. A rebuild makes it so, and its first loss is the loss of the rebuilt flume
    at the fitted values (re-evaluated, not carried over). The result is the last fit's,
    its ``loss_history`` and ``iterations`` those of every stage, ``builds`` one entry per
    stage (its start, its fitted values, its first and last loss, its iterations).
    """
    if not isinstance(rebuilds, int) or not 0 <= rebuilds <= 10:
        raise ConfigError(f"--rebuilds {rebuilds}: allowed an integer in [0, 10]")
    user = options.pop("progress", None)
    done = 0

    def progress(k, loss, theta):
        if user:
            user(done + k, loss, theta)

    res = fit_once(trace, scene, progress=progress, **options)
    builds = [_build_entry(res)]
    for _ in range(rebuilds):
        done = res.iterations
        init = {**(options.get("init") or {}), **res.params}
        nxt = fit_once(trace, scene, progress=progress, **{**options, "init": init})
        builds.append(_build_entry(nxt))
        nxt.loss_history = res.loss_history + nxt.loss_history
        nxt.iterations += res.iterations
        nxt.wall_time_s += res.wall_time_s
        nxt.init = res.init
        res = nxt
    res.builds = builds
    return res


def _build_entry(res: FitResult) -> dict:
    return {
        "start": dict(res.init),
        "fitted": dict(res.params),
        "first_loss": res.loss_history[0],
        "last_loss": res.loss_history[-1],
        "iterations": res.iterations,
    }


def fit_once(
    trace: Trace | Sequence[Trace],
    scene: str = "soliton",
    *,
    gauge_x: float | Sequence[float],
    noise: Optional[Sequence[float]] = None,
    init: Optional[dict] = None,
    fit_params: Optional[Sequence[str]] = None,
    bounds: Optional[dict] = None,
    overrides: Optional[dict] = None,
    window: tuple[Optional[float], Optional[float]] = (None, None),
    method: str = "gauss-newton",
    mode: str = "forward",
    max_iterations: int = 15,
    tol: float = 1e-4,
    step_tol: float = 0.1,
    max_rejections: int = 4,
    line_search: str = "sequential",
    learning_rate: float = 0.05,
    progress: Optional[Callable[[int, float, dict], None]] = None,
) -> FitResult:
    """Fits ``fit_params`` (of a, h, t0, offset; gain, h, t0, offset with a recorded paddle; and
    alpha, the artificial viscosity, where the run has it)
    so the simulated gauge at ``gauge_x`` matches ``trace`` in ``window`` (s) — or the gauges
    at several ``gauge_x`` their traces, at once.

    Args:
      trace: the measured record, or one per gauge (on one clock: t0 is shared).
      scene: a scene with a Goring piston or a paddle driven by its recorded motion (``series``),
        its water still below ``h``, over any bed (``soliton``, ``impact``, ``composite-beach``
        or a scene file).
      gauge_x: where the trace was measured (m from the piston at rest), or a list, one per trace.
      noise: with several traces, each one's noise level (m), by which its residuals are
        weighted (w_g = min σ / σ_g, so the loss is in m² of the quietest gauge); default:
        estimated from each trace (:func:`noise_level`). One trace is not weighted.
      init: starting values; missing ones from the scene's ``[calibrate] init``, then from
        :func:`analytic_guess` (a, h; t0 only when fitted), offset 0. With a recorded paddle:
        h the scene's, gain its ``stroke_gain`` (1), t0 its ``stroke_t0`` (the paddle file's
        time at the run's start: one laboratory clock).
      fit_params: the names to fit; default the scene's ``[calibrate] fit``, else a, h
        (gain, h with a recorded paddle).
      bounds: {name: (lo, hi)} the fit keeps a parameter in (each step projected onto
        them), over the scene's ``[calibrate] bounds``; a start outside given bounds is
        refused, an analytic guess outside them moved onto them.
      overrides: the scene's own parameters (``length``, ``dx``, ...), as in ``jsph run``.
      method: "gauss-newton" (Levenberg–Marquardt on the Jacobian), "adam" or "lbfgs" (optax).
      mode: "forward" (default) or "reverse" (checkpointed) derivatives.
      max_iterations, tol: stop after that many iterations or when the relative change of
        the loss falls below ``tol``.
      step_tol: Gauss–Newton also stops when a step moves every fitted parameter by less
        than ``step_tol`` of its standard error (the data cannot tell the two apart).
      max_rejections: ... and when that many damped retries (λ × 10 each)
        in a row find no lower loss: the linearised model no longer predicts the run.
      line_search: how those retries run once a step is rejected: "sequential" (default)
        runs each with its tangents, one after the other, until one is taken; "batch" runs
        them all at once without tangents, beside the point they step from (one vmapped
        program, :func:`residual_batch_fn`, its candidates sharded over the devices), and then
        the best of them with its tangents. On 2 CPU cores the batch is the slower (the
        composite beach's last iteration at d/10: 474 s against 372 s, docs/calibration.md):
        each candidate runs on one core, and the batch's program is one more to compile.
    """
    sc = scenes.load(scene)
    kind = wave_maker_of(sc)
    allowed = IN_RUN[kind] + tuple(IN_PHYSICS) + ("t0", "offset")
    fit_params, given, bounds = fit_settings(sc, fit_params, init, bounds)
    bad_names = [p for p in fit_params if p not in allowed]
    if bad_names:
        paddle = "a Goring piston" if kind == "goring" else "a recorded paddle"
        raise ConfigError(
            f"--fit {','.join(fit_params)}: {bad_names} not fittable with {paddle}; allowed {', '.join(allowed)}"
        )
    if method not in ("gauss-newton", "adam", "lbfgs"):
        raise ConfigError(f"method {method!r}: allowed gauss-newton, adam, lbfgs")
    if mode not in ("forward", "reverse"):
        raise ConfigError(f"mode {mode!r}: allowed forward, reverse")
    if line_search not in ("batch", "sequential"):
        raise ConfigError(f"--line-search {line_search}: allowed batch, sequential")
    start = time.perf_counter()
    traces = _traces(trace)
    xs = [float(x) for x in np.atleast_1d(np.asarray(gauge_x, dtype=float))]
    if len(xs) != len(traces):
        raise ConfigError(f"--gauge-x: {len(xs)} positions for {len(traces)} traces; give one per trace")
    wins = [tr.window(*window) for tr in traces]
    weights, sigma = _weights(wins, noise)
    win = wins[0]
    cfg = freeze(sc.schema(), dict(overrides or {}))  # as the forward model's build reads it
    if kind == "goring":
        guess = analytic_guess(win, xs[0], width=cfg.get("soliton_width", "kdv"))
        theta0 = {"a": guess["a"], "h": guess["h"], "t0": 0.0, "offset": 0.0}
        if "t0" in fit_params:
            theta0["t0"] = guess["t0"]
    else:
        theta0 = {"gain": cfg["stroke_gain"], "h": cfg["h"], "t0": _paddle_clock(cfg), "offset": 0.0}
    for name, key in IN_PHYSICS.items():
        if name in fit_params or name in given or name in bounds:
            if not cfg[key]:
                raise ConfigError(f"--fit {name}: the run has no {key}; switch it on (--set {key}=true)")
            theta0[name] = float(cfg[name])
    theta0.update(given)
    unknown = sorted(set(theta0) - set(allowed))
    if unknown:
        raise ConfigError(f"--init: {unknown} not a parameter of this scene's wave; allowed {', '.join(allowed)}")
    theta0 = _start_in_bounds(theta0, bounds, given, allowed)
    if kind == "goring" and not (theta0["a"] > 0 and theta0["h"] > 0 and theta0["a"] / theta0["h"] < A_OVER_H_MAX):
        raise ConfigError(f"--init a={theta0['a']}, h={theta0['h']}: needs a > 0, h > 0, a/h < {A_OVER_H_MAX}")
    if kind == "series" and not (theta0["gain"] > 0 and theta0["h"] > 0):
        raise ConfigError(f"--init gain={theta0['gain']}, h={theta0['h']}: needs gain > 0 and h > 0")
    fm = forward_model(scene, xs, simulated_time(wins, theta0["t0"]), theta0, overrides)
    names = tuple(fit_params)
    residual = residual_fn(fm, wins, names, theta0, checkpoint=(mode == "reverse"), weights=weights)
    z_all = to_free({k: jnp.asarray(v) for k, v in theta0.items()})
    zv = jnp.asarray([z_all[k] for k in names], fm.setup.state.x.dtype)
    if mode == "forward":
        step_fn = jax.jit(forward_jacobian_fn(fm, wins, names, theta0, weights=weights))
    else:
        step_fn = jax.jit(lambda zv: jacobian(residual, zv, mode))

    def loss_of(r):
        return 0.5 * float(jnp.sum(r**2))

    history: list[float] = []
    line_searches: list[list[float]] = []
    iterations = 0
    if method == "gauss-newton":
        lam = 1e-3
        batch = []  # the candidates' program without tangents, compiled at the first rejected step

        def values(Z):
            if not batch:
                batch.append(residual_batch_fn(fm, wins, names, theta0, weights=weights))
            return batch[0](Z)

        r, J, bad = step_fn(zv)
        _check(bad)
        history.append(loss_of(r))
        for iterations in range(1, max_iterations + 1):
            theta_old = _theta_of(zv, names, theta0)
            accepted, zv, r, J, lam, losses = damped_step(
                step_fn,
                values,
                zv,
                r,
                J,
                lam,
                history[-1],
                lambda z: _project(z, names, theta0, bounds),
                max_rejections=max_rejections,
                line_search=line_search,
            )
            if losses is not None:
                line_searches.append(losses)
            history.append(loss_of(r))
            theta_new = _theta_of(zv, names, theta0)
            if progress:
                progress(iterations, history[-1], theta_new)
            se = _stderr(_covariance(_jacobian_theta(J, zv, names, theta0), r), names)
            small_step = all(abs(theta_new[k] - theta_old[k]) < step_tol * se[k] for k in names)
            stuck = not accepted
            if stuck or small_step or abs(history[-2] - history[-1]) <= tol * max(history[-2], 1e-300):
                break
    else:
        import optax

        opt = optax.adam(learning_rate) if method == "adam" else optax.lbfgs()
        state = opt.init(zv)
        r, J, bad = step_fn(zv)
        history.append(loss_of(r))
        for iterations in range(1, max_iterations + 1):
            grad = J.T @ r
            value = 0.5 * jnp.sum(r**2)
            if method == "lbfgs":
                updates, state = opt.update(
                    grad, state, zv, value=value, grad=grad, value_fn=lambda z: 0.5 * jnp.sum(residual(z)[0] ** 2)
                )
            else:
                updates, state = opt.update(grad, state, zv)
            zv = _project(optax.apply_updates(zv, updates), names, theta0, bounds)
            r, J, bad = step_fn(zv)
            _check(bad)
            history.append(loss_of(r))
            if progress:
                progress(iterations, history[-1], _theta_of(zv, names, theta0))
            if abs(history[-2] - history[-1]) <= tol * max(history[-2], 1e-300):
                break
    theta = _theta_of(zv, names, theta0)
    r = np.asarray(r)
    edges = np.cumsum([0] + [len(w.t) for w in wins])
    pieces = [r[edges[g] : edges[g + 1]] for g in range(len(wins))]
    n_eff = float(sum(effective_samples(p) for p in pieces))
    misfit = np.concatenate([p / w for p, w in zip(pieces, weights)])  # unweighted, m
    measured = np.concatenate([w.eta for w in wins])
    per_gauge = [
        {
            "x": x,
            "samples": len(w.t),
            "noise": sigma[g],
            "weight": weights[g],
            "rms_residual": float(np.sqrt(np.mean((p / weights[g]) ** 2))),
        }
        for g, (x, w, p) in enumerate(zip(xs, wins, pieces))
    ]
    J_theta = _jacobian_theta(J, zv, names, theta0)
    cov = _covariance(J_theta, r)
    vif = variance_inflation(J_theta, names)
    return FitResult(
        params={k: float(v) for k, v in theta.items() if k in names or k in IN_RUN[kind]},
        stderr=_stderr(cov, names),
        stderr_correlated=_stderr(cov * len(r) / n_eff, names),
        correlation=_correlation(cov, names),
        variance_inflation=vif,
        unconstrained=[k for k in names if vif[k] >= UNCONSTRAINED_VIF],
        samples=len(r),
        effective_samples=n_eff,
        rms_residual=float(np.sqrt(np.mean(misfit**2))),
        iterations=iterations,
        loss_history=history,
        wall_time_s=time.perf_counter() - start,
        t=np.concatenate([w.t for w in wins]),
        eta_measured=measured,
        eta_fitted=misfit + measured,
        init={k: float(v) for k, v in theta0.items()},
        gauges=per_gauge if len(wins) > 1 else [],
        bounds={k: [float(lo), float(hi)] for k, (lo, hi) in bounds.items()},
        at_bounds=[k for k in names if k in bounds and _on_bound(theta[k], bounds[k])],
        line_searches=line_searches,
    )


def damped_step(
    step_fn: Callable,
    values: Callable,
    zv: Any,
    r: Any,
    J: Any,
    lam: float,
    last_loss: float,
    project: Callable = lambda z: z,
    *,
    max_rejections: int = 4,
    line_search: str = "sequential",
) -> tuple:
    """One Levenberg–Marquardt iteration from ``zv`` (residuals ``r``, Jacobian ``J`` there):
    the step at damping ``lam``, and if its loss is not at most ``last_loss`` the stronger
    dampings lam × 10, … × 10^max_rejections — all at once through ``values`` (``Z [B, n] ->
    (R, bad)``, no tangents) beside ``zv`` itself, the best of them below it then run through
    ``step_fn`` (``z -> (r, J, bad)``) (``line_search="batch"``), or one after the other
    through ``step_fn`` until one is taken (``"sequential"``). Every loss compared is from one
    program: ``step_fn``'s against ``last_loss`` (``step_fn``'s too), the batch's against its
    own value at ``zv`` (a run without tangents is another compiled program, its gauge
    different at round-off, and amplified over a run its loss by a few per cent: 4 % in the
    impact flume at 0.08 m). ``project`` keeps a candidate in the fit's bounds.

    Returns (accepted, z, r, J, lam, losses): the new point, its residuals and Jacobian and
    the damping for the next iteration (``lam`` / 3 after a step taken; the old point and
    ``lam`` if none was), and the batch's losses (m², ``zv``'s first; None without a batch).
    """
    JtJ, g = J.T @ J, J.T @ r

    def damped(lam):
        dz = -jnp.linalg.solve(JtJ + lam * jnp.diag(jnp.diag(JtJ) + 1e-12), g)
        return project(zv + dz) - zv

    def taken(r, bad):
        return not bool(bad) and 0.5 * float(jnp.sum(r**2)) <= last_loss

    dz = damped(lam)
    r_new, J_new, bad = step_fn(zv + dz)
    accepted, losses = taken(r_new, bad), None
    if not accepted and line_search == "batch" and max_rejections > 0:
        lams = [lam * 10.0**k for k in range(1, max_rejections + 1)]
        steps = [damped(x) for x in lams]
        R, bads = values(jnp.stack([zv] + [zv + d for d in steps]))
        losses = [float(x) for x in np.where(np.asarray(bads), np.inf, 0.5 * np.sum(np.asarray(R, float) ** 2, axis=1))]
        k = best_of_batch(losses)
        if k is not None:
            lam, dz = lams[k - 1], steps[k - 1]
            r_new, J_new, bad = step_fn(zv + dz)
            accepted = taken(r_new, bad)
    rejected = 0 if accepted else 1
    while not accepted and line_search == "sequential":
        lam *= 10.0
        if lam > 1e8 or rejected > max_rejections:
            break
        dz = damped(lam)
        r_new, J_new, bad = step_fn(zv + dz)
        accepted = taken(r_new, bad)
        rejected += 0 if accepted else 1
    if accepted:
        return True, zv + dz, r_new, J_new, max(lam / 3.0, 1e-9), losses
    return False, zv, r, J, lam, losses


def fit_settings(sc, fit_params=None, init=None, bounds=None) -> tuple[tuple, dict, dict]:
    """What a fit of scene ``sc`` fits, starts from and keeps within: the call's
    ``fit_params``, ``init`` and ``bounds``, over the scene's ``[calibrate]`` table, over a,
    h (gain, h with a recorded paddle). Bounds come back as {name: (lo, hi)}, checked
    (lo < hi; lo > 0 for a, h, gain and alpha)."""
    table = sc.calibrate or {}
    names = tuple(fit_params) if fit_params else tuple(table.get("fit", IN_RUN[wave_maker_of(sc)]))
    merged = {**table.get("bounds", {}), **(bounds or {})}
    out = {}
    for name, pair in merged.items():
        lo, hi = (float(v) for v in pair)
        if not lo < hi:
            raise ConfigError(f"--bounds {name}={lo:g}:{hi:g}: needs lo < hi")
        if name in ("a", "h", "gain", "alpha") and not lo > 0:
            raise ConfigError(f"--bounds {name}={lo:g}:{hi:g}: {name} is positive; needs 0 < lo < hi")
        out[name] = (lo, hi)
    return names, {**table.get("init", {}), **(init or {})}, out


def _start_in_bounds(theta0: dict, bounds: dict, given: dict, allowed: Sequence[str]) -> dict:
    """θ₀ with each bounded parameter inside its bounds: a given start outside them is
    refused; a guessed one is moved onto the nearer bound."""
    unknown = sorted(set(bounds) - set(allowed))
    if unknown:
        raise ConfigError(f"--bounds: {unknown} not a parameter of this scene's wave; allowed {', '.join(allowed)}")
    theta = dict(theta0)
    for name, (lo, hi) in bounds.items():
        if lo <= theta[name] <= hi:
            continue
        if name in given and not _on_bound(theta[name], (lo, hi)):  # a fit's own end may be off by round-off
            raise ConfigError(f"--init {name}={theta[name]:g}: outside --bounds {name}={lo:g}:{hi:g}")
        theta[name] = min(max(theta[name], lo), hi)
    return theta


def _project(zv, names, theta0: dict, bounds: dict):
    """The free coordinates ``zv`` with each bounded parameter moved onto its bounds."""
    if not any(n in bounds for n in names):
        return zv
    theta = _theta_from(zv, names, theta0)
    for name in names:
        if name in bounds:
            theta[name] = jnp.clip(theta[name], *bounds[name])
    if "a" in theta:  # a below a/h's limit at the clipped h
        theta["a"] = jnp.minimum(theta["a"], (1.0 - 1e-6) * A_OVER_H_MAX * theta["h"])
    z = to_free(theta)
    return jnp.asarray([z[k] for k in names], zv.dtype)


def _on_bound(value: float, bound: tuple) -> bool:
    lo, hi = bound
    return min(abs(value - lo), abs(value - hi)) <= 1e-6 * (hi - lo)


def simulated_time(windows: Sequence[Trace], t0: float) -> float:
    """How long (s) a fit's runs go for traces cut to ``windows`` with the model's t = 0 at
    ``t0`` on their clock: to the last window's end, t - t0, and a tenth of the windows' span
    (at least 0.05 s) more, room for t0 to move."""
    last, first = max(float(w.t[-1]) for w in windows), min(float(w.t[0]) for w in windows)
    return max(last - t0, 0.0) + max(0.05, 0.1 * (last - first))


def _paddle_clock(cfg) -> float:
    """The recorded paddle's time at the run's t = 0 (s): its ``stroke_t0``, else the file's first."""
    if cfg["stroke_t0"] is not None:
        return float(cfg["stroke_t0"])
    return float(scenes.read_stroke_file(cfg["stroke_file"], cfg["stroke_column"])[0][0])


def _weights(traces: list, noise: Optional[Sequence[float]]) -> tuple[list[float], list[float]]:
    """(weights, noise levels σ_g (m)) of the traces: weight 1 for one trace (its σ not
    needed: NaN); else min σ / σ_g, σ_g given or estimated (:func:`noise_level`)."""
    if len(traces) == 1:
        return [1.0], [float("nan")]
    if noise is not None and len(noise) != len(traces):
        raise ConfigError(f"--noise: {len(noise)} levels for {len(traces)} traces; give one per trace")
    sigma = [float(v) for v in noise] if noise is not None else [noise_level(tr) for tr in traces]
    bad = [k for k, v in enumerate(sigma) if not (math.isfinite(v) and v > 0.0)]
    if bad:
        raise ConfigError(f"--noise: trace {bad[0] + 1} has noise {sigma[bad[0]]!r}; allowed a positive level (m)")
    return [min(sigma) / v for v in sigma], sigma


def _theta_from(zv, names, fixed) -> dict:
    """θ from the free coordinates ``zv`` of ``names``, the others held at ``fixed``."""
    return from_free({**to_free({k: jnp.asarray(v) for k, v in fixed.items()}), **dict(zip(names, zv))})


def _theta_of(zv, names, theta0) -> dict:
    return {k: float(v) for k, v in _theta_from(zv, names, theta0).items()}


def _autocorrelation(r: np.ndarray) -> np.ndarray:
    """The sample autocorrelation ρ_k of ``r`` at lags 0 … n - 1 (by FFT); all zeros for a
    constant ``r``."""
    r = np.asarray(r, dtype=float) - np.mean(r)
    n = len(r)
    spectrum = np.fft.rfft(r, 2 * n)
    acov = np.fft.irfft(spectrum * np.conj(spectrum), 2 * n)[:n]
    return acov / acov[0] if acov[0] > 0.0 else np.zeros(n)


def _lag(rho: np.ndarray) -> int:
    below = np.nonzero(rho[1:] <= 0.0)[0]
    return max(int(below[0]) if below.size else len(rho) - 1, 1)


def correlation_lag(r: np.ndarray) -> int:
    """The lag (samples) up to which the residuals ``r`` are correlated: the last lag before
    their sample autocorrelation first falls to zero or below (at least 1)."""
    return _lag(_autocorrelation(r))


def effective_samples(r: np.ndarray) -> float:
    """The effective sample size of the residuals ``r``: n / (1 + 2 Σ_{k=1}^{L} ρ_k), the sum
    of the sample autocorrelations ρ_k up to :func:`correlation_lag` L (white noise: n; an
    AR(1) series of coefficient φ: n (1 - φ)/(1 + φ))."""
    rho = _autocorrelation(r)
    if rho[0] == 0.0:
        return float(len(rho))
    return float(len(rho) / max(1.0 + 2.0 * np.sum(rho[1 : _lag(rho) + 1]), 1.0))


def _jacobian_theta(J, zv, names, theta0) -> np.ndarray:
    """[n, p] the residuals' Jacobian in the fitted parameters θ themselves: J_θ = J_z ∂z/∂θ."""
    theta = _theta_of(zv, names, theta0)
    dz_dtheta = jax.jacfwd(lambda tv: jnp.stack([to_free({**theta0, **dict(zip(names, tv))})[k] for k in names]))(
        jnp.asarray([theta[k] for k in names])
    )
    return np.asarray(J) @ np.asarray(dz_dtheta)


def _covariance(J_theta, r) -> np.ndarray:
    """[p, p] the covariance of the fitted θ, σ² (J_θᵀ J_θ)⁻¹ (``J_theta`` from
    :func:`_jacobian_theta`), σ² the residual variance Σ r² / (n - p), the residuals taken as
    independent. Times n / n_eff, n_eff the residuals' :func:`effective_samples`, it is the
    covariance with correlated residuals: exact for regressors that vary slowly against the
    residuals' correlation (on a line fitted to AR(1) noise it gives the fits' spread to 1 %
    with 100 effective samples and reads 18 % low with 20, ``tests/test_calibrate.py``)."""
    r = np.asarray(r)
    dof = max(len(r) - J_theta.shape[1], 1)
    return float(np.sum(r**2)) / dof * np.linalg.pinv(J_theta.T @ J_theta)


def _stderr(cov: np.ndarray, names) -> dict:
    """{p: standard error}: the square roots of the covariance ``cov``'s diagonal."""
    return {k: float(np.sqrt(max(cov[i, i], 0.0))) for i, k in enumerate(names)}


def _correlation(cov: np.ndarray, names) -> dict:
    """{p: {q: ρ}}: the fitted parameters' correlations C_pq / √(C_pp C_qq) (the same with or
    without the residuals' correlation, which scales C)."""
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    outer = np.outer(sd, sd)
    rho = np.divide(cov, outer, out=np.zeros_like(cov), where=outer > 0)
    return {p: {q: float(rho[i, j]) for j, q in enumerate(names)} for i, p in enumerate(names)}


UNCONSTRAINED_VIF = 100.0  # a parameter's variance inflation at which the trace is said not to constrain it


def variance_inflation(J_theta: np.ndarray, names) -> dict:
    """{p: VIF}: how much the other parameters being free widens p's error bar, squared:
    1 / (1 - R²), R² the part of the trace's response to p (its column of ``J_theta`` [n, P])
    that a combination of the others' responses reproduces (least squares). 1: p acts on the
    trace as nothing else does; ≥ :data:`UNCONSTRAINED_VIF` (R² ≥ 0.99): the trace fixes only a
    combination of p with the others, its error bar at least ten times what it would be with
    them known; infinite where p does not act on the trace at all or the others reproduce its
    response exactly. Scale-free: a parameter's unit does not change it."""
    J_theta = np.asarray(J_theta, float)
    out = {}
    for i, k in enumerate(names):
        col = J_theta[:, i]
        norm2 = float(col @ col)
        others = np.delete(J_theta, i, axis=1)
        if norm2 == 0.0:
            out[k] = math.inf
            continue
        if others.shape[1]:
            coef = np.linalg.lstsq(others, col, rcond=None)[0]
            left = col - others @ coef
            unexplained = float(left @ left) / norm2
        else:
            unexplained = 1.0
        out[k] = math.inf if unexplained <= 1e-15 else 1.0 / unexplained
    return out


def _check(bad) -> None:
    if bool(bad):
        raise RuntimeError(
            "calibrate: the forward run overflowed its neighbour list or went unstable at this (a, h); "
            "start closer or raise capacity_multiplier"
        )
