"""Scene files: a tank or flume described as data (TOML), the single source of what is built.

A scene file names its parameters, its walls (polylines, fluid on their left), its fluid,
its terms with their coefficients, its wave maker and its observables; numbers may be
formulas of the parameters (:mod:`jsph.expressions`), so ``--set length=6`` moves every
wall that refers to ``length``. The shipped scenes are files in ``jsph/scene_files``; a
``.toml`` dropped there is listed by ``jsph scenes``, and any path to one runs with
``jsph run``. ``docs/scenes.md`` describes the format with an example.

::

    name = "soliton"
    description = "a Goring solitary wave down a flat flume"

    [parameters.length]                       # the scene's own keys (--set length=6)
    default = 5.0
    unit = "m"
    doc = "flume length"
    min = 0.0

    [defaults]                                # defaults of the keys every scene has
    dx = 0.01

    [terms.continuity]
    [terms.rusanov]
    [terms.pressure]
    [terms.gravity]

    [[walls]]
    name = "piston"
    points = [[0, "3 * h"], [0, 0]]           # walk the fluid's boundary anticlockwise
    [[walls]]
    name = "bottom"
    points = [[0, 0], ["length", 0]]          # or profile = "bed.csv" (columns x, y)

    [[fluid]]
    below = "h"                               # still water below h (or box = [[x0, y0], [x1, y1]])

    [wave_maker]
    kind = "goring"
    wall = "piston"

    [gauges]                                  # observables: gauges, probes, runup, load, reaction
    x = "gauges"

    [calibrate]                               # optional: what jsph calibrate fits by default
    fit = ["a", "h"]
    bounds = { h = [0.08, 0.12] }

The older form (``geometry = "tank" | "dam-break" | "flume"`` with ``terms``/``walls`` lists)
is still read: :func:`legacy_to_data` turns it into this one.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

from jsph import expressions
from jsph import wavemaker as wm
from jsph.config import ConfigError, Param
from jsph.kernels import KERNELS
from jsph.terms import TERMS

# Largest CFL = δt c0/ε at which RK4 with the truncated Gaussian kernel stays stable,
# found by the sweep in ``benchmarks/cfl_sweep.py``: stable at 1.3 and unstable from 1.4 on
# in both the still-water tank and the dam break; 1.2 keeps a margin. Re-measured with the
# C² kernel by ``jsph validate cfl``: dam break δx = 0.05 m stable at 1.3, unstable at 1.4;
# δx = 0.1 m stable at 1.4, unstable at 1.6. With the Wendland kernel the dam break at
# δx = 0.01 m is unstable at 1.2 and stable at 1.0 (ε = 1.33, 1.414 and 1.8 δx alike;
# benchmarks/attempts.md, commit 51a6f44). Each kernel carries its limit (Kernel.stable_cfl).
STABLE_CFL = KERNELS["gaussian"]().stable_cfl

NUMERICS: dict[str, Param] = {
    p.name: p
    for p in [
        Param("dx", "float", None, "m", "particle spacing", lo=0.0, lo_open=True),
        Param("t_end", "float", None, "s", "simulated time", lo=0.0),
        Param(
            "snapshot_every",
            "float",
            None,
            "s",
            "interval between particle snapshots (default: t_end)",
            lo=0.0,
            lo_open=True,
        ),
        Param(
            "snapshot_start",
            "float",
            None,
            "s",
            "time of the first snapshot after the initial one, then every snapshot_every "
            "(default: snapshot_every; e.g. close snapshots about an impact only)",
            lo=0.0,
        ),
        Param(
            "checkpoint_every",
            "float",
            None,
            "s",
            "interval between checkpoints for --resume (default: every snapshot)",
            lo=0.0,
            lo_open=True,
        ),
        Param(
            "cfl",
            "float",
            0.5,
            "-",
            f"time step as CFL = dt c0 / eps, at most {STABLE_CFL} (1.0 with the Wendland kernel)",
            lo=0.0,
            lo_open=True,
        ),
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
        Param(
            "beta",
            "float",
            1.0,
            "-",
            "Rusanov flux coefficient: psi = beta c_ij (rho_j - rho_i - drho_H), 1 in Ferrari et al. (2009)",
            lo=0.0,
            hi=2.0,
        ),
        Param("viscosity", "bool", False, "-", "Monaghan artificial viscosity"),
        Param("alpha", "float", 0.02, "-", "artificial viscosity coefficient", lo=0.0, hi=1.0),
        Param("shifting", "bool", False, "-", "particle shifting (particles move down their concentration gradient)"),
        Param("shift", "float", 2.0, "-", "particle-shifting coefficient A: du = -A eps U_max grad C", lo=0.0, hi=20.0),
        Param(
            "shift_ale",
            "bool",
            False,
            "-",
            "with shifting: move the density and velocity with the shift (drho/dt += du.grad rho, du/dt += du.grad u)",
        ),
        Param(
            "reaction",
            "str",
            "",
            "-",
            "walls whose reaction (force and moment the fluid exerts through their ghosts) is recorded, "
            "comma-separated, beside the scene's [reaction] walls",
        ),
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

SOLITARY_LIMIT = 0.78
DIFFUSION_TERMS = ("rusanov", "rusanov-plain", "delta-sph")
# A term's coefficients in the file ([terms.viscosity] alpha = 0.02) are the defaults of these keys.
TERM_COEFFICIENTS = {
    "viscosity": ("alpha",),
    "delta-sph": ("delta",),
    "rusanov": ("beta",),
    "rusanov-plain": ("beta",),
    "shifting": ("shift", "shift_ale"),
}


def _p(name, default, unit, doc, **kw):
    return Param(name, "float", default, unit, doc, **kw)


def _positive(name, default, unit, doc, **kw):
    return Param(name, "float", default, unit, doc, lo=0.0, lo_open=True, **kw)


def _params(*ps: Param) -> dict[str, Param]:
    return {p.name: p for p in ps}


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
            "solitary wave the stroke is built for: kdv κ = √(3a/4h³) (Goring 1978, the paper's), rayleigh "
            "κ = √(3a/(4h²(h+a))), or exact (the fully nonlinear Euler wave, a/h 0.1–0.7)",
            choices=wm.SOLITARY_FORMS,
        ),
    ),
    "series": _params(
        Param("stroke_file", "str", None, "-", "CSV paddle signal with a column t (s) (data:NAME: the package's data)"),
        Param("stroke_column", "str", "x", "-", "the file's column of paddle positions (m)"),
        Param("stroke_t0", "float", None, "s", "the file's time at the run's t = 0 (default: its first sample)"),
        _positive("stroke_gain", 1.0, "-", "factor on the recorded paddle motion (the paddle gain a calibration fits)"),
    ),
}
# A nested window (one-way coupling, :mod:`jsph.window`): keys of every scene with a wave maker.
WINDOW_PARAMS = _params(
    Param(
        "window_start",
        "float",
        None,
        "m",
        "a nested fine window: the flume is cut at this x, where the piston then stands, driven by "
        "window_stroke (a whole number of dx from the piston at rest)",
        lo=0.0,
        lo_open=True,
    ),
    Param(
        "window_stroke",
        "str",
        None,
        "-",
        "CSV t (s), x (m): the window's piston, from a coarser run's gauge at window_start "
        "(jsph run ... --coarse FILE.h5 writes it)",
    ),
    Param("window_t0", "float", None, "s", "the coarser run's time at the window's t = 0 (default: 0)", lo=0.0),
)
DAMPING_PARAMS = _params(
    _p("damping_length", None, "m", "damping-zone length L_t (default: linear wavelength)", lo=0.0, lo_open=True)
)
OBSERVABLE_PARAMS: dict[str, dict[str, Param]] = {
    "gauges": _params(
        Param("gauges", "floats", [], "m", "free-surface gauge positions from the piston at rest", lo=0.0)
    ),
    "runup": {},
    "probes": _params(
        Param("probes", "floats", [], "m", "pressure-probe heights above the foot of their wall", lo=0.0),
        Param("probe_average", "int", 1, "-", "moving average of the probes over this many steps", lo=1, hi=1000),
        Param("probe_size", "float", 0.0, "m", "sensor diameter: the probe averages the wall pressure over it", lo=0.0),
        Param(
            "probe_window",
            "float",
            None,
            "s",
            "moving-average window of the probes (s); replaces probe_average when given",
            lo=0.0,
            lo_open=True,
        ),
    ),
    "load": {},
    "reaction": {},
}
OBSERVABLES = tuple(OBSERVABLE_PARAMS)
# the keys of a scene file, and of its tables
SCENE_KEYS = ("name", "description", "parameters", "defaults", "terms", "walls", "fluid", "domain", "wave_maker")
SCENE_KEYS += ("damping",) + OBSERVABLES + ("calibrate",)
TABLE_KEYS = {
    "walls": ("name", "points", "profile"),
    "fluid": ("below", "box", "polygon", "x", "fill"),
    "domain": ("top", "ghost_top", "lattice", "depth"),
    "wave_maker": ("kind", "wall", "depth"),
    "damping": ("end",),
    "gauges": ("x",),
    "probes": ("wall", "heights", "along", "average", "size", "window"),
    "runup": ("wall",),
    "load": ("wall",),
    "reaction": ("walls",),
    "calibrate": ("fit", "init", "bounds"),
}
PARAMETER_KEYS = ("default", "unit", "doc", "min", "max", "min_open", "max_open", "kind")


@dataclass(frozen=True)
class Scene:
    """A scene file, read (see the module's docstring for the format).

    Attributes:
      name, description: as listed by ``jsph scenes``.
      parameters: the scene's own keys (beside :data:`NUMERICS` and those of its wave maker,
        damping zone and observables).
      derived: defaults given as formulas of other keys (``box_height = "4 * h"``).
      defaults: default values of any of its keys.
      terms: right-hand-side terms (names of :data:`jsph.terms.TERMS`) and their coefficients.
      walls: ``{"name", "points" | "profile"}`` each, in the file's order.
      fluid: regions of water at rest: ``{"below": level, "x": [x0, x1]}``, ``{"box": ...}``
        or ``{"polygon": ...}``.
      domain: ``top`` of the domain, ``ghost_top`` of the walls' ghosts, ``lattice`` (the
        x and y ranges the ghost lattice is fitted to), ``depth`` H of c0 = c0_factor √(gH).
      wave_maker: ``{"kind": regular | goring | series, "wall": name, "depth": formula}``.
      damping: ``{"end": x}`` of a damping zone ``damping_length`` long, or None.
      gauges, probes, runup, load: the observables' tables, or None.
      reaction: ``{"walls": [name, ...]}``, the walls whose reaction (force and moment from
        their ghosts, :func:`jsph.solver.rhs_and_reaction`) is recorded, or None.
      calibrate: what ``jsph calibrate`` fits when its command line does not say:
        ``{"fit": [names], "init": {name: value}, "bounds": {name: [lo, hi]}}`` (each
        optional), or None.
    """

    name: str
    description: str
    parameters: dict = field(default_factory=dict)
    derived: dict = field(default_factory=dict)
    defaults: dict = field(default_factory=dict)
    terms: dict = field(default_factory=dict)
    walls: tuple = ()
    fluid: tuple = ()
    domain: dict = field(default_factory=dict)
    wave_maker: Optional[dict] = None
    damping: Optional[dict] = None
    gauges: Optional[dict] = None
    probes: Optional[dict] = None
    runup: Optional[dict] = None
    load: Optional[dict] = None
    reaction: Optional[dict] = None
    calibrate: Optional[dict] = None

    def __post_init__(self):
        _check_scene(self)

    @property
    def observables(self) -> tuple[str, ...]:
        """The observables the scene records ("gauges", "probes", "runup", "load", "reaction")."""
        return tuple(o for o in OBSERVABLES if getattr(self, o) is not None)

    @property
    def wall_names(self) -> tuple[str, ...]:
        return tuple(w["name"] for w in self.walls)

    def params(self) -> dict[str, Param]:
        """The scene's own keys (without :data:`NUMERICS`), with the file's defaults."""
        ps = dict(self.parameters)
        if self.wave_maker is not None:
            ps.update(WAVE_MAKER_PARAMS[self.wave_maker["kind"]])
            ps.update(WINDOW_PARAMS)
        if self.damping is not None:
            ps.update(DAMPING_PARAMS)
        for o in self.observables:
            ps.update(OBSERVABLE_PARAMS[o])
        return ps

    def schema(self) -> dict[str, Param]:
        """Every key ``jsph run`` accepts for this scene, with its default."""
        diffusion = next((t for t in self.terms if t in DIFFUSION_TERMS), "none")
        derived = {"diffusion": diffusion, "viscosity": "viscosity" in self.terms, "shifting": "shifting" in self.terms}
        for term, keys in TERM_COEFFICIENTS.items():
            for k in keys:
                if k in self.terms.get(term, {}):
                    derived[k] = self.terms[term][k]
        merged = {**NUMERICS, **self.params()}
        return {k: _with_default(p, {**derived, **self.defaults}.get(k, p.default)) for k, p in merged.items()}

    def to_toml(self) -> str:
        """The scene file of this scene."""
        out = [f"name = {_toml(self.name)}", f"description = {_toml(self.description)}", ""]
        for name, p in self.parameters.items():
            out.append(f"[parameters.{name}]")
            default = self.derived.get(name, p.default)
            if default is not None:
                out.append(f"default = {_toml(default)}")
            if p.kind != "float":
                out.append(f"kind = {_toml(p.kind)}")
            out += [f"unit = {_toml(p.unit)}", f"doc = {_toml(p.doc)}"]
            for key, v in (("min", p.lo), ("max", p.hi)):
                if v is not None:
                    out.append(f"{key} = {_toml(float(v))}")
            for key, v in (("min_open", p.lo_open), ("max_open", p.hi_open)):
                if v:
                    out.append(f"{key} = true")
            out.append("")
        out.append("[defaults]")
        out += [f"{k} = {_toml(v)}" for k, v in self.defaults.items() if v is not None]
        out.append("")
        for term, coefficients in self.terms.items():
            out.append(f'[terms."{term}"]' if "-" in term else f"[terms.{term}]")
            out += [f"{k} = {_toml(v)}" for k, v in coefficients.items()]
        out.append("")
        for table, rows in (("walls", self.walls), ("fluid", self.fluid)):
            for row in rows:
                out.append(f"[[{table}]]")
                out += [f"{k} = {_toml(v)}" for k, v in row.items()]
                out.append("")
        for table in ("domain", "wave_maker", "damping") + OBSERVABLES + ("calibrate",):
            row = getattr(self, table)
            if row is not None:
                out.append(f"[{table}]")
                out += [f"{k} = {_toml(v)}" for k, v in row.items()]
                out.append("")
        return "\n".join(out).rstrip() + "\n"

    def summary(self) -> list[str]:
        """What the file builds, in words: walls, fluid, terms, wave maker, observables."""
        lines = [f"walls: {', '.join(self.wall_names)}"]
        for region in self.fluid:
            lines.append("fluid: " + ", ".join(f"{k} {v}" for k, v in region.items()))
        terms = [
            t + (f" ({', '.join(f'{k} = {v}' for k, v in c.items())})" if c else "") for t, c in self.terms.items()
        ]
        lines.append(f"terms: {' + '.join(terms)}")
        if self.wave_maker is not None:
            lines.append(f"wave maker: {self.wave_maker['kind']} piston on wall {self.wave_maker['wall']!r}")
        if self.damping is not None:
            lines.append(f"damping zone ending at x = {self.damping['end']}")
        for o in self.observables:
            row = getattr(self, o)
            lines.append(f"{o}: " + ", ".join(f"{k} {v}" for k, v in row.items()))
        return lines


def _with_default(p: Param, default: Any) -> Param:
    return Param(p.name, p.kind, default, p.unit, p.doc, p.lo, p.hi, p.lo_open, p.hi_open, p.choices)


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml(x)}" for k, x in v.items()) + " }"
    return "[" + ", ".join(_toml(x) for x in v) + "]"


def _check_scene(sc: Scene) -> None:
    where = f"scene {sc.name!r}"
    unknown = [t for t in sc.terms if t not in TERMS]
    if unknown:
        raise ConfigError(f"{where}: terms {unknown}; allowed {', '.join(TERMS)}")
    for t in ("continuity", "pressure", "gravity"):
        if t not in sc.terms:
            raise ConfigError(f"{where}: terms must name {t!r}")
    if sum(t in DIFFUSION_TERMS for t in sc.terms) > 1:
        raise ConfigError(f"{where}: terms name more than one density diffusion of {DIFFUSION_TERMS}")
    for term, coefficients in sc.terms.items():
        bad = [k for k in coefficients if k not in TERM_COEFFICIENTS.get(term, ())]
        if bad:
            allowed = ", ".join(TERM_COEFFICIENTS.get(term, ())) or "none"
            raise ConfigError(f"{where}: [terms.{term}] {bad}: unknown coefficients; allowed {allowed}")
    clash = [k for k in sc.parameters if k in NUMERICS]
    if clash:
        raise ConfigError(f"{where}: [parameters] {clash} are keys every scene has; give their defaults in [defaults]")
    if not sc.walls:
        raise ConfigError(f"{where}: needs at least one [[walls]] entry")
    names = [w.get("name") for w in sc.walls]
    for k, w in enumerate(sc.walls):
        _keys(w, "walls", f"{where}: walls[{k}]")
        if not isinstance(w.get("name"), str) or not w["name"]:
            raise ConfigError(f"{where}: walls[{k}] needs a name")
        if ("points" in w) == ("profile" in w):
            raise ConfigError(f"{where}: wall {w['name']!r} needs either points = [[x, y], ...] or profile = FILE.csv")
        if "points" in w and (not isinstance(w["points"], list) or len(w["points"]) < 2):
            raise ConfigError(f"{where}: wall {w['name']!r}: points needs a list of at least two [x, y]")
        if "points" in w and any(not isinstance(p, list) or len(p) != 2 for p in w["points"]):
            raise ConfigError(f"{where}: wall {w['name']!r}: every point is [x, y]")
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ConfigError(f"{where}: walls named more than once: {dup}")
    if not sc.fluid:
        raise ConfigError(f"{where}: needs at least one [[fluid]] region")
    for k, region in enumerate(sc.fluid):
        _keys(region, "fluid", f"{where}: fluid[{k}]")
        kinds = [key for key in ("below", "box", "polygon") if key in region]
        if len(kinds) != 1:
            raise ConfigError(f"{where}: fluid[{k}] needs one of below = LEVEL, box = [[x0, y0], [x1, y1]], polygon")
        if region.get("fill", "lattice") not in ("lattice", "columns") or ("fill" in region and "below" not in region):
            raise ConfigError(f"{where}: fluid[{k}] fill = {region['fill']!r}: allowed lattice or columns, with below")
    for table in ("domain", "wave_maker", "damping") + OBSERVABLES + ("calibrate",):
        row = getattr(sc, table)
        if row is not None:
            _keys(row, table, f"{where}: [{table}]")
    if sc.calibrate is not None:
        _check_calibrate(sc.calibrate, f"{where}: [calibrate]")
    wmk = sc.wave_maker
    if wmk is not None:
        if wmk.get("kind") not in WAVE_MAKER_PARAMS:
            raise ConfigError(f"{where}: [wave_maker] kind {wmk.get('kind')!r}; allowed {', '.join(WAVE_MAKER_PARAMS)}")
        if wmk.get("wall") not in names:
            raise ConfigError(f"{where}: [wave_maker] wall {wmk.get('wall')!r}; walls: {', '.join(names)}")
    for o in ("probes", "runup", "load"):
        row = getattr(sc, o)
        if row is not None and row.get("wall") not in names:
            raise ConfigError(f"{where}: [{o}] wall {row.get('wall')!r}; walls: {', '.join(names)}")
    if sc.reaction is not None:
        walls = sc.reaction.get("walls")
        if (
            not isinstance(walls, list)
            or not walls
            or any(w not in names for w in walls)
            or len(set(walls)) < len(walls)
        ):
            allowed = ", ".join(names)
            raise ConfigError(f"{where}: [reaction] walls {walls!r}: a list of distinct walls of {allowed}")
    if sc.probes is not None and sc.load is not None and sc.probes["wall"] != sc.load["wall"]:
        raise ConfigError(f"{where}: [probes] and [load] must be on the same wall")
    schema = sc.schema()
    for name, formula in sc.derived.items():
        missing = expressions.names(formula) - set(schema)
        if missing:
            raise ConfigError(f"{where}: [parameters.{name}] default = {formula!r}: unknown names {sorted(missing)}")
    extra = [k for k in sc.defaults if k not in schema]
    if extra:
        raise ConfigError(f"{where}: defaults for unknown keys {extra}")
    for k, v in sc.defaults.items():
        if v is not None:
            schema[k].check(v)


def _check_calibrate(row: dict, where: str) -> None:
    """The [calibrate] table's form (which names a wave maker can fit is the fit's to say)."""
    fit = row.get("fit", ["-"])
    if not isinstance(fit, list) or not fit or not all(isinstance(n, str) and n for n in fit):
        raise ConfigError(f'{where} fit = {fit!r}: a list of parameter names, e.g. ["gain", "h"]')
    init = row.get("init", {})
    if not isinstance(init, dict) or not all(_number(v) for v in init.values()):
        raise ConfigError(f"{where} init = {init!r}: a table of numbers, e.g. {{ h = 0.218 }}")
    bounds = row.get("bounds", {})
    if not isinstance(bounds, dict):
        raise ConfigError(f"{where} bounds = {bounds!r}: a table of [lo, hi], e.g. {{ h = [0.2, 0.24] }}")
    for name, b in bounds.items():
        if not (isinstance(b, list) and len(b) == 2 and all(_number(v) for v in b) and b[0] < b[1]):
            raise ConfigError(f"{where} bounds.{name} = {b!r}: needs [lo, hi] with lo < hi")


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _keys(row: Any, table: str, where: str) -> None:
    if not isinstance(row, dict):
        raise ConfigError(f"{where}: must be a table")
    bad = [k for k in row if k not in TABLE_KEYS[table]]
    if bad:
        raise ConfigError(f"{where}: unknown keys {bad}; allowed {', '.join(TABLE_KEYS[table])}")


def _parameter(name: str, raw: Any, source: str) -> tuple[Param, Any]:
    """A [parameters.NAME] table as (Param, formula of its default or None)."""
    where = f"scene file {source}: [parameters.{name}]"
    if not isinstance(raw, dict):
        raise ConfigError(f"{where}: must be a table with default, unit, doc, min, max")
    bad = [k for k in raw if k not in PARAMETER_KEYS]
    if bad:
        raise ConfigError(f"{where}: unknown keys {bad}; allowed {', '.join(PARAMETER_KEYS)}")
    kind = raw.get("kind", "float")
    if kind not in ("float", "int", "floats"):
        raise ConfigError(f"{where}: kind {kind!r}; allowed float, int, floats")
    default = raw.get("default")
    formula = default if isinstance(default, str) else None
    p = Param(
        name,
        kind,
        None if formula is not None else default,
        str(raw.get("unit", "-")),
        str(raw.get("doc", "")),
        lo=raw.get("min"),
        hi=raw.get("max"),
        lo_open=bool(raw.get("min_open", False)),
        hi_open=bool(raw.get("max_open", False)),
    )
    if p.default is not None:
        p.check(p.default)
    return p, formula


def scene_from_toml(text: str, source: str = "<text>") -> Scene:
    """A :class:`Scene` from the text of a scene file (either form)."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"scene file {source}: {e}") from None
    if "geometry" in raw:
        raw = legacy_to_data(raw, source)
    extra = [k for k in raw if k not in SCENE_KEYS]
    if extra:
        raise ConfigError(f"scene file {source}: unknown keys {extra}; allowed {', '.join(SCENE_KEYS)}")
    missing = [k for k in ("name", "description", "terms", "walls", "fluid") if k not in raw]
    if missing:
        raise ConfigError(f"scene file {source}: missing keys {missing}")
    if not isinstance(raw["terms"], dict):
        raise ConfigError(f"scene file {source}: terms must be tables [terms.NAME] (or a list of names)")
    params, derived = {}, {}
    for name, entry in raw.get("parameters", {}).items():
        params[name], formula = _parameter(name, entry, source)
        if formula is not None:
            derived[name] = formula
    return Scene(
        name=raw["name"],
        description=raw["description"],
        parameters=params,
        derived=derived,
        defaults=dict(raw.get("defaults", {})),
        terms={k: dict(v) for k, v in raw["terms"].items()},
        walls=tuple(dict(w) for w in raw["walls"]),
        fluid=tuple(dict(f) for f in raw["fluid"]),
        domain=dict(raw.get("domain", {})),
        **{k: (dict(raw[k]) if k in raw else None) for k in ("wave_maker", "damping") + OBSERVABLES + ("calibrate",)},
    )


