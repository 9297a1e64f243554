"""What every validation case is made of: a measure, a case, the registry, one run.

A case is a function ``case(tier) -> Case`` registered by name with :func:`register`: it
runs what it needs (``tier`` sets the resolution and duration), measures, and returns its
rows and the data of its figure. Plotting is a separate function of that data.

Every row carries the stability checks of the run that made it: it finished (finite, every
particle in the domain, density in band — the runner stops otherwise and says when and
where), and the fluid's volume Σ m/ρ stayed within the weakly compressible band
(|ΔV|/V0 < 1/c0_factor², the hydrostatic density variation gH/c0² the sound speed is chosen
for). A measure's ``passed`` is None where it is reported, not judged (a variant shown for
comparison).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from contextvars import ContextVar
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from jsph import data, io, provenance, runner, scenes

TIERS = ("quick", "standard", "paper")
SMOKE = "smoke"  # every case at a seconds-long size, for the tests: measured, not meant to pass


@dataclass
class Measure:
    """One measured number against its reference.

    Attributes:
      name: what is measured.
      value: the measurement.
      reference: the independent value, or None where the measure is a bound.
      unit: its unit ("-" for ratios).
      source: where the reference comes from.
      criterion: the pass condition in words.
      passed: True/False, or None where the measure is reported without a criterion.
      note: why a judged measure fails, or what limits it, where the case knows.
    """

    name: str
    value: float
    reference: Optional[float]
    unit: str
    source: str
    criterion: str
    passed: Optional[bool]
    note: str = ""

    def __post_init__(self):  # plain Python numbers, for JSON
        self.value = float(self.value)
        self.reference = None if self.reference is None else float(self.reference)
        self.passed = None if self.passed is None else bool(self.passed)


@dataclass
class Case:
    """What a case returns: its rows and its figure (a function of an axes)."""

    name: str
    title: str
    rows: list = field(default_factory=list)
    figure: Optional[Callable[[Any], None]] = None
    command: str = ""
    date: str = ""
    wall_time_s: float = 0.0
    provenance: dict = field(default_factory=dict)


CASES: dict[str, Callable[[str], Case]] = {}


def register(name: str):
    """Registers ``case(tier) -> Case`` under ``name`` (the order of registration is the
    catalogue's order)."""

    def add(fn):
        CASES[name] = fn
        return fn

    return add


def reported(name: str, value: float, reference: Optional[float], unit: str, source: str, note: str = "") -> Measure:
    """A measure reported beside its reference, with no pass criterion."""
    return Measure(name, value, reference, unit, source, "reported", None, note)


def within(
    name: str,
    value: float,
    reference: float,
    unit: str,
    source: str,
    rel: float,
    note: str = "",
) -> Measure:
    """A measure judged by |value/reference - 1| < rel."""
    ok = abs(value / reference - 1.0) < rel
    return Measure(name, value, reference, unit, source, f"within {rel * 100:g} %", ok, "" if ok else note)


def row(case: str, variant: str, base: dict, *measures: Measure) -> dict:
    return {"case": case, "variant": variant, **base, "measures": base["measures"] + list(measures)}


def two_panels(ax) -> tuple:
    """Replaces the report's one axes ``ax`` by two side by side on a wider figure."""
    fig = ax.figure
    ax.remove()
    fig.set_size_inches(10, 3.6)
    left, right = fig.subplots(1, 2)
    return left, right


def reference_csv(path: str) -> np.ndarray:
    """A CSV of the package's reference data (``jsph/data/PATH``) as an array, header skipped;
    a missing file is an error, never a silent skip."""
    return np.loadtxt(data.path(path), delimiter=",", skiprows=1)


def fluid_volume(mass, rho) -> float:
    """Σ m/ρ (m² per metre of a 2D flume)."""
    return float(np.sum(np.asarray(mass, dtype=float) / np.asarray(rho, dtype=float)))


RUNS: ContextVar[Optional[str]] = ContextVar("runs", default=None)  # jsph validate --runs DIR
SETTINGS: ContextVar[Optional[dict]] = ContextVar("settings", default=None)  # jsph validate --set KEY=VALUE


def kept_run(name: str) -> Optional[str]:
    """Where a case keeps its run file ``name`` (``DIR/name.h5``) when the catalogue runs
    with ``jsph validate --runs DIR``; None otherwise (the run stays in memory)."""
    folder = RUNS.get()
    return None if folder is None else os.path.join(folder, f"{name}.h5")


def run_scene(scene: str, cfg: dict, *, keep_snapshots: bool = False, out: Optional[str] = None):
    """Builds and runs ``scene`` with ``cfg``: (setup, result, row) with the run's figures and
    its stability measures (finished; volume in the weakly compressible band). With ``out``
    (a path, see :func:`kept_run`) the run is written there, and a file there that holds a
    completed run of the same scene and configuration is read instead of run again.

    A float32 run is built and compiled with x64 off, exactly as ``jsph run`` does it (x64
    on is float32 arithmetic too, but compiles the loops' counters as int64, which changes
    XLA's fused code and so the last bit of some sums); the post-processing around it keeps
    float64.

    The catalogue's settings (``jsph validate --set KEY=VALUE``, :data:`SETTINGS`) are laid
    over ``cfg``: every run of every case with, e.g., another kernel."""
    import jax

    cfg = {**cfg, **(SETTINGS.get() or {})}
    device, made = provenance.device_name(), None
    with jax.enable_x64(cfg.get("dtype") == "float64"):
        setup = scenes.build(scene, cfg)
        res = runner.completed_run(setup, out)
        if res is None:
            if out is not None:
                os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
            res = runner.run(setup, keep_snapshots=keep_snapshots, out=out)
        else:  # read: the commit, date and device the file was made with
            made = json.loads(io.read_attrs(res.path)["provenance"])
            device = provenance.device_name(made.get("device"))
    v0 = fluid_volume(setup.params.mass, setup.state.rho)
    dv = abs(fluid_volume(setup.params.mass, res.state.rho) / v0 - 1.0)
    band = 1.0 / setup.config.c0_factor**2
    out = {
        "dx": setup.dx,
        "n_particles": int(setup.model.n_fluid),
        "steps": int(res.steps),
        "wall_time_s": float(res.wall_time_s),
        "steps_per_s": float(res.steps / max(res.wall_time_s, 1e-9)),
        "device": device,
        **({"run_file": os.path.basename(out), "run_provenance": made} if made else {}),
        "dtype": setup.config.dtype,
        "status": res.status,
        "failure": res.failure,
        "measures": [
            Measure(
                "run finished",
                float(res.status == "completed"),
                1.0,
                "-",
                "stability",
                "status completed",
                res.status == "completed",
                res.failure or "",
            ),
            Measure(
                "fluid volume change |Σm/ρ - V0| / V0 at the end",
                dv,
                0.0,
                "-",
                "weak compressibility: density within gH/c0² = 1/c0_factor² of ρ0",
                f"< 1/c0_factor² = {band:.3g}",
                dv < band,
            ),
        ],
    }
    return setup, res, out
