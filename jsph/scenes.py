"""Scenes: a scene file and a configuration turned into a model, an initial state and parameters.

:func:`build` reads a scene (:mod:`jsph.scene_file`: walls, fluid, terms, wave maker,
observables, as data), validates the configuration against its schema, evaluates every
formula of the file against it, and builds

- the walls (:mod:`jsph.walls`: polylines joined where they meet, a wave maker's piston
  moving with its stroke) and their ghost lattice, fitted to the fluid's lattice so that a
  straight wall a whole number of cells from the fluid mirrors it exactly;
- the fluid at rest, hydrostatic below its level, each region filled on its own lattice
  and kept at least 0.4 δx from the walls;
- the sound speed c0 = c0_factor √(g H), the time step δt = cfl ε / c0, the neighbour box
  (the walls and the piston's whole stroke, plus the kernel's support);
- the observables: gauges (any x, over whatever bed), pressure probes, run-up and wall load
  on a named vertical wall.

Every scene shares the numerics keys of :data:`jsph.scene_file.NUMERICS`; ``jsph scenes``
lists them all.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any, Optional

import jax
import jax.numpy as jnp
import numpy as np

from jsph import eos as tait
from jsph import expressions
from jsph import walls as wl
from jsph import wavemaker as wm
from jsph.config import Config, ConfigError, freeze, read_csv_columns, validate
from jsph.integrate import time_step
from jsph.kernels import KERNELS
from jsph.neighbours import NeighbourSpec
from jsph.observables import Gauge, Observers, Probe
from jsph.pairs import cpu_row_devices
from jsph.scene_file import (
    DIFFUSION_TERMS,
    NUMERICS,
    SCENE_DIR,
    SOLITARY_LIMIT,
    STABLE_CFL,
    Scene,
    load,
    load_all,
    scene_from_toml,
    scene_names,
)
from jsph.solver import Model, Params, State
from jsph.terms import TERMS, Physics

__all__ = ["NUMERICS", "SCENE_DIR", "SCENES", "STABLE_CFL", "Scene", "Setup", "build", "load", "scene_from_toml"]
__all__ += ["DIFFUSION_TERMS", "SOLITARY_LIMIT", "scene_names"]

log = logging.getLogger(__name__)

MIN_PARTICLES_OVER_DEPTH = 8
# a fluid particle starts at least this far from a wall (over δx)
MIN_WALL_DISTANCE = 0.4
# consecutive segments of a wall turning by more than this (degrees) fold back on themselves
MAX_TURN_DEG = 150.0
# a window's start (window_start) within this fraction of a lattice spacing of one of its lines
LATTICE_TOLERANCE = 1e-4
# how many rows at the top of a column share what is left of its depth over whole rows
TOP_ROWS = 4
# a column's depth within this fraction of δx above a whole number of rows is filled by whole rows
WHOLE_ROW_TOLERANCE = 1e-3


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
      scene_file: the text of the scene file it was built from.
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


def _row_devices(wanted: int) -> int:
    """The ``row_devices`` of a configuration: 0 for the default (:func:`jsph.pairs.cpu_row_devices`),
    else 1 to the number of this process's devices."""
    available = len(jax.local_devices())
    if wanted > available:
        raise ConfigError(
            f"config key 'row_devices' = {wanted}: allowed 0 (the default) or 1 to {available} (JAX's devices)"
        )
    return wanted or cpu_row_devices()


def _terms(cfg: Config) -> tuple:
    """The term objects of a configuration: its ``diffusion`` and ``viscosity`` keys
    (whose defaults are what the scene's ``terms`` name) on top of continuity, pressure
    and gravity."""
    names = ["continuity"]
    if cfg.diffusion != "none":
        names.append(cfg.diffusion)
    names += ["pressure", "gravity"]
    if cfg.viscosity:
        names.append("viscosity")
    if cfg.shifting:
        names.append("shifting")
    made = {"shifting": lambda: TERMS["shifting"](1.0 / cfg.eps_over_dx, KERNELS[cfg.kernel](), cfg.shift_ale)}
    return tuple(made.get(n, TERMS[n])() for n in names)


def _block(x0: float, width: float, height: float, dx: float, y0: float = 0.0) -> tuple[np.ndarray, float, float]:
    """Particles filling [x0, x0+width] x [y0, y0+height] on a lattice close to dx.

    Returns (x [n, 2], spacing along x, spacing along y): the spacings are adjusted so that
    whole cells fill the block exactly.
    """
    nx, ny = max(1, round(width / dx)), max(1, round(height / dx))
    hx, hy = width / nx, height / ny
    gx, gy = np.meshgrid(x0 + (np.arange(nx) + 0.5) * hx, y0 + (np.arange(ny) + 0.5) * hy, indexing="ij")
    return np.stack([gx.ravel(), gy.ravel()], axis=1), hx, hy


def _numerics(cfg: Config):
    """(dtype, kernel, ε (m), support radius (m)) of a configuration; checks the CFL."""
    kernel = KERNELS[cfg.kernel]()
    if cfg.cfl > kernel.stable_cfl and not cfg.allow_unstable_cfl:
        raise ConfigError(
            f"config key 'cfl' = {cfg.cfl}: allowed (0, {kernel.stable_cfl}] with kernel {cfg.kernel!r} "
            "(stable limit of RK4)"
        )
    dtype = jnp.float64 if cfg.dtype == "float64" else jnp.float32
    eps = cfg.eps_over_dx * cfg.dx
    return dtype, kernel, eps, kernel.support * eps