def _legacy_parameters(geometry: str, beach: bool) -> dict:
    """The [parameters] of the older geometries, with their docs and defaults."""

    def positive(default, unit, doc):
        return {"default": default, "unit": unit, "doc": doc, "min": 0.0, "min_open": True}

    if geometry == "tank":
        return {
            "length": positive(1.0, "m", "tank length"),
            "h": positive(0.5, "m", "water depth"),
            "box_height": positive("1.5 * h", "m", "height of the walls and of the domain"),
        }
    if geometry == "dam-break":
        return {
            "L": positive(1.0, "m", "width of the water column"),
            "height": positive(2.0, "m", "height of the water column"),
            "length": positive(4.0, "m", "tank length"),
            "box_height": positive("5 * height", "m", "height of the domain (room for the jet up the far wall)"),
            "wall_height": positive("1.5 * height", "m", "height of the walls' ghost layers"),
        }
    ps = {
        "length": positive(5.0, "m", "flume length C, from the piston at rest to the end wall"),
        "h": positive(0.1, "m", "still water depth at the piston"),
        "box_height": positive("4 * h", "m", "height of the domain"),
        "wall_height": positive("3 * h", "m", "height of the walls' ghost layers"),
    }
    if beach:
        ps["beach_slope"] = {"default": 14.85, "unit": "-", "doc": "beach slope 1 : beach_slope", "min": 1.0}
        ps["beach_slope"]["max"] = 1000.0
        ps["beach_length"] = positive(10.55, "m", "horizontal length of the beach, ending at the wall")
    return ps


