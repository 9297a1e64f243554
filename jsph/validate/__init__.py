"""Validation: a catalogue of cases, each run against an independent reference.

``jsph validate [CASE ...] [--tier quick|standard|paper] [--out DIR]`` runs the cases and
writes ``DIR/results.json`` (one row per case, variant and resolution: the measures with
their references, criteria and verdicts, δx, particle count, steps, wall time, device,
dtype; each case with its provenance), ``DIR/report.md`` and a PNG per case.
``jsph validate --summary DIR ... --summary-to docs/validation.md`` writes the catalogue's
summary over the tiers' records.

A module per case, registered by name (:func:`jsph.validate.core.register`), measuring in
its case function and plotting in its ``plot``:

  still_water, still_water_wall, dam_break, dam_break_wall, regular_waves, soliton, rebound, breaking, convergence,
  soliton_width, impact, cfl, sound_speed, precision

``jsph validate --set KEY=VALUE`` (repeatable) runs the catalogue with a scene or numerics
key laid over every case's runs (``--set kernel=wendland --set eps_over_dx=1.8``): the report
records the settings, and the summary shows such a report as a tier of its own.

Tiers: ``quick`` runs in minutes on 2 CPU cores (coarse, short); ``standard`` is the CPU
evidence (hours); ``paper`` has the paper's resolutions, for a GPU. ``smoke`` (not offered by
the CLI) runs every case in seconds, for the tests.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Optional

from jsph import provenance

# isort: off
from jsph.validate import (  # noqa: F401  (each registers its case: the catalogue's order)
    still_water,
    still_water_wall,
    dam_break,
    dam_break_wall,
    regular_waves,
    soliton,
    rebound,
    breaking,
    convergence,
    soliton_width,
    impact,
    cfl,
    sound_speed,
    precision,
)

# isort: on
from jsph.validate.core import CASES, RUNS, SETTINGS, SMOKE, TIERS, Case, Measure, register, run_scene
from jsph.validate.report import case_passed, load_cases, write_report, write_summary

QUICK = (
    "still-water",
    "still-water-wall",
    "dam-break",
    "dam-break-wall",
    "regular-waves",
    "soliton",
    "cfl",
    "sound-speed",
    "precision",
)

__all__ = [
    "CASES",
    "QUICK",
    "SETTINGS",
    "SMOKE",
    "TIERS",
    "Case",
    "Measure",
    "case_passed",
    "load_cases",
    "register",
    "run_scene",
    "validate",
    "write_report",
    "write_summary",
]


def validate(
    names: Optional[list] = None,
    tier: str = "quick",
    out: str = "validation",
    command: str = "jsph validate",
    progress: Optional[Callable[[str, Case, float], None]] = None,
    runs: Optional[str] = None,
    settings: Optional[dict] = None,
) -> list:
    """Runs the named cases (default: the tier's catalogue) and writes the report to ``out``;
    a case that raises is reported as failed, with the error, and the others still run.
    With ``runs`` (a folder) the cases that keep run files (:func:`jsph.validate.core.kept_run`:
    the impact's twins) write them there, and read a completed one of the same configuration
    instead of running it again: a catalogue stopped half way loses none of its finished runs.
    With ``settings`` (scene or numerics keys, ``jsph validate --set KEY=VALUE``) every run of
    every case is made with them laid over the case's own configuration (e.g. another kernel);
    the report records them, and keeps earlier cases of ``out`` only where they were made
    with the same settings."""
    if tier not in TIERS + (SMOKE,):
        raise ValueError(f"--tier {tier!r}: allowed {', '.join(TIERS)}")
    names = list(names or (QUICK if tier == "quick" else CASES))
    unknown = [n for n in names if n not in CASES]
    if unknown:
        raise ValueError(f"unknown case(s) {unknown}; allowed {', '.join(CASES)}")
    import jax

    jax.config.update("jax_enable_x64", True)  # float64 post-processing; each run sets its own (run_scene)
    settings = dict(settings or {})
    done = load_cases(Path(out), tier, settings)
    cases = []
    kept, laid = RUNS.set(runs), SETTINGS.set(settings)
    try:
        for name in names:
            t0 = time.perf_counter()
            made = provenance.record(command)
            try:
                case = CASES[name](tier)
            except Exception as e:  # a case that breaks is reported as failed, and the others still run
                case = Case(name, f"{name}: the case raised {type(e).__name__}")
                case.rows.append(
                    {
                        "case": name,
                        "variant": "error",
                        "failure": f"{type(e).__name__}: {e}",
                        "measures": [Measure("case ran", 0.0, 1.0, "-", "-", "no exception", False, str(e))],
                    }
                )
            case.command, case.wall_time_s = command, time.perf_counter() - t0
            case.date = provenance.utc_now()
            case.provenance = made
            cases.append(case)
            done[name] = case
            if progress:
                progress(name, case, case.wall_time_s)
            order = [n for n in CASES if n in done]
            # keep what is done, and the earlier cases
            write_report([done[n] for n in order], tier, Path(out), settings)
    finally:
        RUNS.reset(kept)
        SETTINGS.reset(laid)
    return cases
