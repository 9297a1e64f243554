"""The wave impact's wall pressure as a distribution over round-off twins, per δx.

    jsph ensemble impact --twins 4 --dx 0.02 --t-end 9.5 --snapshot-every 9.5 --set cfl=1.0 --out-dir DIR
    python benchmarks/impact_ensemble.py DIR [DIR ...] [--window-ms 0.6] \\
        [--record benchmarks/results/impact_ensemble.jsonl]
    python benchmarks/impact_ensemble.py --summary benchmarks/results/impact_ensemble.jsonl \\
        --summary-to docs/impact-ensemble.md --figure docs/impact-ensemble.png

An ensemble folder (``jsph ensemble``: ``member_KKK.h5`` and ``ensemble.json``) holds runs of the
impact flume that differ by ρ0 × (1 + k 10⁻⁶). Each member's probes are read as the paper
reads its sensors (:func:`jsph.analysis.impact_pressure`: the first peak within 5 ms of
wetting, the plateau's median 5–25 ms after it, the pressure impulse over 50 ms) from the raw
per-step reading (``p_raw``) moving-averaged over a fixed time, ``--window-ms`` (default 0.6
ms: the paper's 5 δt at its δx = 2.5 mm), so that every δx is read through the same sensor
time; a window shorter than one step reads the raw record. Where the members recorded the end
wall's reaction (``--set reaction=end``), their probes' reading of it (``p_reaction_raw``:
:func:`jsph.observables.probes.reaction_reading`) is read the same way, recorded beside
(``probes_reaction``) and shown in rows and a panel of its own. Printed and recorded per probe: the
members' mean, standard deviation, least and largest value; per member its wall time and the
crest at the gauge nearest 2.8 m (a window's: its gauge). ``--summary`` writes the page of all records (a table per
δx and probe, against the measured 170 / 50 mbar at 73 mm) and the figure of the 73 mm probe:
each δx's band (least to largest over the members, each from its own impact) and mean.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np

MEASURED = {"first_peak": 170.0, "plateau": 50.0}  # mbar at 73 mm, Lu et al. (2021) sec. 5.4
PAPER_COMPUTED = (175.0, 265.0)  # mbar, the paper's computed first peaks at 73 mm
READINGS = ("t_impact", "first_peak", "plateau", "impulse", "max")
TRACE = (-0.005, 0.05)  # s about each member's impact: the stored trace of the 73 mm probe


class Reading(NamedTuple):
    """One way the probes read the wall: the record's key, the HDF5 series of its raw and
    averaged record, its label, and the member's key of its 73 mm trace."""

    key: str
    raw: str
    averaged: str
    label: str
    trace: str


READING_SERIES = (
    Reading("probes", "p_raw", "p", "fitted", "trace_73mm"),
    Reading("probes_reaction", "p_reaction_raw", "p_reaction", "reaction", "trace_73mm_reaction"),
)


def read_probe(g: dict, raw: str, averaged: str, height: float, dt: float, window_s: float) -> tuple[dict, dict | None]:
    """One probe's readings from its ``raw`` record (or ``averaged``, for files without it),
    moving-averaged over ``window_s``: (the readings, the trace about the impact at 73 mm or None)."""
    from jsph import analysis

    p = analysis.sensor_average(g.get(raw, g[averaged]), dt, window_s)
    rd = analysis.impact_pressure(g["t"], p)
    out = {"height_mm": round(1000 * float(height), 3), **{key: float(rd[key]) for key in READINGS}}
    trace = None
    if abs(height - 0.073) < 1e-9 and np.isfinite(rd["t_impact"]):
        near = (g["t"] >= rd["t_impact"] + TRACE[0]) & (g["t"] <= rd["t_impact"] + TRACE[1])
        trace = {"t": (g["t"][near] - rd["t_impact"]).tolist(), "p": p[near].tolist()}
    return out, trace