def read_stroke_file(path: str, column: str = "x") -> tuple[np.ndarray, np.ndarray]:
    """A paddle signal from a CSV file with a header and columns ``t`` (s) and ``column`` (m)
    (``data:NAME`` names a file of the package's reference data, :mod:`jsph.data`)."""
    what = f"config key 'stroke_file' = {path!r}"
    if path.startswith("data:"):
        from jsph import data

        try:
            path = str(data.path(path[len("data:") :]))
        except FileNotFoundError as e:
            raise ConfigError(f"{what}: {e}") from None
    t, x = read_csv_columns(path, ("t", column), what)
    if len(t) < 2 or not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
        raise ConfigError(f"{what}: needs at least two finite samples")
    if not np.all(np.diff(t) > 0):
        raise ConfigError(f"{what}: times must be strictly increasing")
    return t, x


def _check_soliton(cfg: Config) -> None:
    if cfg.a / cfg.h > SOLITARY_LIMIT:
        raise ConfigError(
            f"config key 'a' = {cfg.a}: a/h = {cfg.a / cfg.h:.3g} is above the solitary-wave limit "
            f"{SOLITARY_LIMIT}; allowed (0, {SOLITARY_LIMIT * cfg.h:.4g}] m for h = {cfg.h} m"
        )


def _wave_maker(cfg: Config, kind: str, depth: float):
    """(stroke(t, params) -> (x_b, u_b), its traced parameters, stroke range (m)) of the wave
    maker ``kind`` in water ``depth`` (m) deep."""
    g = cfg.g
    if kind == "goring":
        _check_soliton(cfg)
        width = cfg.soliton_width
        front = None
        if width == "exact":
            try:
                front = wm.exact_front(cfg.a, depth)
            except ValueError as err:
                raise ConfigError(f"config key 'a' = {cfg.a}: {err}") from None

        def goring(t, params):
            return wm.solitary_stroke(t, params["a"], params["h"], g, width=width, front=front)

        return goring, {"a": cfg.a, "h": depth}, (0.0, wm.solitary_stroke_length(cfg.a, depth, g, width))
    if kind == "regular":
        ramp = cfg.ramp_periods

        def regular(t, params):
            return wm.regular_stroke(t, params["a"], params["f"], ramp)

        return regular, {"a": cfg.a, "f": cfg.f}, (-cfg.a, cfg.a)
    if cfg.stroke_file is None:
        raise ConfigError("config key 'stroke_file': a series wave maker needs a CSV file with columns t, x")
    return _series_stroke(cfg.stroke_file, cfg.stroke_column, cfg.stroke_t0, cfg.stroke_gain)


def _series_stroke(path: str, column: str, t0: Optional[float], gain: float = 1.0):
    """The wave maker of a measured stroke: column ``column`` (m) of the CSV ``path`` against
    its ``t`` (s), from ``t0`` on (s; None: its first time), its displacement and velocity
    times the traced parameter ``gain`` (what a calibration fits: the laboratory paddle's
    stroke as the flume's water felt it); as :func:`_wave_maker` returns it."""
    t_s, x_s = read_stroke_file(path, column)
    t0 = t_s[0] if t0 is None else t0
    series = wm.series_stroke(t_s - t0, x_s)
    x_rel = x_s - x_s[0]

    def measured(t, params):
        x, u = series(t)
        return params["gain"] * x, params["gain"] * u

    return measured, {"gain": gain}, (min(0.0, gain * float(x_rel.min())), max(0.0, gain * float(x_rel.max())))


# ---------------------------------------------------------------------------------------
# Evaluating the file against a configuration


def _derive(sc: Scene, cfg: dict) -> dict:
    """``cfg`` with the defaults the file gives as formulas filled in (where not set)."""
    schema = sc.schema()
    todo = [k for k in sc.derived if cfg.get(k) is None]
    for _ in range(len(todo) + 1):
        left = []
        for k in todo:
            if any(cfg.get(n) is None for n in expressions.names(sc.derived[k])):
                left.append(k)
                continue
            cfg[k] = schema[k].check(expressions.evaluate(sc.derived[k], cfg, f"[parameters.{k}] default"))
        todo = left
    if todo:
        raise ConfigError(f"scene {sc.name!r}: the defaults of {todo} refer to each other or to keys with no value")
    return cfg


def _key_of(formula: Any) -> Optional[str]:
    """The key a formula is, if it is a single name."""
    names = expressions.names(formula)
    return next(iter(names)) if isinstance(formula, str) and names == {formula.strip()} else None


def _value(formula: Any, cfg: Config, where: str) -> float:
    v = expressions.evaluate(formula, cfg, where)
    if not isinstance(v, float):
        raise ConfigError(f"{where} = {formula!r}: allowed a number")
    return v


def _optional(formula: Any, cfg: Config, where: str) -> Optional[float]:
    """``formula``'s value, or None where it names a key whose value is None (not given)."""
    if isinstance(formula, str) and formula in cfg and cfg[formula] is None:
        return None
    return _value(formula, cfg, where)


def _wall_vertices(sc: Scene, cfg: Config) -> list[tuple[str, list[tuple[float, float]]]]:
    out = []
    for k, w in enumerate(sc.walls):
        name = w["name"]
        if "profile" in w:
            what = f"scene {sc.name!r}: wall {name!r}: profile = {w['profile']!r}"
            xs, ys = read_csv_columns(w["profile"], ("x", "y"), what)
            if len(xs) < 2:
                raise ConfigError(f"{what}: needs at least two rows")
            pts = list(zip(map(float, xs), map(float, ys)))
        else:
            pts = [
                (
                    _value(p[0], cfg, f"walls[{k}] ({name}) points[{i}][0]"),
                    _value(p[1], cfg, f"walls[{k}] ({name}) points[{i}][1]"),
                )
                for i, p in enumerate(w["points"])
            ]
        for i, (a, b) in enumerate(zip(pts, pts[1:])):
            if a == b:
                raise ConfigError(f"scene {sc.name!r}: wall {name!r}: points {i} and {i + 1} coincide at {a}")
        out.append((name, pts))
    try:
        _check_walls(sc.name, out)
    except ConfigError as e:
        keys = sorted({k for w in sc.walls for p in w.get("points", []) for c in p for k in expressions.names(c)})
        raise ConfigError(
            f"{e}" + (f" (the walls' points come from the keys {', '.join(map(repr, keys))})" if keys else "")
        ) from None
    return out


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _segments_cross(p, q, r, s, tol: float) -> bool:
    """True where segments pq and rs cross or overlap (touching ends excepted)."""
    d1, d2, d3, d4 = _cross(r, s, p), _cross(r, s, q), _cross(p, q, r), _cross(p, q, s)
    if ((d1 > tol and d2 < -tol) or (d1 < -tol and d2 > tol)) and (
        (d3 > tol and d4 < -tol) or (d3 < -tol and d4 > tol)
    ):
        return True
    if abs(d1) <= tol and abs(d2) <= tol:  # collinear: overlapping by more than a point?
        u = np.array(q) - np.array(p)
        t = sorted([np.dot(np.array(r) - p, u), np.dot(np.array(s) - p, u)])
        return min(t[1], np.dot(u, u)) - max(t[0], 0.0) > tol * np.linalg.norm(u)
    return False


