"""The ``dam-break-wall`` scene's probes against the laboratory's P1 and De Courcy's sensors, one row per run.

    jsph run dam-break-wall --dx 0.015 --out dbw_40.h5      # H/40; --dx 0.0075 for H/80
    python benchmarks/dam_break_wall.py dbw_40.h5 [dbw_80.h5 ...] [--record FILE.jsonl]
    python benchmarks/dam_break_wall.py --summary FILE.jsonl --summary-to PAGE.md

Prints a Markdown table in the laboratory's units (t √(g/H), p / ρgH, H = 0.6 m) of the
landmarks :func:`jsph.validate.dam_break_wall.readings` reads (arrival, first peak, the
plateau's mean and standard deviation over 3.5-5.0, the second peak's time) and the RMS
difference from the record over 2.5-7.3, with the laboratory's own row; and, for a run with
probes at 0.06 m and 0.16 m, their means over each half unit of 3.0-6.0 beside De Courcy et
al.'s (2024) at the same heights. ``--record`` appends one JSON line per run (its readings,
the run file's configuration and provenance, this command's provenance); ``--summary``
writes the tables of such a file's records to a page.
"""

import argparse
import json
import os

import numpy as np

from jsph import provenance
from jsph.io import read_attrs, read_series
from jsph.validate.dam_break_wall import (
    PEER_RESOLUTIONS,
    SENSORS,
    WINDOWS,
    computed,
    laboratory,
    peer,
    readings,
    rms_difference,
    window_means,
)

HEIGHTS = tuple(SENSORS[name] for name in ("P2", "P3"))  # De Courcy's sensors (m)

HEADER = (
    "| run | δx | added terms | P1 centre, size (m) | {keys} | RMS 2.5-7.3 | wall time (s) | steps | commit | date |",
    "|---|---|---|---|{cols}---|---|---|---|---|",
)


def viscosity(cfg: dict) -> str:
    """The terms the run adds to the scene's, as the tables show them: the artificial
    viscosity ("α = 0.02") and the particle shifting ("shifting A = 2", "+ ALE" with its
    ALE terms), or "none"."""
    added = [f"α = {cfg.get('alpha', 0.02):g}"] if cfg.get("viscosity") else []
    added += [f"shifting A = {cfg.get('shift', 2.0):g}"] if cfg.get("shifting") else []
    added += ["ALE"] if cfg.get("shifting") and cfg.get("shift_ale") else []
    return " + ".join(added) or "none"


def table(rows: list) -> list:
    """Markdown lines: the laboratory's row, then one per record (from ``--record``)."""
    lab = rows[0]["laboratory"]
    keys = list(lab)
    out = [HEADER[0].format(keys=" | ".join(keys)), HEADER[1].format(cols="---|" * len(keys))]
    out.append(
        "| Buchner (2002) | - | - | 0.1555, 0.009 | "
        + " | ".join(f"{lab[k]:.3f}" for k in keys)
        + " | - | - | - | - | - |"
    )
    t_lab, p_lab = laboratory()
    for n in PEER_RESOLUTIONS:  # the peer's δ-SPH records of the same sensor
        t, p = peer(n)
        theirs = readings(t, p)
        cells = " | ".join(f"{theirs[k]:.3f}" for k in keys)
        rms = rms_difference(t, p, t_lab, p_lab)
        out.append(f"| δ-SPH, Marrone et al. (2011) | H/{n} | δ-SPH | P1 | {cells} | {rms:.3f} | - | - | - | - |")
    for r in rows:
        made = r.get("run_provenance") or {}
        commit = (made.get("commit") or "?")[:7] + ("+" if made.get("dirty") else "")
        cells = " | ".join(f"{r['readings'][k]:.3f}" for k in keys)
        dx = r["config"]["dx"]
        probe = f"{r['config']['probes'][0]:g}, {r['config'].get('probe_size', 0.0):g}"
        out.append(
            f"| {r['run']} | H/{r['config']['H'] / dx:.0f} | {viscosity(r['config'])} | {probe} | {cells} | "
            f"{r['rms']:.3f} | "
            f"{r['run_wall_time_s']:.0f} | {r['steps']} | {commit} | {made.get('date', '?')[:10]} |"
        )
    return out