def read_member(path: Path, window_s: float) -> dict:
    """One member's probe readings (:func:`jsph.analysis.impact_pressure`, pressures in Pa,
    times in s) in each reading it recorded (:data:`READING_SERIES`), its 73 mm probe's trace
    about its impact, and its crest at the gauge nearest 2.8 m."""
    from jsph import analysis
    from jsph.io import read_attrs, read_series

    attrs = read_attrs(str(path))
    dt = float(attrs["dt"])
    probes = read_series(str(path), "probes")
    height = dict(zip(sorted(probes), attrs["config"]["probes"]))  # P1, P2, ... in the config's order
    readings = {}
    for rd in READING_SERIES:
        names = [n for n in sorted(probes) if rd.raw in probes[n] or rd.averaged in probes[n]]
        if not names:
            continue
        read = [read_probe(probes[n], rd.raw, rd.averaged, height[n], dt, window_s) for n in names]
        readings[rd.key] = {n: r[0] for n, r in zip(names, read)}
        readings[rd.trace] = next((r[1] for r in read if r[1] is not None), None)
    gauges = read_series(str(path), "gauges")
    near_28 = min(gauges, key=lambda key: abs(gauges[key]["attrs"]["x"] - 2.8))
    _, crest = analysis.crest(gauges[near_28]["t"], gauges[near_28]["eta"])
    return {
        "rho0": float(attrs["config"]["rho0"]),
        "status": str(attrs["status"]),
        "steps": int(attrs["steps"]),
        "wall_time_s": float(attrs["wall_time_s"]),
        "dt": dt,
        "average_steps": max(1, int(round(window_s / dt))),
        "crest_x": float(gauges[near_28]["attrs"]["x"]),
        "crest_m": float(crest),
        **readings,
    }


def record(folder: str, window_s: float, command: str, driven_by: float | None = None, note: str = "") -> dict:
    """The record of one ensemble folder: its members' readings and, per probe and reading,
    the statistics over the members; for twins of a nested window, its start and the δx of
    the run that drives it (``driven_by``, m); ``note``: what the record's reader must know
    that the files do not say (printed under the summary's tables)."""
    from jsph import provenance
    from jsph.analysis import spread
    from jsph.io import read_attrs

    folder = Path(folder)
    meta = json.loads((folder / "ensemble.json").read_text())
    files = sorted(folder.glob("member_*.h5"))
    if not files:
        raise SystemExit(f"{folder}: no member_KKK.h5 (a folder of 'jsph ensemble impact --twins N --out-dir DIR')")
    members = [read_member(p, window_s) for p in files]
    first = read_attrs(str(files[0]))
    per_reading = {
        key: {
            name: {
                "height_mm": members[0][key][name]["height_mm"],
                **{q: spread([m[key][name][q] for m in members]) for q in READINGS},
            }
            for name in sorted(members[0][key])
        }
        for key in (rd.key for rd in READING_SERIES)
        if all(key in m for m in members)
    }
    return {
        "scene": meta["scene"],
        "dx": float(first["dx"]),
        "a": float(first["config"]["a"]),
        "n_particles": int(first["n_particles"]),
        "window_start": first["config"].get("window_start"),
        "driven_by_dx": driven_by,
        "window_ms": 1000 * window_s,
        "members": members,
        **per_reading,
        "crest": spread([m["crest_m"] for m in members]),
        "wall_time_s": spread([m["wall_time_s"] for m in members]),
        "ensemble_provenance": meta["provenance"],
        "provenance": provenance.record(command=command),
        **({"note": note} if note else {}),
    }


def run_label(r: dict) -> str:
    """'whole flume', or the nested window's start and the δx that drives it."""
    if r.get("window_start") is None:
        return "whole flume"
    return f"window from {r['window_start']:g} m, driven at {r['driven_by_dx']:g} m"


def _pm(s: dict, scale: float, digits: int = 0) -> str:
    if not s["n"]:
        return "–"
    f = f"{{:.{digits}f}}"
    mean, sd, lo, hi = (f.format(s[k] * scale) for k in ("mean", "sd", "min", "max"))
    return f"{mean} ± {sd} ({lo}–{hi})"


