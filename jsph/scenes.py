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

import json
import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import jax
import jax.numpy as jnp
import numpy as np

from jsph import eos as tait
from jsph import walls as wl
from jsph import wavemaker as wm
from jsph.config import ConfigError, Param, read_csv_columns, validate
from jsph.integrate import time_step
from jsph.kernels import KERNELS
from jsph.neighbours import NeighbourSpec
from jsph.observables import Gauge, Observers, Probe
from jsph.pairs import cpu_row_devices
from jsph.solver import Model, Params, State
from jsph.terms import TERMS, Physics

# Largest CFL = δt c0/ε at which RK4 with the truncated Gaussian kernel stays stable,
# found by the sweep in ``benchmarks/cfl_sweep.py``: stable at 1.3 and unstable from 1.4 on
# in both the still-water tank and the dam break; 1.2 keeps a margin. Re-measured with the
# C² kernel by ``jsph validate cfl``: dam break δx = 0.05 m stable at 1.3, unstable at 1.4;
# δx = 0.1 m stable at 1.4, unstable at 1.6.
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
        Param(
            "neighbour_format",
            "str",
            "cells",
            "-",
            "neighbour list: cells (jsph's sorted cell list), dense or sparse (jax-md)",
            choices=("cells", "dense", "sparse"),
        ),
        Param("capacity_multiplier", "float", 1.25, "-", "neighbour list head-room", lo=0.05, hi=10.0),
        Param("skin_over_dx", "float", 0.5, "-", "neighbour list skin over dx", lo=0.0, hi=5.0),
        Param(
            "row_devices",
            "int",
            0,
            "-",
            "devices the pair passes split their rows over (0: every CPU device on the CPU, 1 on a GPU)",
            lo=0,
            hi=4096,
        ),
        Param("rho_band_low", "float", 0.8, "-", "lowest allowed rho/rho0", lo=0.0, lo_open=True, hi=1.0),
        Param("rho_band_high", "float", 1.25, "-", "highest allowed rho/rho0", lo=1.0, hi=10.0),
        Param("chunk_steps", "int", 200, "-", "steps per compiled chunk", lo=1, hi=100000),
    ]
}

MIN_PARTICLES_OVER_DEPTH = 8


def _row_devices(wanted: int) -> int:
    """The ``row_devices`` of a configuration: 0 for the default (:func:`jsph.pairs.cpu_row_devices`),
    else 1 to the number of devices JAX has."""
    available = len(jax.devices())
    if wanted > available:
        raise ConfigError(
            f"config key 'row_devices' = {wanted}: allowed 0 (the default) or 1 to {available} (JAX's devices)"
        )
    return wanted or cpu_row_devices()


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
    scene_file: str = ""


def _with_default(p: Param, default: Any) -> Param:
    return Param(p.name, p.kind, default, p.unit, p.doc, p.lo, p.hi, p.lo_open, p.hi_open, p.choices)


DIFFUSION_TERMS = ("rusanov", "rusanov-plain", "delta-sph")