def legacy_to_data(raw: dict, source: str) -> dict:
    """The older scene file (``geometry`` tank, dam-break or flume, ``terms`` and ``walls``
    lists, ``wave_maker``/``damping``/``beach``/``observables`` keys) as a scene file of
    today's form. Builds what the older file built, bit for bit."""
    keys = ("name", "description", "geometry", "terms", "walls", "wave_maker", "damping", "beach", "observables")
    extra = [k for k in raw if k not in keys + ("defaults",)]
    if extra:
        raise ConfigError(f"scene file {source}: unknown keys {extra}; allowed {', '.join(keys)}, [defaults]")
    geometry = raw["geometry"]
    if geometry not in ("tank", "dam-break", "flume"):
        raise ConfigError(f"scene file {source}: geometry {geometry!r}; allowed tank, dam-break, flume")
    beach = bool(raw.get("beach", False))
    observables = tuple(raw.get("observables", ()))
    if geometry != "flume" and (raw.get("damping") or beach or observables):
        raise ConfigError(f"scene file {source}: damping, beach and observables are flume pieces")
    walls_expected = {"tank": ["bottom", "left", "right"], "dam-break": ["bottom", "left", "right"]}
    walls_expected["flume"] = ["bottom", "piston", "end"] + (["beach"] if beach else [])
    if "walls" in raw and list(raw["walls"]) != walls_expected[geometry]:
        raise ConfigError(
            f"scene file {source}: walls {list(raw['walls'])}; a {geometry} with these pieces has "
            f"{walls_expected[geometry]}"
        )
    if (geometry == "flume") != ("wave_maker" in raw):
        raise ConfigError(f"scene file {source}: a wave_maker is needed by a flume and only by a flume")
    bad = [o for o in observables if o not in ("gauges", "runup", "probes", "wall")]
    if bad:
        raise ConfigError(f"scene file {source}: observables {bad}; allowed gauges, runup, probes, wall")
    out = {
        "name": raw.get("name"),
        "description": raw.get("description"),
        "parameters": _legacy_parameters(geometry, beach),
        "defaults": dict(raw.get("defaults", {})),
        "terms": {t: {} for t in raw.get("terms", ())},
    }
    if geometry == "tank":
        top = "box_height"
        out["walls"] = _box_walls("length", top)
        out["fluid"] = [{"below": "h", "x": [0.0, "length"]}]
        out["domain"] = {"top": "box_height", "ghost_top": top, "lattice": {"x": [0.0, "length"], "y": [0.0, "h"]}}
        return out
    if geometry == "dam-break":
        top = "min(wall_height, box_height)"
        out["walls"] = _box_walls("length", top)
        out["fluid"] = [{"box": [[0.0, 0.0], ["L", "height"]]}]
        lattice = {"x": [0.0, "length"], "y": [0.0, "height"]}
        out["domain"] = {"top": "box_height", "ghost_top": top, "lattice": lattice, "depth": "height"}
        return out
    top = "min(wall_height, box_height)"
    foot = ["length", "1 / beach_slope * (length - (length - beach_length))"] if beach else ["length", 0.0]
    out["walls"] = [
        {"name": "bottom", "points": [[0.0, 0.0], ["length - beach_length", 0.0] if beach else foot]},
        {"name": "piston", "points": [[0.0, top], [0.0, 0.0]]},
        {"name": "end", "points": [foot, ["length", top]]},
    ]
    if beach:
        out["walls"].append({"name": "beach", "points": [["length - beach_length", 0.0], foot]})
    # over a beach the fluid is filled column by column, as the shipped impact scene is
    out["fluid"] = [{"below": "h", "x": [0.0, "length"]} | ({"fill": "columns"} if beach else {})]
    kind = raw["wave_maker"]
    depth = "h + a" if kind == "goring" else "h"
    out["domain"] = {"top": "box_height", "ghost_top": top, "lattice": {"x": [0.0, "length"], "y": [0.0, "h"]}}
    out["domain"]["depth"] = depth
    out["wave_maker"] = {"kind": kind, "wall": "piston"}
    if raw.get("damping"):
        out["damping"] = {"end": "length"}
    if "gauges" in observables:
        out["gauges"] = {"x": "gauges"}
    if "probes" in observables:
        out["probes"] = {"wall": "end", "heights": "probes", "average": "probe_average"}
    if "runup" in observables:
        out["runup"] = {"wall": "end"}
    if "wall" in observables:
        out["load"] = {"wall": "end"}
    return out