def window_table(rows: list) -> list:
    """Markdown lines: per height of De Courcy's sensors, their record's half-unit means over
    3.0-6.0, then each run's that has a probe there, with its largest difference."""
    spans = " | ".join(f"{a:g}-{b:g}" for a, b in WINDOWS)
    out = [
        f"| run | δx | added terms | height (m) | {spans} | largest difference |",
        "|---|---|---|---|" + "---|" * (len(WINDOWS) + 1),
    ]
    for height in HEIGHTS:
        theirs = window_means(*computed(height))
        out.append(
            f"| De Courcy et al. (2024) | H/400 | δ-SPH | {height:g} | "
            + " | ".join(f"{v:.3f}" for v in theirs)
            + " | - |"
        )
        for r in rows:
            mine = (r.get("windows") or {}).get(f"{height:g}")
            if mine is None:
                continue
            gap = np.max(np.abs(np.asarray(mine) - theirs))
            cells = " | ".join(f"{v:.3f}" for v in mine)
            out.append(
                f"| {r['run']} | H/{r['config']['H'] / r['config']['dx']:.0f} | {viscosity(r['config'])} | "
                f"{height:g} | {cells} | {gap:.3f} |"
            )
    return out


def read_run(path: str) -> dict:
    """One run file's readings, as a record line."""
    t_lab, p_lab = laboratory()
    attrs = read_attrs(path)
    cfg = attrs["config"]
    H, g, rho0 = cfg["H"], cfg["g"], cfg["rho0"]
    probes = read_series(path, "probes")
    heights = cfg["probes"]
    scale = np.sqrt(g / H)
    t = np.asarray(probes["P1"]["t"]) * scale
    p = np.asarray(probes["P1"]["p"]) / (rho0 * g * H)
    windows = {}
    for k, y in enumerate(heights):  # the probes at the heights of De Courcy's sensors
        if any(abs(y - h) < 1e-9 for h in HEIGHTS):
            probe = probes[f"P{k + 1}"]
            tk, pk = np.asarray(probe["t"]) * scale, np.asarray(probe["p"]) / (rho0 * g * H)
            windows[f"{y:g}"] = window_means(tk, pk).tolist()
    return {
        "windows": windows,
        "run": os.path.basename(path),  # the file's name: where it lay is no part of the record
        "readings": readings(t, p),
        "rms": rms_difference(t, p, t_lab, p_lab),
        "laboratory": readings(t_lab, p_lab),
        "config": cfg,
        "run_provenance": json.loads(made) if isinstance(made := attrs.get("provenance"), str) else made,
        "run_wall_time_s": float(attrs.get("wall_time_s", float("nan"))),
        "steps": int(attrs.get("steps", 0)),
        "provenance": provenance.record(),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="*", help="HDF5 files of dam-break-wall runs")
    ap.add_argument("--record", help="append one JSON line per run to this file")
    ap.add_argument("--summary", help="a file of records (from --record) to tabulate")
    ap.add_argument("--summary-to", help="the page the summary table is written to")
    args = ap.parse_args()
    if args.summary:
        rows = [json.loads(line) for line in open(args.summary) if line.strip()]
        lines = [
            "# Dam break on a wall: the probes against Buchner (2002) and De Courcy et al. (2024)",
            "",
            f"Generated by `python benchmarks/dam_break_wall.py --summary {args.summary} --summary-to "
            f"{args.summary_to}` from the records of `python benchmarks/dam_break_wall.py RUN.h5 --record "
            f"{args.summary}`; each run made by `jsph run dam-break-wall --dx DX --out RUN.h5` (its command, "
            "commit and device are in the record). Units t √(g/H), p / ρgH, H = 0.6 m; arrival: first p > "
            "0.1; first peak: largest p in the 0.5 after it; plateau: mean and standard deviation over "
            "3.5-5.0; second peak: time of the largest p in 5.0-6.5 (`jsph.validate.dam_break_wall.readings`). "
            "Commit `+`: the run's tree had changes beside that commit. Wall time: the run's own, as it "
            "went on the record's device (runs that shared its cores with others took longer).",
            "",
            *table(rows),
            "",
            "## At the heights of De Courcy et al.'s (2024) sensors",
            "",
            "Mean p / ρgH over each half unit of t √(g/H) in 3.0-6.0, at the probes at 0.06 m and 0.16 m "
            "(P2, P3 of the scene), beside De Courcy et al.'s (2024) δ-SPH at H/400 at the same heights "
            "(`jsph/data/dam_break_decourcy_2024`); `jsph validate dam-break-wall` judges the largest "
            "difference against 0.05.",
            "",
            *window_table(rows),
            "",
        ]
        text = "\n".join(lines)
        if args.summary_to:
            with open(args.summary_to, "w") as f:
                f.write(text)
        print(text)
        return
    rows = [read_run(path) for path in args.runs]
    print("\n".join(table(rows) + [""] + window_table(rows)))
    if args.record:
        with open(args.record, "a") as f:
            for r in rows:
                f.write(json.dumps(r, default=float) + "\n")


if __name__ == "__main__":
    main()
