"""Scenes: a validated configuration turned into a model, an initial state and parameters.

Two scenes so far::

  still-water                          dam-break
  |                 |  box_height      |                          |
  |~~~~~~~~~~~~~~~~~|  h               |#####                     |
  |                 |                  |#####  height = 2 L       |
  |_________________|                  |#####_____________________|
  <---- length ---->                   <-L->
                                       <--------- length = 4 L ------>

Walls are free-slip ghost-particle walls (see :mod:`jsph.walls`). Every scene shares the
numerics keys of :data:`NUMERICS`; ``jsph scenes`` lists them all.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from jsph import eos as tait
from jsph import walls as wl
from jsph import wavemaker as wm
from jsph.config import ConfigError, Param, validate
from jsph.integrate import time_step
from jsph.kernels import KERNELS
from jsph.neighbours import NeighbourSpec
from jsph.observables import Gauge, Observers, Probe
from jsph.solver import Model, Params, State
from jsph.terms import TERMS, Physics

# Largest CFL = δt c0/ε at which RK4 with the truncated Gaussian kernel stays stable,
# found by the sweep in ``benchmarks/cfl_sweep.py``: stable at 1.3 and unstable from 1.4 on
# in both the still-water tank and the dam break; 1.2 keeps a margin.
STABLE_CFL = 1.2

NUMERICS: dict[str, Param] = {
    p.name: p
    for p in [
        Param("dx", "float", None, "m", "particle spacing", lo=0.0, lo_open=True),
        Param("t_end", "float", None, "s", "simulated time", lo=0.0),
        Param("snapshot_every", "float", None, "s", "interval between particle snapshots", lo=0.0, lo_open=True),
        Param(
            "checkpoint_every",
            "float",
            None,
            "s",
            "interval between checkpoints for --resume (default: every snapshot)",
            lo=0.0,
            lo_open=True,
        ),
        Param("cfl", "float", 0.5, "-", f"time step as CFL = dt c0 / eps, at most {STABLE_CFL}", lo=0.0, lo_open=True),
        Param("allow_unstable_cfl", "bool", False, "-", "accept a cfl above the stable limit (for stress tests)"),
        Param("kernel", "str", "gaussian", "-", "smoothing kernel", choices=tuple(KERNELS)),
        Param("eps_over_dx", "float", 1.33, "-", "smoothing length over particle spacing", lo=1.0, hi=2.5),
        Param(
            "diffusion",
            "str",
            "rusanov",
            "-",
            "density diffusion",
            choices=("rusanov", "rusanov-plain", "delta-sph", "none"),
        ),
        Param("delta", "float", 0.1, "-", "delta-SPH coefficient", lo=0.0, hi=1.0),
        Param("viscosity", "bool", False, "-", "Monaghan artificial viscosity"),
        Param("alpha", "float", 0.02, "-", "artificial viscosity coefficient", lo=0.0, hi=1.0),
        Param(
            "c0_factor",
            "float",
            10.0,
            "-",
            "sound speed c0 = c0_factor sqrt(g H), H the depth (h + a for solitary waves)",
            lo=1.0,
            hi=200.0,
        ),
        Param("g", "float", 9.81, "m/s^2", "gravity", lo=0.0, lo_open=True, hi=100.0),
        Param("rho0", "float", 1000.0, "kg/m^3", "reference density", lo=0.0, lo_open=True),
        Param("dtype", "str", "float32", "-", "floating-point precision", choices=("float32", "float64")),
        Param("neighbour_format", "str", "dense", "-", "jax-md neighbour list format", choices=("dense", "sparse")),
        Param("capacity_multiplier", "float", 1.25, "-", "neighbour list head-room", lo=0.05, hi=10.0),
        Param("skin_over_dx", "float", 0.5, "-", "neighbour list skin over dx", lo=0.0, hi=5.0),
        Param("rho_band_low", "float", 0.8, "-", "lowest allowed rho/rho0", lo=0.0, lo_open=True, hi=1.0),
        Param("rho_band_high", "float", 1.25, "-", "highest allowed rho/rho0", lo=1.0, hi=10.0),
        Param("chunk_steps", "int", 200, "-", "steps per compiled chunk", lo=1, hi=100000),
    ]
}

MIN_PARTICLES_OVER_DEPTH = 8


@dataclass
class Setup:
    """Everything a run needs.

    Attributes:
      scene: scene name.
      config: the full validated configuration.
      model: static model.
      state: initial state.
      params: traced parameters.
      dx, dt, c0: particle spacing (m), time step (s), sound speed (m/s).
      t_end, snapshot_every: run length and snapshot interval (s).
    """

    scene: str
    config: dict
    model: Model
    state: State
    params: Params
    dx: float
    dt: float
    c0: float
    t_end: float
    snapshot_every: float


@dataclass(frozen=True)
class SceneDef:
    name: str
    doc: str
    params: dict[str, Param]
    defaults: dict[str, Any]
    build: Callable[[dict], Setup]

    def schema(self) -> dict[str, Param]:
        merged = {**NUMERICS, **self.params}
        return {k: _with_default(p, self.defaults.get(k, p.default)) for k, p in merged.items()}


def _with_default(p: Param, default: Any) -> Param:
    return Param(p.name, p.kind, default, p.unit, p.doc, p.lo, p.hi, p.lo_open, p.hi_open, p.choices)


def _terms(cfg: dict) -> tuple:
    names = ["continuity"]
    if cfg["diffusion"] != "none":
        names.append(cfg["diffusion"])
    names += ["pressure", "gravity"]
    if cfg["viscosity"]:
        names.append("viscosity")
    return tuple(TERMS[n]() for n in names)


def _block(x0: float, width: float, height: float, dx: float) -> tuple[np.ndarray, float, float]:
    """Particles filling [x0, x0+width] x [0, height] on a lattice close to dx.

    Returns (x [n, 2], spacing along x, spacing along y): the spacings are adjusted so that
    whole cells fill the block exactly.
    """
    nx, ny = max(1, round(width / dx)), max(1, round(height / dx))
    hx, hy = width / nx, height / ny
    gx, gy = np.meshgrid(x0 + (np.arange(nx) + 0.5) * hx, (np.arange(ny) + 0.5) * hy, indexing="ij")
    return np.stack([gx.ravel(), gy.ravel()], axis=1), hx, hy


def _numerics(cfg: dict):
    """(dtype, kernel, ε (m), support radius (m)) of a configuration; checks the CFL."""
    if cfg["cfl"] > STABLE_CFL and not cfg["allow_unstable_cfl"]:
        raise ConfigError(f"config key 'cfl' = {cfg['cfl']}: allowed (0, {STABLE_CFL}] (stable limit of RK4)")
    dtype = jnp.float64 if cfg["dtype"] == "float64" else jnp.float32
    kernel = KERNELS[cfg["kernel"]]()
    eps = cfg["eps_over_dx"] * cfg["dx"]
    return dtype, kernel, eps, kernel.support * eps


def _assemble(
    cfg: dict,
    *,
    walls: tuple,
    patches: list,
    water: np.ndarray,
    cell_area: float,
    level: float,
    c0: float,
    lower: tuple[float, float],
    upper: tuple[float, float],
    wall_params=None,
    damping=None,
    observers=None,
) -> Setup:
    """The :class:`Setup` of fluid ``water`` [N, 2] at rest (hydrostatic below ``level``, m)
    between ``walls`` with ghost ``patches``; the neighbour box spans [lower, upper] (m)."""
    dtype, kernel, eps, support = _numerics(cfg)
    dx = cfg["dx"]
    wall_set = wl.make_wall_set(walls, patches, dx)
    eos = tait.Tait(cfg["rho0"], c0, 7.0)
    rho = np.asarray(tait.hydrostatic_density(eos, cfg["g"], jnp.asarray(level - water[:, 1])), dtype=float)
    mass = rho * cell_area
    spec = NeighbourSpec(
        format=cfg["neighbour_format"],
        cutoff=support,
        skin=cfg["skin_over_dx"] * dx,
        lower=(lower[0] - dx, lower[1] - dx),
        size=(upper[0] - lower[0] + 2 * dx, upper[1] - lower[1] + 2 * dx),
        capacity_multiplier=cfg["capacity_multiplier"],
    )
    model = Model(
        kernel=kernel,
        terms=_terms(cfg),
        walls=wall_set,
        n_fluid=len(water),
        neighbours=spec,
        gravity=True,
        rho_band=(cfg["rho_band_low"], cfg["rho_band_high"]),
        damping=damping,
        observers=observers,
    )
    dt = float(time_step(cfg["cfl"], eps, c0))
    physics = Physics(
        rho0=jnp.asarray(cfg["rho0"], dtype),
        c0=jnp.asarray(c0, dtype),
        gamma=jnp.asarray(7.0, dtype),
        g=jnp.asarray(cfg["g"], dtype),
        eps=jnp.asarray(eps, dtype),
        alpha=jnp.asarray(cfg["alpha"], dtype),
        delta=jnp.asarray(cfg["delta"], dtype),
    )
    wall_params = jax.tree_util.tree_map(lambda v: jnp.asarray(v, dtype), wall_params)
    params = Params(physics=physics, mass=jnp.asarray(mass, dtype), dt=jnp.asarray(dt, dtype), walls=wall_params)
    state = State(x=jnp.asarray(water, dtype), u=jnp.zeros(water.shape, dtype), rho=jnp.asarray(rho, dtype))
    return Setup("", cfg, model, state, params, dx, dt, c0, cfg["t_end"], cfg["snapshot_every"])


def _tank(
    cfg: dict,
    length: float,
    water: np.ndarray,
    hx: float,
    hy: float,
    depth: float,
    box_height: float,
    wall_height: float,
) -> Setup:
    """A tank [0, length] with bottom, left and right walls holding the fluid ``water``.

    Ghosts line the walls up to ``wall_height``; the domain (and the neighbour box) reaches
    ``box_height``. Above the ghosts a wall still holds: a particle that crosses it is put
    back (see :func:`jsph.walls.reflect_into_domain`).
    """
    _, _, _, support = _numerics(cfg)
    dx = cfg["dx"]
    walls = (
        wl.wall("bottom", (0.0, 0.0), (0.0, 1.0)),
        wl.wall("left", (0.0, 0.0), (1.0, 0.0)),
        wl.wall("right", (length, 0.0), (-1.0, 0.0)),
    )
    margin = support + dx
    lower = (-margin, -margin)
    upper = (length + margin, box_height)
    ghosts = wl.ghost_lattice(walls, dx, support, lower, (upper[0], min(wall_height, box_height)))
    c0 = cfg["c0_factor"] * math.sqrt(cfg["g"] * depth)
    return _assemble(
        cfg,
        walls=walls,
        patches=[ghosts],
        water=water,
        cell_area=hx * hy,
        level=depth,
        c0=c0,
        lower=lower,
        upper=upper,
    )


def _check_depth(cfg: dict, key: str, depth: float) -> None:
    if depth / cfg["dx"] < MIN_PARTICLES_OVER_DEPTH:
        raise ConfigError(
            f"config key 'dx' = {cfg['dx']}: needs at least {MIN_PARTICLES_OVER_DEPTH} particles over "
            f"'{key}' = {depth} m, so dx <= {depth / MIN_PARTICLES_OVER_DEPTH:g} m"
        )


def build_still_water(cfg: dict) -> Setup:
    _check_depth(cfg, "h", cfg["h"])
    water, hx, hy = _block(0.0, cfg["length"], cfg["h"], cfg["dx"])
    box = cfg["box_height"] if cfg["box_height"] is not None else 1.5 * cfg["h"]
    if box <= cfg["h"]:
        raise ConfigError(f"config key 'box_height' = {box}: allowed float > h = {cfg['h']} m")
    return _tank(cfg, cfg["length"], water, hx, hy, cfg["h"], box, box)


def build_dam_break(cfg: dict) -> Setup:
    _check_depth(cfg, "L", cfg["L"])
    if cfg["length"] <= cfg["L"]:
        raise ConfigError(f"config key 'length' = {cfg['length']}: allowed float > L = {cfg['L']} m")
    water, hx, hy = _block(0.0, cfg["L"], cfg["height"], cfg["dx"])
    box = cfg["box_height"] if cfg["box_height"] is not None else 3.0 * cfg["height"]
    if box <= cfg["height"]:
        raise ConfigError(f"config key 'box_height' = {box}: allowed float > height = {cfg['height']} m")
    walls = cfg["wall_height"] if cfg["wall_height"] is not None else 1.5 * cfg["height"]
    return _tank(cfg, cfg["length"], water, hx, hy, cfg["height"], box, walls)


def _flume_water(length: float, h: float, dx: float, beach_start, slope: float) -> tuple[np.ndarray, float, float]:
    """Particles filling the flume below ``h``, above the bed, at least 0.4 dx from it."""
    water, hx, hy = _block(0.0, length, h, dx)
    if beach_start is not None:
        n = np.array([-slope, 1.0]) / math.hypot(slope, 1.0)
        sd = (water - np.array([beach_start, 0.0])) @ n
        water = water[sd >= 0.4 * dx]
    return water, hx, hy


def bed_height(x, beach_start, slope: float):
    """Height (m) of the flume's bed at ``x`` (m): flat, then the beach from ``beach_start``."""
    if beach_start is None:
        return np.zeros_like(np.asarray(x, dtype=float))
    return np.maximum(0.0, slope * (np.asarray(x, dtype=float) - beach_start))