def _box_walls(length: str, top: str) -> list:
    return [
        {"name": "bottom", "points": [[0.0, 0.0], [length, 0.0]]},
        {"name": "left", "points": [[0.0, top], [0.0, 0.0]]},
        {"name": "right", "points": [[length, 0.0], [length, top]]},
    ]


SCENE_DIR = Path(__file__).parent / "scene_files"
# The shipped scenes, simplest first (``jsph scenes`` lists them in this order; any other
# file in the folder after them, by name).
SCENE_ORDER = ("still-water", "dam-break", "dam-break-wall", "regular-waves", "soliton", "impact", "composite-beach")


def scene_names() -> list[str]:
    """The names of the scene files in :data:`SCENE_DIR`, shipped ones first."""
    stems = sorted(p.stem for p in SCENE_DIR.glob("*.toml"))
    return [s for s in SCENE_ORDER if s in stems] + [s for s in stems if s not in SCENE_ORDER]


def load(scene: str | Scene) -> Scene:
    """A scene by name (a file in ``jsph/scene_files``), by path to a TOML file, or as is."""
    if isinstance(scene, Scene):
        return scene
    packaged = SCENE_DIR / f"{scene}.toml"
    if packaged.is_file():
        return scene_from_toml(packaged.read_text(), str(packaged))
    if scene.endswith(".toml") and Path(scene).is_file():
        return scene_from_toml(Path(scene).read_text(), scene)
    raise ConfigError(f"unknown scene {scene!r}; scenes: {', '.join(scene_names())} (or a path to a scene .toml file)")


def load_all() -> tuple[dict[str, Scene], dict[str, str]]:
    """Every scene file of :data:`SCENE_DIR`: (scenes by name, errors by file name for
    those that do not read)."""
    good, bad = {}, {}
    for name in scene_names():
        try:
            good[name] = load(name)
        except ConfigError as e:
            bad[name] = str(e)
    return good, bad