def _check_walls(scene: str, walls: list) -> None:
    """Walls that cross or overlap, or a wall that folds back on itself: a one-line error."""
    size = max(1.0, max(abs(c) for _, pts in walls for p in pts for c in p))
    tol = 1e-9 * size * size
    segs = [(name, i, a, b) for name, pts in walls for i, (a, b) in enumerate(zip(pts, pts[1:]))]
    for name, pts in walls:
        for i in range(1, len(pts) - 1):
            u, v = np.subtract(pts[i], pts[i - 1]), np.subtract(pts[i + 1], pts[i])
            turn = math.degrees(abs(math.atan2(u[0] * v[1] - u[1] * v[0], float(np.dot(u, v)))))
            if turn > MAX_TURN_DEG:
                raise ConfigError(
                    f"scene {scene!r}: wall {name!r} folds back at point {i} {tuple(pts[i])} (turns {turn:.0f}°, "
                    f"allowed at most {MAX_TURN_DEG:.0f}°)"
                )
    for k, (na, ia, a0, a1) in enumerate(segs):
        for nb, ib, b0, b1 in segs[k + 1 :]:
            if na == nb and abs(ia - ib) == 1:
                continue
            if _segments_cross(a0, a1, b0, b1, tol):
                what = f"wall {na!r} segment {ia}" + (
                    f" and segment {ib}" if na == nb else f" and wall {nb!r} segment {ib}"
                )
                raise ConfigError(f"scene {scene!r}: {what} cross or overlap")


def _vertical(pts: list) -> bool:
    return len(pts) == 2 and abs(pts[0][0] - pts[1][0]) <= 1e-12 * max(1.0, abs(pts[0][0]))


def bed_at(walls: tuple, x: float, below: float) -> Optional[float]:
    """The highest point under ``x`` (m) of the walls' upward-facing segments that lies at or
    below ``below`` (m): the bed a gauge stands on."""
    best = None
    for w in walls:
        for (x0, y0), (x1, y1) in zip(w.vertices, w.vertices[1:]):
            if x1 > x0 and x0 <= x <= x1:  # walked left to right: the fluid above it
                y = y0 + (y1 - y0) * (x - x0) / (x1 - x0)
                if y <= below + 1e-12 and (best is None or y > best):
                    best = y
    return best


def _column_rows(depth: float, dx: float) -> np.ndarray:
    """Row heights (m) of a column ``depth`` (m) deep: δx from the bed up, and what is left of
    the depth over whole rows shared equally by the top :data:`TOP_ROWS` rows (all but the
    lowest in a column of fewer than five rows), none taller than δx: between 3δx/4 and δx
    five rows deep and more, between δx/2 and δx two to four rows deep; a depth less than
    :data:`WHOLE_ROW_TOLERANCE` δx over whole rows (round-off) is whole rows. A column less
    than 1.5 δx deep is one cell."""
    if depth < 1.5 * dx:
        return np.array([depth])
    n = math.ceil(depth / dx - WHOLE_ROW_TOLERANCE)
    k = min(TOP_ROWS, n - 1)
    top = (depth - (n - k) * dx) / k
    return np.append(np.full(n - k, dx), np.full(k, top))


def _columns(walls: tuple, x0: float, x1: float, level: float, dx: float, keep_from: float | None = None):
    """Particles filling [x0, x1] below ``level`` (m) column by column, each column from the
    bed under it up: its rows δx apart from half a cell above the bed, what is left of the
    depth over whole rows shared by the top rows (:func:`_column_rows`). A single top cell
    taking what is left (up to 3δx/2 tall) buckled under a passing crest: at 9.36 rows over
    the depth a soliton a/h = 0.25 kept 0.62 of its crest at 3.5 m against 0.95 with whole
    rows (`benchmarks/crest_decay.py --fill columns`, δ-SPH; 0.94 shared by four rows). Over
    a sloping bed the lowest particle sits half a cell above it everywhere (a horizontal
    lattice cut by the bed leaves gaps of up to 1.4 δx there), and where the number of rows
    changes from one column to the next only the top rows are out of line, where the pressure
    is small: a column of rows spaced evenly over its depth shifts every row there, and the
    pressure force across that seam kept 3 % of ρ0 g H and 0.03 √(gH) of motion in still water over the composite bed.
    A nested window keeps the whole flume's columns from its start ``keep_from`` on (m).
    Returns (x [n, 2], column spacing (m), row spacings [n] (m), columns (x, bed, half
    width, the lowest particle's height above the bed) (m) for their ghosts)."""
    nx = max(1, round((x1 - x0) / dx))
    hx = (x1 - x0) / nx
    pts, rows, columns = [], [], []
    for i in range(nx):
        x = x0 + (i + 0.5) * hx
        if keep_from is not None and x < keep_from:
            continue
        bed = bed_at(walls, x, level)
        if bed is None or bed >= level:
            continue
        hy = _column_rows(level - bed, dx)
        n = len(hy)
        pts.append(np.stack([np.full(n, x), bed + np.cumsum(hy) - hy / 2], axis=1))
        rows.append(hy)
        columns.append((x, bed, hx / 2, float(hy[0]) / 2))
    return np.concatenate(pts), hx, np.concatenate(rows), columns