def _flume(
    cfg: dict,
    *,
    stroke: Callable,
    wall_params: dict,
    stroke_range: tuple[float, float],
    c0: float,
    beach_start=None,
    slope: float = 0.0,
    damping=None,
    probe_heights=(),
) -> Setup:
    """A wave flume: piston at x = 0 driven by ``stroke(t, params) -> (x_b, u_b)``, flat bed,
    an optional plane beach of ``slope`` from ``beach_start`` (m), a vertical end wall at
    ``length``; gauges at ``cfg["gauges"]``, run-up and wall load at the end wall, pressure
    probes at ``probe_heights`` (m above the bed at the wall).

    Walls are indexed bottom (0), piston (1), end wall (2), beach (3). The piston's ghosts
    (x < 0, y > 0) move with it; the bottom's ghosts reach under the piston's whole stroke
    (``stroke_range``, m).
    """
    _, _, _, support = _numerics(cfg)
    dx, h, length = cfg["dx"], cfg["h"], cfg["length"]
    box = cfg["box_height"] if cfg["box_height"] is not None else 4.0 * h
    top = cfg["wall_height"] if cfg["wall_height"] is not None else 3.0 * h
    if box <= h:
        raise ConfigError(f"config key 'box_height' = {box}: allowed float > h = {h} m")
    if stroke_range[1] > 0.5 * length:
        raise ConfigError(
            f"config key 'length' = {length}: the piston's stroke {stroke_range[1]:.3g} m needs length > 2 stroke"
        )
    top = min(top, box)

    def motion(t, params):
        x_b, u_b = stroke(t, params)
        zero = jnp.zeros_like(x_b)
        return jnp.stack([x_b, zero]), jnp.stack([u_b, zero])

    walls = [
        wl.wall("bottom", (0.0, 0.0), (0.0, 1.0)),
        wl.wall("piston", (0.0, 0.0), (1.0, 0.0), motion),
        wl.wall("end", (length, 0.0), (-1.0, 0.0)),
    ]
    if beach_start is not None:
        walls.append(wl.wall("beach", (beach_start, 0.0), (-slope, 1.0)))
    walls = tuple(walls)
    fixed = tuple(w for w in walls if w.name != "piston")
    margin = support + dx
    lower = (stroke_range[0] - margin, -margin)
    upper = (length + margin, box)
    bed_ghosts = wl.ghost_lattice(fixed, dx, support, lower, (upper[0], top))
    piston_ghosts = wl.ghost_lattice((walls[1],), dx, support, (-margin, 0.0), (0.0, top), owner=1)

    for x in cfg["gauges"]:
        if not 0.0 < x < length:
            raise ConfigError(f"config key 'gauges': gauge at x = {x} m is outside the flume; allowed (0, {length}) m")
    bed_wall = float(bed_height(length, beach_start, slope))
    for y in probe_heights:
        if not 0.0 <= y <= top - bed_wall:
            raise ConfigError(
                f"config key 'probes': probe {y} m above the bed is off the wall; allowed [0, {top - bed_wall:.4g}] m"
            )
    observers = Observers(
        h=h,
        dx=dx,
        gauges=tuple(
            Gauge(f"G{k + 1}", float(x), float(bed_height(x, beach_start, slope))) for k, x in enumerate(cfg["gauges"])
        ),
        mirror_walls=(1, 2),
        runup_wall=2,
        runup_bed=bed_wall,
        probes=tuple(Probe(f"P{k + 1}", length, bed_wall + y) for k, y in enumerate(probe_heights)),
        probe_wall=2,
        wall_line=(bed_wall, top),
        probe_average=cfg["probe_average"],
    )
    water, hx, hy = _flume_water(length, h, dx, beach_start, slope)
    return _assemble(
        cfg,
        walls=walls,
        patches=[bed_ghosts, piston_ghosts],
        water=water,
        cell_area=hx * hy,
        level=h,
        c0=c0,
        lower=lower,
        upper=upper,
        wall_params=wall_params,
        damping=damping,
        observers=observers,
    )