def summary(path: str, out: str, figure: str | None) -> None:
    """Writes the page ``out`` (and the figure ``figure``) from the records of ``path``."""
    from jsph.provenance import device_name

    recs = [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]
    recs.sort(
        key=lambda r: (
            -r["dx"],
            r.get("window_start") is not None,
            -(r.get("window_start") or 0.0),
            -(r.get("driven_by_dx") or 0.0),
        )
    )
    cmd = "python benchmarks/impact_ensemble.py --summary " + path + " --summary-to " + out
    cmd += f" --figure {figure}" if figure else ""
    lines = [
        "# The impact's wall pressure over round-off twins",
        "",
        f"Generated by `{cmd}` from the records `python benchmarks/impact_ensemble.py DIR --record "
        f"{path}` appends; do not edit by hand. Each folder is one `jsph ensemble impact --twins N "
        "--dx DX --t-end 9.5 --snapshot-every 9.5 --set cfl=1.0 --out-dir DIR`: N runs of the impact "
        "flume (h = 0.713 m, a = 0.0864 m, beach 1:14.85, wall at 14.5 m) that differ by ρ0 × (1 + k "
        "10⁻⁶), k = 0 … N − 1. A window's row (`sh benchmarks/window_ensemble.sh DIR DX COARSE N "
        "START`) holds N twins of the nested window from x_c = START, all driven by one whole-flume "
        "run at δx COARSE: at one δx they should be drawn from the whole flume's distribution "
        "(windows of commits before e50c836 filled their water over their own length, which at "
        "0.04 m put their columns up to half a column off the whole flume's). "
        "Each probe is read from its raw record moving-averaged over the same "
        "time at every δx (the window below), by `jsph.analysis.impact_pressure`: the first peak "
        "within 5 ms of wetting, the plateau (the median 5–25 ms after it), the pressure impulse over "
        "50 ms. Cells: mean ± standard deviation over the members (least–largest). Measured at 73 mm "
        f"(Lu et al. 2021, sec. 5.4): first peak {MEASURED['first_peak']:g} mbar, plateau "
        f"{MEASURED['plateau']:g} mbar; the paper computed {PAPER_COMPUTED[0]:g}–{PAPER_COMPUTED[1]:g} "
        "mbar at δx = 2.5 mm.",
        "",
        "Where the members recorded the end wall's reaction, the probes' reading of it (its normal "
        "load per particle spread along the wall by the kernel's σ and averaged over each sensor's "
        "face, [wall-loads.md](wall-loads.md#the-probes-reading-of-the-reaction)) has rows of its own, "
        "reading `reaction`; `fitted` is the wall pressure fitted from the particles.",
        "",
        "| δx (m) | run | members | probe | reading | first peak (mbar) | plateau (mbar) | impulse over 50 ms "
        "(Pa s) | impact time: mean (s), sd (ms) | sensor average (ms) | commit | date |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in recs:
        prov = r["ensemble_provenance"]
        commit = (prov.get("commit") or "?")[:7] + ("+" if prov.get("dirty") else "")
        for rd in READING_SERIES:
            for name, p in r.get(rd.key, {}).items():
                ti = p["t_impact"]
                sd_ms = "–" if ti["sd"] is None else f"{ti['mean']:.3f}, {1000 * ti['sd']:.1f}"
                lines.append(
                    f"| {r['dx']:g} | {run_label(r)} | {p['first_peak']['n']} | {name}, {p['height_mm']:g} mm | "
                    f"{rd.label} | {_pm(p['first_peak'], 0.01)} | {_pm(p['plateau'], 0.01)} | "
                    f"{_pm(p['impulse'], 1.0)} | {sd_ms} | {r['window_ms']:.2g} | {commit} | "
                    f"{prov.get('date', '')[:10]} |"
                )
    lines += [
        "",
        "| δx (m) | run | particles | members | crest at the gauge / a | wall s per run | device |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in recs:
        c, w = r["crest"], r["wall_time_s"]
        device = device_name(r["ensemble_provenance"]["device"])
        lines.append(
            f"| {r['dx']:g} | {run_label(r)} | {r['n_particles']:,} | {c['n']} | "
            f"{c['mean'] / r['a']:.3f} ± {c['sd'] / r['a']:.3f} at {r['members'][0]['crest_x']:g} m "
            f"| {w['mean']:.0f} ({w['min']:.0f}–{w['max']:.0f}) | {device} |"
        )
    notes = [(r, r["note"]) for r in recs if r.get("note")]
    if notes:
        lines.append("")
        lines += [f"- δx = {r['dx']:g} m, {run_label(r)} ({r['provenance']['date'][:10]}): {n}" for r, n in notes]
    if figure:
        lines += ["", f"![the 73 mm probe over the twins]({Path(figure).name})", ""]
        plot(recs, figure)
    Path(out).write_text("\n".join(lines) + "\n")
    print(f"wrote {out}" + (f" and {figure}" if figure else ""))


def plot(recs: list, path: str) -> None:
    """The 73 mm probe at each δx: the band from the least to the largest member (each from its
    own impact, on a common grid of 0.1 ms) and the members' mean, with the measured values; a
    second panel for the reaction's reading where a record has it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jsph.analysis import band

    panels = [rd for rd in READING_SERIES if any(m.get(rd.trace) for r in recs for m in r["members"])]
    fig, axes = plt.subplots(1, len(panels), figsize=(7 * len(panels), 4), squeeze=False)
    grid = np.arange(TRACE[0], TRACE[1], 1e-4)
    for ax, rd in zip(axes[0], panels):
        for k, r in enumerate(recs):
            traces = [m[rd.trace] for m in r["members"] if m.get(rd.trace)]
            if not traces:
                continue
            t, lo, mean, hi = band([(np.asarray(tr["t"]), np.asarray(tr["p"]) / 100.0) for tr in traces], grid)
            t = 1000 * t
            ax.fill_between(t, lo, hi, color=f"C{k}", alpha=0.25, lw=0)
            name = f"δx = {r['dx']:g} m, {run_label(r)}, {len(traces)} twins"
            ax.plot(t, mean, color=f"C{k}", lw=1.2, ls="-" if r.get("window_start") is None else "--", label=name)
        ax.axhline(MEASURED["first_peak"], color="k", ls=":", lw=0.8, label="measured first peak")
        ax.axhline(MEASURED["plateau"], color="k", ls="-.", lw=0.8, label="measured plateau")
        ax.axhspan(*PAPER_COMPUTED, color="0.85", zorder=0, label="the paper's computed first peaks")
        ax.set_title("fitted pressure" if rd.label == "fitted" else "the reaction's reading", fontsize=9)
        ax.set_xlabel("t − t_impact (ms), each member from its own impact")
        ax.set_ylabel("pressure at 73 mm (mbar)")
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folders", nargs="*", help="ensemble folders of 'jsph ensemble impact'")
    parser.add_argument("--window-ms", dest="window_ms", type=float, default=0.6, help="the sensor's averaging time")
    parser.add_argument("--driven-by", dest="driven_by", type=float, help="twins of a window: the driving run's δx (m)")
    parser.add_argument("--record", help="append each folder's record, with provenance, to this JSONL file")
    parser.add_argument("--summary", metavar="FILE.jsonl", help="read nothing: write --summary-to from records")
    parser.add_argument("--summary-to", dest="summary_to", default="docs/impact-ensemble.md")
    parser.add_argument("--figure", help="with --summary: the 73 mm probe's bands, a PNG")
    parser.add_argument("--note", default="", help="with --record: a remark kept in the records, shown by --summary")
    args = parser.parse_args(argv)
    if args.summary:
        summary(args.summary, args.summary_to, args.figure)
        return 0
    if not args.folders:
        parser.error("give ensemble folders (or --summary FILE.jsonl)")
    if not args.window_ms >= 0:
        parser.error(f"--window-ms {args.window_ms}: allowed >= 0")
    command = " ".join(["python", "benchmarks/impact_ensemble.py", *(argv if argv is not None else sys.argv[1:])])
    for folder in args.folders:
        rec = record(folder, 1e-3 * args.window_ms, command, args.driven_by, args.note)
        print(
            f"δx = {rec['dx']:g} m, {run_label(rec)}, {len(rec['members'])} members, sensor {rec['window_ms']:.2g} ms"
        )
        for rd in READING_SERIES:
            for name, p in rec.get(rd.key, {}).items():
                print(
                    f"  {name} ({p['height_mm']:g} mm, {rd.label}): first peak {_pm(p['first_peak'], 0.01)} mbar, "
                    f"plateau {_pm(p['plateau'], 0.01)} mbar, impulse {_pm(p['impulse'], 1.0, 1)} Pa s"
                )
        print(
            f"  crest at {rec['members'][0]['crest_x']:g} m {_pm(rec['crest'], 1000.0, 1)} mm; "
            f"wall time per run {_pm(rec['wall_time_s'], 1.0)} s"
        )
        if args.record:
            with open(args.record, "a") as f:
                f.write(json.dumps(rec) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