def _column_ghosts(walls: tuple, patch, columns: list, depth: float, dx: float):
    """The fixed walls' ghost ``patch`` (points, owners) with the lattice points under the bed
    of each fluid column (within ``depth`` (m) below it) replaced by that column continued
    downwards: ghosts at bed - e - k ``dx``, the first the mirror image through the bed of
    the column's lowest particle (e above it), the rest its rows' δx apart, so that fluid
    and ghosts leave no gap at a sloping bed."""
    pts, owner = patch
    x = np.array([c[0] for c in columns])
    bed = np.array([c[1] for c in columns])
    half = np.array([c[2] for c in columns])
    k = np.argmin(np.abs(pts[:, 0:1] - x[None, :]), axis=1)
    under = (np.abs(pts[:, 0] - x[k]) <= half[k]) & (pts[:, 1] < bed[k]) & (pts[:, 1] >= bed[k] - depth)
    extra = []
    for xc, b, _, lowest in columns:
        ys = b - lowest - np.arange(int(depth / dx) + 1) * dx
        extra.append(np.stack([np.full(len(ys), xc), ys], axis=1))
    extra = np.concatenate(extra)
    proj, outside = wl.host_nearest(walls, extra, tuple(i for i, w in enumerate(walls) if w.motion is None))
    extra = extra[outside & (np.linalg.norm(proj - extra, axis=1) <= depth)]
    keep = pts[~under]
    return np.concatenate([keep, extra]), np.full(len(keep) + len(extra), wl.fixed_owner(walls), np.int32)