def _check_soliton(cfg: dict) -> None:
    if cfg["a"] / cfg["h"] > SOLITARY_LIMIT:
        raise ConfigError(
            f"config key 'a' = {cfg['a']}: a/h = {cfg['a'] / cfg['h']:.3g} is above the solitary-wave limit "
            f"{SOLITARY_LIMIT}; allowed (0, {SOLITARY_LIMIT * cfg['h']:.4g}] m for h = {cfg['h']} m"
        )


def _solitary_flume(cfg: dict, beach_start=None, slope: float = 0.0) -> Setup:
    """A flume whose piston makes a Goring solitary wave of ``a`` on ``h``; c0 from h + a."""
    _check_depth(cfg, "h", cfg["h"])
    _check_soliton(cfg)
    g = cfg["g"]
    _, _, _, amp = wm.goring_constants(cfg["a"], cfg["h"], g)

    def stroke(t, params):
        return wm.goring_stroke(t, params["a"], params["h"], g)

    return _flume(
        cfg,
        stroke=stroke,
        wall_params={"a": cfg["a"], "h": cfg["h"]},
        stroke_range=(0.0, 2.0 * float(amp)),  # Goring's total stroke 2a/(k_s h)
        c0=cfg["c0_factor"] * math.sqrt(cfg["g"] * (cfg["a"] + cfg["h"])),
        beach_start=beach_start,
        slope=slope,
        probe_heights=cfg["probes"],
    )