def _terms(cfg: dict) -> tuple:
    """The term objects of a configuration: its ``diffusion`` and ``viscosity`` keys
    (whose defaults are what the scene's ``terms`` name) on top of continuity, pressure
    and gravity."""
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
    ghost_spacing: tuple[float, float],
    level: float,
    c0: float,
    lower: tuple[float, float],
    upper: tuple[float, float],
    wall_params=None,
    damping=None,
    observers=None,
) -> Setup:
    """The :class:`Setup` of fluid ``water`` [N, 2] at rest (hydrostatic below ``level``, m)
    between ``walls`` with ghost ``patches`` of lattice ``ghost_spacing`` (s_x, s_y) (m); the
    neighbour box spans [lower, upper] (m)."""
    dtype, kernel, eps, support = _numerics(cfg)
    dx = cfg["dx"]
    wall_set = wl.make_wall_set(walls, patches, math.sqrt(ghost_spacing[0] * ghost_spacing[1]))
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
        row_devices=_row_devices(cfg["row_devices"]),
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
        level=jnp.asarray(level, dtype),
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
    # the ghost columns sit half a cell behind both side walls, the rows half the fluid's row
    # spacing under the bottom: each wall then mirrors the fluid lattice next to it
    spacing = (length / max(1, round(length / dx)), hy)
    ghosts = wl.ghost_lattice(walls, spacing, support, lower, (upper[0], min(wall_height, box_height)))
    c0 = cfg["c0_factor"] * math.sqrt(cfg["g"] * depth)
    return _assemble(
        cfg,
        walls=walls,
        patches=[ghosts],
        water=water,
        cell_area=hx * hy,
        ghost_spacing=spacing,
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
    box = cfg["box_height"] if cfg["box_height"] is not None else 5.0 * cfg["height"]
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
    observables=("gauges", "runup", "probes", "wall"),
) -> Setup:
    """A wave flume: piston at x = 0 driven by ``stroke(t, params) -> (x_b, u_b)``, flat bed,
    an optional plane beach of ``slope`` from ``beach_start`` (m), a vertical end wall at
    ``length``; of ``observables``: gauges at ``cfg["gauges"]``, run-up and wall load at
    the end wall, pressure probes at ``cfg["probes"]`` (m above the bed at the wall).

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
    water, hx, hy = _flume_water(length, h, dx, beach_start, slope)
    # the ghost lattice is the fluid's (h_x = length / n_x, h_y = h / n_y): the piston at
    # rest, the end wall and the flat bed each lie half a cell from the fluid next to them
    bed_ghosts = wl.ghost_lattice(fixed, (hx, hy), support, lower, (upper[0], top))
    piston_ghosts = wl.ghost_lattice((walls[1],), (hx, hy), support, (-margin, 0.0), (0.0, top), owner=1)

    gauges = cfg["gauges"] if "gauges" in observables else []
    probe_heights = cfg["probes"] if "probes" in observables else []
    for x in gauges:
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
            Gauge(f"G{k + 1}", float(x), float(bed_height(x, beach_start, slope))) for k, x in enumerate(gauges)
        ),
        mirror_walls=(1, 2),
        runup_wall=2 if "runup" in observables else None,
        runup_bed=bed_wall,
        probes=tuple(Probe(f"P{k + 1}", length, bed_wall + y) for k, y in enumerate(probe_heights)),
        probe_wall=2,
        wall_line=(bed_wall, top) if "wall" in observables else None,
        probe_average=cfg["probe_average"] if "probes" in observables else 1,
    )
    return _assemble(
        cfg,
        walls=walls,
        patches=[bed_ghosts, piston_ghosts],
        water=water,
        cell_area=hx * hy,
        ghost_spacing=(hx, hy),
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


def read_stroke_file(path: str) -> tuple[np.ndarray, np.ndarray]:
    """A paddle signal from a CSV file with a header and columns ``t`` (s) and ``x`` (m)."""
    t, x = read_csv_columns(path, ("t", "x"), f"config key 'stroke_file' = {path!r}")
    if len(t) < 2 or not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
        raise ConfigError(f"config key 'stroke_file' = {path!r}: needs at least two finite samples")
    if not np.all(np.diff(t) > 0):
        raise ConfigError(f"config key 'stroke_file' = {path!r}: times must be strictly increasing")
    return t, x


def _wave_maker(cfg: dict, kind: str):
    """(stroke(t, params) -> (x_b, u_b), its traced parameters, stroke range (m), the depth
    (m) the sound speed is scaled by) of the wave maker ``kind``."""
    g = cfg["g"]
    if kind == "goring":
        _check_soliton(cfg)
        width = cfg["soliton_width"]
        _, _, _, amp = wm.goring_constants(cfg["a"], cfg["h"], g, width)

        def goring(t, params):
            return wm.goring_stroke(t, params["a"], params["h"], g, width=width)

        # Goring's total stroke is 2a/(k_s h); c0 from the crest depth h + a
        return goring, {"a": cfg["a"], "h": cfg["h"]}, (0.0, 2.0 * float(amp)), cfg["h"] + cfg["a"]
    if kind == "regular":
        ramp = cfg["ramp_periods"]

        def regular(t, params):
            return wm.regular_stroke(t, params["a"], params["f"], ramp)

        return regular, {"a": cfg["a"], "f": cfg["f"]}, (-cfg["a"], cfg["a"]), cfg["h"]
    t_s, x_s = read_stroke_file(cfg["stroke_file"])
    series = wm.series_stroke(t_s, x_s)
    x_rel = x_s - x_s[0]

    def measured(t, params):
        return series(t)

    return measured, {}, (min(0.0, float(x_rel.min())), max(0.0, float(x_rel.max()))), cfg["h"]


def build_flume(cfg: dict, scene: Scene) -> Setup:
    """A flume as its scene file names it: wave maker, damping zone, beach, observables."""
    _check_depth(cfg, "h", cfg["h"])
    stroke, wall_params, stroke_range, depth = _wave_maker(cfg, scene.wave_maker)
    beach_start, slope = None, 0.0
    if scene.beach:
        beach_start = cfg["length"] - cfg["beach_length"]
        if beach_start <= 0.0:
            raise ConfigError(
                f"config key 'beach_length' = {cfg['beach_length']}: allowed (0, {cfg['length']}) m (the flume length)"
            )
        slope = 1.0 / cfg["beach_slope"]
    damping = None
    if scene.damping:
        zone = cfg["damping_length"]
        if zone is None:
            if scene.wave_maker != "regular":
                raise ConfigError("config key 'damping_length': needs a value (m) without a regular wave maker")
            zone = wm.linear_wavelength(1.0 / cfg["f"], cfg["h"], cfg["g"])
        if zone >= cfg["length"]:
            raise ConfigError(
                f"config key 'damping_length' = {zone}: allowed (0, {cfg['length']}) m (the flume length)"
            )
        damping = (cfg["length"], zone)
    return _flume(
        cfg,
        stroke=stroke,
        wall_params=wall_params,
        stroke_range=stroke_range,
        c0=cfg["c0_factor"] * math.sqrt(cfg["g"] * depth),
        beach_start=beach_start,
        slope=slope,
        damping=damping,
        observables=scene.observables,
    )


SOLITARY_LIMIT = 0.78


def _p(name, default, unit, doc, **kw):
    return Param(name, "float", default, unit, doc, **kw)


def _positive(name, default, unit, doc, **kw):
    return Param(name, "float", default, unit, doc, lo=0.0, lo_open=True, **kw)


def _params(*ps: Param) -> dict[str, Param]:
    return {p.name: p for p in ps}


GEOMETRY_PARAMS: dict[str, dict[str, Param]] = {
    "tank": _params(
        _positive("length", 1.0, "m", "tank length"),
        _positive("h", 0.5, "m", "water depth"),
        _positive("box_height", None, "m", "height of the walls and of the domain (default 1.5 h)"),
    ),
    "dam-break": _params(
        _positive("L", 1.0, "m", "width of the water column"),
        _positive("height", 2.0, "m", "height of the water column"),
        _positive("length", 4.0, "m", "tank length"),
        _positive(
            "box_height",
            None,
            "m",
            "height of the domain (default 5 height: room for the jet up the far wall)",
        ),
        _positive("wall_height", None, "m", "height of the walls' ghost layers (default 1.5 height)"),
    ),
    "flume": _params(
        _positive("length", 5.0, "m", "flume length C, from the piston at rest to the end wall"),
        _positive("h", 0.1, "m", "still water depth at the piston"),
        _positive("box_height", None, "m", "height of the domain (default 4 h)"),
        _positive("wall_height", None, "m", "height of the walls' ghost layers (default 3 h)"),
    ),
}
WAVE_MAKER_PARAMS: dict[str, dict[str, Param]] = {
    "regular": _params(
        _positive("a", 0.01, "m", "piston amplitude"),
        _p("f", 1.25, "Hz", "wave-maker frequency", lo=0.0, lo_open=True, hi=10.0),
        _p("ramp_periods", 2.0, "-", "periods of the start-up ramp", lo=0.0, lo_open=True, hi=100.0),
    ),
    "goring": _params(
        _positive("a", 0.025, "m", "soliton amplitude"),
        Param(
            "soliton_width",
            "str",
            "kdv",
            "-",
            "sech² the stroke is built for: kdv κ = √(3a/4h³) (Goring 1978, the paper's) or rayleigh "
            "κ = √(3a/(4h²(h+a)))",
            choices=wm.GORING_WIDTHS,
        ),
    ),
    "series": _params(Param("stroke_file", "str", None, "-", "CSV paddle signal with columns t (s), x (m)")),
}
DAMPING_PARAMS = _params(
    _p("damping_length", None, "m", "damping-zone length L_t (default: linear wavelength)", lo=0.0, lo_open=True)
)
BEACH_PARAMS = _params(
    _p("beach_slope", 14.85, "-", "beach slope 1 : beach_slope", lo=1.0, hi=1000.0),
    _positive("beach_length", 10.55, "m", "horizontal length of the beach, ending at the wall"),
)
OBSERVABLE_PARAMS: dict[str, dict[str, Param]] = {
    "gauges": _params(
        Param("gauges", "floats", [], "m", "free-surface gauge positions from the piston at rest", lo=0.0)
    ),
    "runup": {},
    "probes": _params(
        Param("probes", "floats", [], "m", "pressure-probe heights above the bed at the end wall", lo=0.0),
        Param("probe_average", "int", 1, "-", "moving average of the probes over this many steps", lo=1, hi=1000),
    ),
    "wall": {},
}
GEOMETRY_WALLS = {
    "tank": ("bottom", "left", "right"),
    "dam-break": ("bottom", "left", "right"),
    "flume": ("bottom", "piston", "end"),
}
SCENE_KEYS = ("name", "description", "geometry", "terms", "walls", "wave_maker", "damping", "beach", "observables")


@dataclass(frozen=True)
class Scene:
    """A scene: what its flume or tank is made of and the defaults of its parameters.

    The same thing as a scene file (``jsph/scene_files/NAME.toml``; :func:`load`,
    :meth:`to_toml`). Only what a scene names is built and compiled: its ``terms`` (the
    ``diffusion`` and ``viscosity`` keys default to them), its walls, its wave maker, a
    damping zone only with ``damping``, a beach only with ``beach``, and only the
    ``observables`` it lists ("gauges", "runup", "probes", "wall").

    Attributes:
      name, description: as listed by ``jsph scenes``.
      geometry: "tank", "dam-break" or "flume".
      terms: right-hand-side terms (names of :data:`jsph.terms.TERMS`).
      walls: wall names, as the geometry makes them (checked).
      wave_maker: "regular", "goring" or "series" (flumes only).
      damping, beach: flume pieces.
      observables: what is recorded at every step.
      defaults: default values of the scene's parameters.
    """

    name: str
    description: str
    geometry: str
    terms: tuple[str, ...]
    walls: tuple[str, ...]
    wave_maker: Optional[str] = None
    damping: bool = False
    beach: bool = False
    observables: tuple[str, ...] = ()
    defaults: dict = field(default_factory=dict)

    def __post_init__(self):
        _check_scene(self)

    def params(self) -> dict[str, Param]:
        """The scene's own parameters (without :data:`NUMERICS`), with the file's defaults."""
        ps = dict(GEOMETRY_PARAMS[self.geometry])
        if self.wave_maker is not None:
            ps.update(WAVE_MAKER_PARAMS[self.wave_maker])
        if self.damping:
            ps.update(DAMPING_PARAMS)
        if self.beach:
            ps.update(BEACH_PARAMS)
        for o in self.observables:
            ps.update(OBSERVABLE_PARAMS[o])
        return ps

    def schema(self) -> dict[str, Param]:
        """Every key ``jsph run`` accepts for this scene, with its default."""
        diffusion = next((t for t in self.terms if t in DIFFUSION_TERMS), "none")
        derived = {"diffusion": diffusion, "viscosity": "viscosity" in self.terms}
        merged = {**NUMERICS, **self.params()}
        return {k: _with_default(p, {**derived, **self.defaults}.get(k, p.default)) for k, p in merged.items()}

    def to_toml(self) -> str:
        """The scene file of this scene."""
        lines = [f"{k} = {_toml(getattr(self, k))}" for k in SCENE_KEYS if getattr(self, k) is not None]
        lines += ["", "[defaults]"] + [f"{k} = {_toml(v)}" for k, v in self.defaults.items() if v is not None]
        return "\n".join(lines) + "\n"


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return json.dumps(v)
    return "[" + ", ".join(_toml(x) for x in v) + "]"


def _check_scene(sc: Scene) -> None:
    where = f"scene {sc.name!r}"
    if sc.geometry not in GEOMETRY_PARAMS:
        raise ConfigError(f"{where}: geometry {sc.geometry!r}; allowed {', '.join(GEOMETRY_PARAMS)}")
    unknown = [t for t in sc.terms if t not in TERMS]
    if unknown:
        raise ConfigError(f"{where}: terms {unknown}; allowed {', '.join(TERMS)}")
    for t in ("continuity", "pressure", "gravity"):
        if t not in sc.terms:
            raise ConfigError(f"{where}: terms must name {t!r}")
    if sum(t in DIFFUSION_TERMS for t in sc.terms) > 1:
        raise ConfigError(f"{where}: terms name more than one density diffusion of {DIFFUSION_TERMS}")
    walls = GEOMETRY_WALLS[sc.geometry] + (("beach",) if sc.beach else ())
    if tuple(sc.walls) != walls:
        raise ConfigError(f"{where}: walls {list(sc.walls)}; a {sc.geometry} with these pieces has {list(walls)}")
    if (sc.geometry == "flume") != (sc.wave_maker is not None):
        raise ConfigError(f"{where}: a wave_maker is needed by a flume and only by a flume")
    if sc.wave_maker is not None and sc.wave_maker not in WAVE_MAKER_PARAMS:
        raise ConfigError(f"{where}: wave_maker {sc.wave_maker!r}; allowed {', '.join(WAVE_MAKER_PARAMS)}")
    if (sc.damping or sc.beach or sc.observables) and sc.geometry != "flume":
        raise ConfigError(f"{where}: damping, beach and observables are flume pieces")
    bad = [o for o in sc.observables if o not in OBSERVABLE_PARAMS]
    if bad:
        raise ConfigError(f"{where}: observables {bad}; allowed {', '.join(OBSERVABLE_PARAMS)}")
    schema = sc.schema()
    extra = [k for k in sc.defaults if k not in schema]
    if extra:
        raise ConfigError(f"{where}: defaults for unknown keys {extra}")
    for k, v in sc.defaults.items():
        if v is not None:
            schema[k].check(v)


SCENE_DIR = Path(__file__).parent / "scene_files"


def scene_from_toml(text: str, source: str = "<text>") -> Scene:
    """A :class:`Scene` from the text of a scene file."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"scene file {source}: {e}") from None
    extra = [k for k in raw if k not in SCENE_KEYS + ("defaults",)]
    if extra:
        raise ConfigError(f"scene file {source}: unknown keys {extra}; allowed {', '.join(SCENE_KEYS)}, [defaults]")
    missing = [k for k in ("name", "description", "geometry", "terms", "walls") if k not in raw]
    if missing:
        raise ConfigError(f"scene file {source}: missing keys {missing}")
    tuples = {k: tuple(raw[k]) for k in ("terms", "walls", "observables") if k in raw}
    return Scene(**{**raw, **tuples, "defaults": dict(raw.get("defaults", {}))})