def _inside_polygon(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """[n] True for points ``pts`` [n, 2] inside the polygon ``poly`` [m, 2] (even-odd rule)."""
    inside = np.zeros(len(pts), bool)
    x, y = pts[:, 0], pts[:, 1]
    for (x0, y0), (x1, y1) in zip(poly, np.roll(poly, -1, axis=0)):
        crosses = (y0 > y) != (y1 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            at = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        inside ^= crosses & (x < at)
    return inside


def _fluid(
    sc: Scene, cfg: Config, walls: tuple, extent: tuple, flume_xmin: float | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list]:
    """The fluid at rest: (positions [N, 2], each particle's cell area [N] (m²), its region's
    still-water level [N] (m), per region (level, bounding box, key naming its depth)).

    A nested window (``flume_xmin``: the whole flume's least x, m) fills its water on the
    whole flume's lattice or columns and keeps what lies past its start, so at one δx it
    starts from the very particles the whole flume has there; its box is the whole flume's,
    so its ghost lattice is too."""
    dx = cfg.dx
    (xmin, ymin), (xmax, _) = extent
    xs, areas, levels, regions = [], [], [], []
    for k, region in enumerate(sc.fluid):
        where = f"fluid[{k}]"
        columns = None
        if "below" in region:
            level = _value(region["below"], cfg, f"{where} below")
            x0, x1 = (xmin if flume_xmin is None else flume_xmin, xmax)
            if "x" in region:
                x0, x1 = (_value(v, cfg, f"{where} x[{i}]") for i, v in enumerate(region["x"]))
            start = x0  # where the whole flume's water starts: its lattice's origin
            keep = None
            if flume_xmin is not None and x0 < xmin:  # a nested window: the fluid from its start on
                x0 = keep = xmin
            y0 = ymin
            key = _key_of(region["below"])
            if not (xmin - 1e-9 <= x0 < x1 <= xmax + 1e-9):
                raise ConfigError(
                    f"scene {sc.name!r}: {where} x = [{x0}, {x1}] m lies outside the walls [{xmin}, {xmax}] m"
                )
            if region.get("fill", "lattice") == "columns":
                pts, hx, hy, columns = _columns(walls, start, x1, level, dx, keep_from=keep)
            else:
                pts, hx, hy = _block(start, x1 - start, level - y0, dx, y0)
                pts = pts if keep is None else pts[pts[:, 0] > keep]
            box = ((start, y0), (x1, level))
            depth = level - y0
        else:
            shape = region.get("box") or region["polygon"]
            poly = np.array([[_value(c, cfg, f"{where} point[{i}]") for c in p] for i, p in enumerate(shape)])
            if "box" in region:
                if poly.shape != (2, 2) or np.any(poly[1] <= poly[0]):
                    raise ConfigError(f"scene {sc.name!r}: {where} box = [[x0, y0], [x1, y1]] with x1 > x0, y1 > y0")
                lo, hi = poly[0], poly[1]
                key = _key_of(region["box"][1][int(np.argmin(hi - lo))])
            else:
                lo, hi = poly.min(axis=0), poly.max(axis=0)
                key = None
            pts, hx, hy = _block(float(lo[0]), float(hi[0] - lo[0]), float(hi[1] - lo[1]), dx, float(lo[1]))
            if "polygon" in region:
                pts = pts[_inside_polygon(pts, poly)]
            level = float(hi[1])
            box = (tuple(lo), tuple(hi))
            depth = float(min(hi - lo))
            corners = poly if "polygon" in region else np.array([lo, hi, [lo[0], hi[1]], [hi[0], lo[1]]])
            _, outside = wl.host_nearest(walls, corners)
            outside = outside | (corners[:, 0] < xmin - 1e-9) | (corners[:, 0] > xmax + 1e-9)
            if np.any(outside):
                raise ConfigError(f"scene {sc.name!r}: {where} reaches outside the walls or into one")
        if depth / dx < MIN_PARTICLES_OVER_DEPTH:
            named = f"'{key}' = {depth:g} m" if key else f"{where}'s depth {depth:g} m"
            raise ConfigError(
                f"config key 'dx' = {dx}: needs at least {MIN_PARTICLES_OVER_DEPTH} particles over "
                f"{named}, so dx <= {depth / MIN_PARTICLES_OVER_DEPTH:g} m"
            )
        proj, outside = wl.host_nearest(walls, pts)
        keep = ~outside & (np.linalg.norm(proj - pts, axis=1) >= MIN_WALL_DISTANCE * dx)
        area = np.broadcast_to(hx * hy, (len(pts),))[keep]
        pts = pts[keep]
        if len(pts) == 0:
            raise ConfigError(f"scene {sc.name!r}: {where} holds no particle inside the walls")
        xs.append(pts)
        areas.append(area)
        levels.append(np.full(len(pts), level))
        regions.append((level, box, key, columns))
    return np.concatenate(xs), np.concatenate(areas), np.concatenate(levels), regions


def _lattice(sc: Scene, cfg: Config, regions: list) -> tuple[tuple[float, float], tuple[float, float]]:
    """(origin (m), spacing (s_x, s_y) (m)) of the ghost lattice: whole cells of about δx
    over the ``lattice`` ranges of [domain], by default the first fluid region's box."""
    dx = cfg.dx
    spec = sc.domain.get("lattice")
    if spec is None:
        (x0, y0), (x1, y1) = regions[0][1]
    else:
        x0, x1 = (_value(v, cfg, f"[domain] lattice x[{i}]") for i, v in enumerate(spec["x"]))
        y0, y1 = (_value(v, cfg, f"[domain] lattice y[{i}]") for i, v in enumerate(spec["y"]))
    sx = (x1 - x0) / max(1, round((x1 - x0) / dx))
    sy = (y1 - y0) / max(1, round((y1 - y0) / dx))
    return (x0, y0), (sx, sy)


def _warn_off_lattice(walls: tuple, origin, spacing) -> None:
    """Logs a warning for a fixed vertical or horizontal wall segment that lies between the
    lines of the ghost lattice: its ghosts then mirror onto points between the fluid's
    particles, half wet, and the fluid next to it is not held at rest (a bar face 1/3 cell
    off its line let still water reach 0.1 √(gh) in 1 s, against 0.006 on the line)."""
    for w in walls:
        if w.motion is not None:
            continue
        for (x0, y0), (x1, y1) in zip(w.vertices, w.vertices[1:]):
            for axis, a, b in ((0, x0, x1), (1, y0, y1)):
                if a != b:
                    continue
                cells = (a - origin[axis]) / spacing[axis]
                if abs(cells - round(cells)) > 0.1:
                    name = "xy"[axis]
                    lines = [
                        origin[axis] + math.floor(cells) * spacing[axis],
                        origin[axis] + math.ceil(cells) * spacing[axis],
                    ]
                    log.warning(
                        "wall %r: the segment at %s = %g m lies between the lattice lines %s = %.6g and %.6g m: "
                        "its ghosts do not mirror the fluid; move it onto one",
                        w.name,
                        name,
                        a,
                        name,
                        *lines,
                    )


def _observers(
    sc: Scene, cfg: Config, walls: tuple, level: float, extent: tuple, ghost_top: float, dt: float, reach: float
):
    """The :class:`jsph.observables.Observers` of the scene's [gauges], [probes], [runup] and
    [load]; a probe window in s becomes a number of steps of ``dt`` (s); ``reach`` (m) is the
    kernel's support, within which of a wall the probes' sums look for particles."""
    if not sc.observables and not cfg.reaction:
        return None
    names = [w.name for w in walls]
    (xmin, _), (xmax, _) = extent

    gauges = []
    if sc.gauges is not None:
        xg = expressions.evaluate(sc.gauges.get("x", "gauges"), cfg, "[gauges] x")
        for k, x in enumerate([xg] if isinstance(xg, float) else xg):
            if not xmin < x < xmax:
                raise ConfigError(
                    f"config key 'gauges': gauge at x = {x} m is outside the flume; allowed ({xmin:g}, {xmax:g}) m"
                )
            bed = bed_at(walls, x, level)
            gauges.append(Gauge(f"G{k + 1}", float(x), 0.0 if bed is None else float(bed)))
    probe_wall = None
    probes, wall_line, average = (), None, 1
    foot = 0.0
    if sc.probes is not None:
        probe_wall = names.index(sc.probes["wall"])
        if len(walls[probe_wall].vertices) != 2:
            raise ConfigError(f"scene {sc.name!r}: [probes] wall {names[probe_wall]!r} is not a straight wall")
    wall_segment = None
    if sc.load is not None:
        probe_wall = k = names.index(sc.load["wall"])  # the probes' wall too (the scene file's check)
        wall_segment = _load_segment(sc, walls[k], ghost_top)
    if probe_wall is not None:
        (_, y0), (_, y1) = walls[probe_wall].vertices
        foot, top = min(y0, y1), min(max(y0, y1), ghost_top)
        if sc.probes is not None:
            size = _value(sc.probes.get("size", "probe_size"), cfg, "[probes] size")
            probes = _probes_on(sc, cfg, walls[probe_wall], ghost_top, size)
            average = int(expressions.evaluate(sc.probes.get("average", 1), cfg, "[probes] average"))
            window = _optional(sc.probes.get("window", "probe_window"), cfg, "[probes] window")
            if window is not None:
                average = max(1, int(round(window / dt)))
        if sc.load is not None:
            wall_line = (foot, top) if wall_segment is None else (wall_segment[0][1], wall_segment[1][1])
    runup_wall, runup_bed, runup_segment = None, 0.0, None
    if sc.runup is not None:
        runup_wall = names.index(sc.runup["wall"])
        ends = [tuple(map(float, p)) for p in walls[runup_wall].vertices]
        if len(ends) != 2 or ends[0][1] == ends[1][1]:
            raise ConfigError(
                f"scene {sc.name!r}: [runup] wall {names[runup_wall]!r} is not a straight wall that rises "
                "(allowed a vertical or a sloping segment)"
            )
        runup_bed = min(y for _, y in ends)
        if not _vertical(ends):
            if walls[runup_wall].motion is not None:
                raise ConfigError(
                    f"scene {sc.name!r}: [runup] wall {names[runup_wall]!r}: a sloping wall must be at rest"
                )
            runup_segment = (ends[0], ends[1])
    mirrors = tuple(k for k, w in enumerate(walls) if _vertical(list(w.vertices)))
    asked = [w.strip() for w in (cfg.reaction or "").split(",") if w.strip()]
    for w in asked:
        if w not in names:
            raise ConfigError(f"config key 'reaction': no wall {w!r}; allowed walls {', '.join(names)}")
    listed = list(sc.reaction["walls"]) if sc.reaction is not None else []
    reaction = tuple(names.index(w) for w in dict.fromkeys(listed + asked))
    return Observers(
        h=level,
        dx=cfg.dx,
        gauges=tuple(gauges),
        mirror_walls=mirrors,
        runup_wall=runup_wall,
        runup_bed=float(runup_bed),
        runup_segment=runup_segment,
        probes=probes,
        probe_wall=probe_wall,
        probe_origin=tuple(walls[probe_wall].point) if probe_wall is not None else (0.0, 0.0),
        wall_line=wall_line,
        wall_segment=wall_segment,
        wall_normal=_into(walls[probe_wall]) if probe_wall is not None else (0.0, 0.0),
        probe_average=average,
        wall_names=tuple(names),
        reach=reach,
        reaction_walls=reaction,
        probe_wall_ends=_ends(walls[probe_wall]) if probes else None,
    )


def _ends(w) -> tuple[tuple[float, float], tuple[float, float]]:
    """The two ends (m, at rest) of the straight wall ``w``."""
    (xa, ya), (xb, yb) = w.vertices
    return ((float(xa), float(ya)), (float(xb), float(yb)))


def _load_segment(sc: Scene, w, ghost_top: float):
    """The line the [load] of the straight wall ``w`` is read along: None for a vertical wall
    (read from its foot up at its current x: it may move); for a sloping or level wall at
    rest, its ends ((x, y), (x, y)) (m) from the lower end (the foot; a level wall's first
    vertex) up to where the wall's ghosts end, ``ghost_top`` (m)."""
    ends = [tuple(map(float, p)) for p in w.vertices]
    if len(ends) != 2:
        raise ConfigError(
            f"scene {sc.name!r}: [load] wall {w.name!r} is not a straight wall (allowed a wall of two vertices)"
        )
    if _vertical(ends):
        return None
    if w.motion is not None:
        raise ConfigError(f"scene {sc.name!r}: [load] wall {w.name!r}: a sloping or level wall must be at rest")
    (xa, ya), (xb, yb) = sorted(ends, key=lambda v: v[1]) if ends[0][1] != ends[1][1] else ends
    if ya >= ghost_top:
        raise ConfigError(
            f"scene {sc.name!r}: [load] wall {w.name!r} lies above y = {ghost_top:g} m, where the walls' ghosts end"
        )
    if yb > ghost_top:  # cut where the ghosts end
        f = (ghost_top - ya) / (yb - ya)
        xb, yb = xa + f * (xb - xa), ghost_top
    return ((xa, ya), (xb, yb))


def _into(w) -> tuple[float, float]:
    """The unit normal of the straight wall ``w`` from its fluid side into it (the direction
    of the load the fluid's pressure puts on it; the fluid lies to the left of its vertices'
    order)."""
    (x0, y0), (x1, y1) = w.vertices[:2]
    d = math.hypot(x1 - x0, y1 - y0)
    return (float((y1 - y0) / d) + 0.0, float(-(x1 - x0) / d) + 0.0)


def _probes_on(sc: Scene, cfg: Config, w, ghost_top: float, size: float) -> tuple:
    """The [probes] of a straight wall ``w``: at ``heights`` above its foot (its lower end;
    default: the key ``probes``) or at distances ``along`` it from its first vertex, each
    below ``ghost_top`` (m), where the wall's ghosts end; each sensor ``size`` m across, its
    face along the wall."""
    (x0, y0), (x1, y1) = w.vertices
    length = math.hypot(x1 - x0, y1 - y0)
    along = "along" in sc.probes
    if along and "heights" in sc.probes:
        raise ConfigError(f"scene {sc.name!r}: [probes] takes heights or along, not both")
    if along:
        values = expressions.evaluate(sc.probes["along"], cfg, "[probes] along")
        start, tangent = (x0, y0), ((x1 - x0) / length, (y1 - y0) / length)
    else:
        if y0 == y1:
            raise ConfigError(f"scene {sc.name!r}: [probes] on the level wall {w.name!r} need along, not heights")
        values = expressions.evaluate(sc.probes.get("heights", "probes"), cfg, "[probes] heights")
        (xa, ya), (xb, yb) = sorted(w.vertices, key=lambda v: v[1])  # from the foot up
        start, tangent = (xa, ya), ((xb - xa) / length, (yb - ya) / length)
    values = [values] if isinstance(values, float) else values
    out = []
    for k, v in enumerate(values):
        if along:
            d, ok = v, 0.0 <= v <= length and y0 + v * tangent[1] <= ghost_top + 1e-12
            where = f"along = {v:g} m is off the wall; allowed [0, {length:.4g}] m along it, below y = {ghost_top:g} m"
        else:
            top = min(max(y0, y1), ghost_top) - start[1]
            d, ok = v / tangent[1], 0.0 <= v <= top
            where = f"probe {v:g} m above the bed is off the wall; allowed [0, {top:.4g}] m"
        if not ok:
            raise ConfigError(f"config key '{'along' if along else 'probes'}': {where}")
        out.append(Probe(f"P{k + 1}", start[0] + d * tangent[0], start[1] + d * tangent[1], size, tangent))
    return tuple(out)


def _clip(pts: list, x_c: float) -> list:
    """The part x >= ``x_c`` of the polyline ``pts`` (one piece; [] when none is left)."""

    def cut(p, q):  # where segment pq crosses x = x_c
        return (x_c, p[1] + (q[1] - p[1]) * (x_c - p[0]) / (q[0] - p[0]))

    out = []
    for a, b in zip(pts, pts[1:]):
        if max(a[0], b[0]) <= x_c:
            continue
        seg = [a if a[0] >= x_c else cut(a, b), b if b[0] >= x_c else cut(a, b)]
        if out and out[-1] != seg[0]:
            raise ConfigError(f"config key 'window_start' = {x_c}: a wall crosses x = {x_c} m more than once")
        out = out + seg[1:] if out else seg
    return out


def _windowed(shapes: list, piston: int, x_c: float) -> list:
    """The walls of a nested window from ``x_c`` (m) on: every wall but the piston cut at x_c
    (one wholly before it dropped), the piston moved to x_c, from its top down to the bed there."""
    (px, top), _ = shapes[piston][1]
    hi = max(x for _, pts in shapes for x, _ in pts)
    if not (px < x_c < hi):
        raise ConfigError(
            f"config key 'window_start' = {x_c}: allowed between the piston at x = {px:g} m and the far end {hi:g} m"
        )
    out = []
    for k, (name, pts) in enumerate(shapes):
        if k == piston:
            continue
        clipped = _clip(pts, x_c)
        if len(clipped) >= 2:
            out.append((name, clipped))
    beds = [pts[0][1] for _, pts in out if pts[0][0] == x_c] + [pts[-1][1] for _, pts in out if pts[-1][0] == x_c]
    if not beds:
        raise ConfigError(f"config key 'window_start' = {x_c}: no bed crosses x = {x_c} m")
    out.insert(piston, (shapes[piston][0], [(x_c, top), (x_c, min(beds))]))
    return out


def _assemble(sc: Scene, cfg: Config) -> Setup:
    dtype, kernel, eps, support = _numerics(cfg)
    dx = cfg.dx
    shapes = _wall_vertices(sc, cfg)
    window = cfg.get("window_start")  # only a flume with a wave maker has the key
    if window is not None:
        if cfg.window_stroke is None:
            raise ConfigError(
                "config key 'window_stroke': a window (window_start) needs its piston's CSV t, x "
                "(jsph run ... --coarse FILE.h5 writes it from a coarser run)"
            )
        piston_name = sc.wave_maker["wall"]
        floor = min(p[1] for _, pts in shapes for p in pts)  # the whole flume's: its fluid lattice
        flume_xmin = min(p[0] for _, pts in shapes for p in pts)
        shapes = _windowed(shapes, [n for n, _ in shapes].index(piston_name), window)
    names = [n for n, _ in shapes]
    top = _value(sc.domain.get("top", max(p[1] for _, pts in shapes for p in pts)), cfg, "[domain] top")
    ghost_top = min(top, _value(sc.domain.get("ghost_top", top), cfg, "[domain] ghost_top"))

    # the wave maker's piston: a straight vertical wall moving along x
    motion, wall_params, stroke_range, piston = None, None, (0.0, 0.0), None
    level0 = None
    if sc.wave_maker is not None:
        piston = names.index(sc.wave_maker["wall"])
        if not _vertical(shapes[piston][1]):
            raise ConfigError(f"scene {sc.name!r}: [wave_maker] wall {names[piston]!r} is not a straight vertical wall")
        depth = _value(sc.wave_maker.get("depth", "h"), cfg, "[wave_maker] depth")
        if window is None:
            stroke, wall_params, stroke_range = _wave_maker(cfg, sc.wave_maker["kind"], depth)
        else:  # the window's piston replays the coarser run's flux at window_start
            stroke, wall_params, stroke_range = _series_stroke(cfg.window_stroke, "x", cfg.window_t0 or 0.0)

        def motion(t, params):
            x_b, u_b = stroke(t, params)
            zero = jnp.zeros_like(x_b)
            return jnp.stack([x_b, zero]), jnp.stack([u_b, zero])

    walls = tuple(wl.wall(n, pts, motion if k == piston else None) for k, (n, pts) in enumerate(shapes))
    xs = [p[0] for _, pts in shapes for p in pts]
    ys = [p[1] for _, pts in shapes for p in pts]
    extent = ((min(xs), min(ys)), (max(xs), max(ys)))
    # a window fills its fluid on the whole flume's lattice: the particles the whole flume has there
    if window is None:
        water, areas, levels, regions = _fluid(sc, cfg, walls, extent)
    else:
        water, areas, levels, regions = _fluid(sc, cfg, walls, (extent[0][:1] + (floor,), extent[1]), flume_xmin)
    level0 = regions[0][0]
    for level, *_ in regions:
        if top <= level:
            key = _key_of(sc.domain.get("top")) or "[domain] top"
            raise ConfigError(f"config key '{key}' = {top}: allowed float > the still-water level {level:g} m")
    if piston is not None:
        wx = shapes[piston][1][0][0]
        room = (extent[1][0] - extent[0][0]) * 0.5
        if stroke_range[1] > room:
            raise ConfigError(
                f"config key 'length' = {extent[1][0] - extent[0][0]:g}: the piston's stroke {stroke_range[1]:.3g} m "
                "needs length > 2 stroke"
            )
        lo_x = min(extent[0][0], wx + stroke_range[0])
    else:
        lo_x = extent[0][0]
    margin = support + dx
    lower = (lo_x - margin, extent[0][1] - margin)
    upper = (extent[1][0] + margin, top)
    origin, spacing = _lattice(sc, cfg, regions)
    if window is not None:  # the window's piston on a line of the whole flume's lattice
        # a few µm at most: a start written to 9 digits at 10 m is up to 10⁻⁸ m off the line
        cells = (window - origin[0]) / spacing[0]
        if abs(cells - round(cells)) > LATTICE_TOLERANCE:
            raise ConfigError(
                f"config key 'window_start' = {window}: allowed a whole number of the whole flume's "
                f"lattice spacing {spacing[0]:.12g} m (about dx) from x = {origin[0]:g} m "
                f"(e.g. {origin[0] + round(cells) * spacing[0]:.12g})"
            )
    _warn_off_lattice(walls, origin, spacing)
    patches = wl.ghost_lattice(walls, spacing, support, lower, (upper[0], ghost_top), origin)
    columns = [c for r in regions if r[3] is not None for c in r[3]]
    if columns:
        patches[0] = _column_ghosts(walls, patches[0], columns, support, dx)
    wall_set = wl.make_wall_set(walls, patches, math.sqrt(spacing[0] * spacing[1]))

    depth_formula = sc.domain.get("depth")
    depth = level0 - extent[0][1] if depth_formula is None else _value(depth_formula, cfg, "[domain] depth")
    c0 = cfg.c0_factor * math.sqrt(cfg.g * depth)
    damping = None
    if sc.damping is not None:
        zone = cfg.damping_length
        if zone is None:
            if sc.wave_maker is None or sc.wave_maker["kind"] != "regular":
                raise ConfigError("config key 'damping_length': needs a value (m) without a regular wave maker")
            zone = wm.linear_wavelength(1.0 / cfg.f, cfg.h, cfg.g)
        end = _value(sc.damping.get("end", extent[1][0]), cfg, "[damping] end")
        if zone >= end - extent[0][0]:
            raise ConfigError(
                f"config key 'damping_length' = {zone}: allowed (0, {end - extent[0][0]:g}) m (the flume length)"
            )
        damping = (end, zone)
    dt = float(time_step(cfg.cfl, eps, c0))
    observers = _observers(sc, cfg, walls, level0, extent, ghost_top, dt, support)

    eos = tait.Tait(cfg.rho0, c0, 7.0)
    rho = np.asarray(tait.hydrostatic_density(eos, cfg.g, jnp.asarray(levels - water[:, 1])), dtype=float)
    mass = rho * areas
    spec = NeighbourSpec(
        format=cfg.neighbour_format,
        cutoff=support,
        skin=cfg.skin_over_dx * dx,
        lower=(lower[0] - dx, lower[1] - dx),
        size=(upper[0] - lower[0] + 2 * dx, upper[1] - lower[1] + 2 * dx),
        capacity_multiplier=cfg.capacity_multiplier,
        row_devices=_row_devices(cfg.row_devices),
    )
    model = Model(
        kernel=kernel,
        terms=_terms(cfg),
        walls=wall_set,
        n_fluid=len(water),
        neighbours=spec,
        gravity=True,
        rho_band=(cfg.rho_band_low, cfg.rho_band_high),
        damping=damping,
        observers=observers,
    )
    physics = Physics(
        rho0=jnp.asarray(cfg.rho0, dtype),
        c0=jnp.asarray(c0, dtype),
        gamma=jnp.asarray(7.0, dtype),
        g=jnp.asarray(cfg.g, dtype),
        eps=jnp.asarray(eps, dtype),
        alpha=jnp.asarray(cfg.alpha, dtype),
        delta=jnp.asarray(cfg.delta, dtype),
        level=jnp.asarray(level0, dtype),
        shift=jnp.asarray(cfg.shift, dtype),
        beta=jnp.asarray(cfg.beta, dtype),
    )
    wall_params = jax.tree_util.tree_map(lambda v: jnp.asarray(v, dtype), wall_params)
    params = Params(physics=physics, mass=jnp.asarray(mass, dtype), dt=jnp.asarray(dt, dtype), walls=wall_params)
    state = State(x=jnp.asarray(water, dtype), u=jnp.zeros(water.shape, dtype), rho=jnp.asarray(rho, dtype))
    snapshot_every = cfg.t_end if cfg.snapshot_every is None else cfg.snapshot_every
    return Setup(sc.name, cfg, model, state, params, dx, dt, c0, cfg.t_end, snapshot_every, sc.to_toml())


# The scene files of jsph/scene_files that read, by name (``jsph scenes`` also lists those
# that do not, with their error).
SCENES, BROKEN_SCENES = load_all()


def build(scene: str | Scene, overrides: dict | None = None) -> Setup:
    """Validates ``overrides`` against the scene's schema and builds its :class:`Setup`.

    ``scene``: a name (see ``jsph scenes``), a path to a scene file, or a :class:`Scene`.
    """
    sc = load(scene)
    schema = sc.schema()
    return _assemble(sc, freeze(schema, _derive(sc, validate(schema, dict(overrides or {})))))


def describe(scene: str | Scene, overrides: dict | None = None) -> list[str]:
    """What the scene builds, in words, with the particle count at its default δx (or the
    ``overrides``'): the lines ``jsph scenes NAME`` prints."""
    sc = load(scene)
    lines = [f"{sc.name}: {sc.description}"] + ["  " + line for line in sc.summary()]
    s = build(sc, overrides)
    lines.append(
        f"  at dx = {s.dx:g} m: {s.model.n_fluid} particles, {s.model.n_ghosts} ghosts, c0 = {s.c0:.4g} m/s, "
        f"dt = {s.dt:.3g} s"
    )
    return lines