def build_soliton(cfg: dict) -> Setup:
    return _solitary_flume(cfg)


def build_impact(cfg: dict) -> Setup:
    start = cfg["length"] - cfg["beach_length"]
    if start <= 0.0:
        raise ConfigError(
            f"config key 'beach_length' = {cfg['beach_length']}: allowed (0, {cfg['length']}) m (the flume length)"
        )
    return _solitary_flume(cfg, beach_start=start, slope=1.0 / cfg["beach_slope"])


def build_regular_waves(cfg: dict) -> Setup:
    _check_depth(cfg, "h", cfg["h"])
    period = 1.0 / cfg["f"]
    wavelength = wm.linear_wavelength(period, cfg["h"], cfg["g"])
    zone = cfg["damping_length"] if cfg["damping_length"] is not None else wavelength
    if zone >= cfg["length"]:
        raise ConfigError(f"config key 'damping_length' = {zone}: allowed (0, {cfg['length']}) m (the flume length)")
    ramp = cfg["ramp_periods"]

    def stroke(t, params):
        return wm.regular_stroke(t, params["a"], params["f"], ramp)

    c0 = cfg["c0_factor"] * math.sqrt(cfg["g"] * cfg["h"])
    return _flume(
        cfg,
        stroke=stroke,
        wall_params={"a": cfg["a"], "f": cfg["f"]},
        stroke_range=(-cfg["a"], cfg["a"]),
        c0=c0,
        damping=(cfg["length"], zone),
    )