def load(scene: str | Scene) -> Scene:
    """A scene by name (a file shipped in ``jsph/scene_files``), by path to a TOML file, or as is."""
    if isinstance(scene, Scene):
        return scene
    packaged = SCENE_DIR / f"{scene}.toml"
    if packaged.is_file():
        return scene_from_toml(packaged.read_text(), str(packaged))
    if scene.endswith(".toml") and Path(scene).is_file():
        return scene_from_toml(Path(scene).read_text(), scene)
    raise ConfigError(f"unknown scene {scene!r}; scenes: {', '.join(SCENES)} (or a path to a scene .toml file)")


BUILDERS: dict[str, Callable[[dict, Scene], Setup]] = {
    "tank": lambda cfg, scene: build_still_water(cfg),
    "dam-break": lambda cfg, scene: build_dam_break(cfg),
    "flume": build_flume,
}

# The shipped scenes, simplest first (``jsph scenes`` lists them in this order).
SCENE_ORDER = ("still-water", "dam-break", "regular-waves", "soliton", "impact")
SCENES: dict[str, Scene] = {
    name: load(name) for name in sorted((p.stem for p in SCENE_DIR.glob("*.toml")), key=(SCENE_ORDER + ("",)).index)
}


def build(scene: str | Scene, overrides: dict | None = None) -> Setup:
    """Validates ``overrides`` against the scene's schema and builds its :class:`Setup`.

    ``scene``: a name (see ``jsph scenes``), a path to a scene file, or a :class:`Scene`.
    """
    sc = load(scene)
    cfg = validate(sc.schema(), dict(overrides or {}))
    setup = BUILDERS[sc.geometry](cfg, sc)
    setup.scene = sc.name
    setup.scene_file = sc.to_toml()
    return setup