SOLITARY_LIMIT = 0.78


def _p(name, default, unit, doc, **kw):
    return Param(name, "float", default, unit, doc, **kw)


def _positive(name, default, unit, doc, **kw):
    return Param(name, "float", default, unit, doc, lo=0.0, lo_open=True, **kw)


def _params(*ps: Param) -> dict[str, Param]:
    return {p.name: p for p in ps}


_FLUME_COMMON = (
    Param("gauges", "floats", [], "m", "free-surface gauge positions from the piston at rest", lo=0.0),
    Param("probes", "floats", [], "m", "pressure-probe heights above the bed at the end wall", lo=0.0),
    Param("probe_average", "int", 1, "-", "moving average of the probes over this many steps", lo=1, hi=1000),
    _positive("box_height", None, "m", "height of the domain (default 4 h)"),
    _positive("wall_height", None, "m", "height of the walls' ghost layers (default 3 h)"),
)


SCENES: dict[str, SceneDef] = {
    "still-water": SceneDef(
        "still-water",
        "a tank of water at rest (hydrostatics)",
        _params(
            _positive("length", 1.0, "m", "tank length"),
            _positive("h", 0.5, "m", "water depth"),
            _positive("box_height", None, "m", "height of the walls and of the domain (default 1.5 h)"),
        ),
        {"dx": 0.025, "t_end": 2.0, "snapshot_every": 0.1},
        build_still_water,
    ),
    "dam-break": SceneDef(
        "dam-break",
        "collapse of a water column L wide and 2L high in a tank 4L long (Martin & Moyce 1952)",
        _params(
            _positive("L", 1.0, "m", "width of the water column"),
            _positive("height", 2.0, "m", "height of the water column"),
            _positive("length", 4.0, "m", "tank length"),
            _positive("box_height", None, "m", "height of the domain (default 3 height)"),
            _positive("wall_height", None, "m", "height of the walls' ghost layers (default 1.5 height)"),
        ),
        {"dx": 0.05, "t_end": 1.4, "snapshot_every": 0.05},
        build_dam_break,
    ),
    "regular-waves": SceneDef(
        "regular-waves",
        "regular waves from a piston wave maker, absorbed by a damping zone (Lu et al. 2021, sec. 3.1)",
        _params(
            _positive("length", 3.0, "m", "flume length C"),
            _positive("h", 0.3, "m", "water depth H"),
            _positive("a", 0.01, "m", "piston amplitude"),
            _p("f", 1.25, "Hz", "wave-maker frequency", lo=0.0, lo_open=True, hi=10.0),
            _p("ramp_periods", 2.0, "-", "periods of the start-up ramp", lo=0.0, lo_open=True, hi=100.0),
            _p(
                "damping_length",
                None,
                "m",
                "damping-zone length L_t (default: linear wavelength)",
                lo=0.0,
                lo_open=True,
            ),
            *_FLUME_COMMON,
        ),
        {"dx": 0.02, "t_end": 10.0, "snapshot_every": 0.1, "gauges": [0.5, 0.75, 1.0, 1.25, 1.5], "probes": []},
        build_regular_waves,
    ),
    "soliton": SceneDef(
        "soliton",
        "a Goring solitary wave running down a flat flume and rebounding from its end wall (sec. 3.2)",
        _params(
            _positive("length", 5.0, "m", "flume length"),
            _positive("h", 0.1, "m", "water depth"),
            _positive("a", 0.025, "m", "soliton amplitude"),
            *_FLUME_COMMON,
        ),
        {"dx": 0.01, "t_end": 10.0, "snapshot_every": 0.1, "gauges": [1.0, 2.0, 3.0, 4.0], "probes": [0.0, 0.02, 0.04]},
        build_soliton,
    ),
    "impact": SceneDef(
        "impact",
        "a solitary wave breaking on a 1:14.85 beach onto a vertical wall (sec. 3.3)",
        _params(
            _positive("length", 14.5, "m", "flume length"),
            _positive("h", 0.713, "m", "water depth"),
            _positive("a", 0.0864, "m", "soliton amplitude"),
            _p("beach_slope", 14.85, "-", "beach slope 1 : beach_slope", lo=1.0, hi=1000.0),
            _positive("beach_length", 10.55, "m", "horizontal length of the beach, ending at the wall"),
            *_FLUME_COMMON,
        ),
        {
            "dx": 0.02,
            "t_end": 12.0,
            "snapshot_every": 0.1,
            "gauges": [2.8],
            "probes": [0.053, 0.073, 0.093],
            "probe_average": 5,
        },
        build_impact,
    ),
}


def scene_def(name: str) -> SceneDef:
    if name not in SCENES:
        raise ConfigError(f"unknown scene {name!r}; scenes: {', '.join(SCENES)}")
    return SCENES[name]


def build(name: str, overrides: dict | None = None) -> Setup:
    """Validates ``overrides`` against scene ``name``'s schema and builds its :class:`Setup`."""
    sd = scene_def(name)
    cfg = validate(sd.schema(), dict(overrides or {}))
    setup = sd.build(cfg)
    setup.scene = name
    return setup
