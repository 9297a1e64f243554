"""``docs/performance.md``, generated from the benchmark records (``jsph bench --summary``).

The records are the JSON lines ``jsph bench --json FILE.jsonl`` appends, one file per machine
kind (``benchmarks/results/cpu-2core.jsonl``), each with its provenance. The page holds, per
file, the newest record of each benchmark (case, size, list format, devices, whole run or
chunk) with the commit, date and device that made it, then every earlier record in a
history table, then the hand-kept account of what was tried (``benchmarks/attempts.md``,
keyed by commit).
"""

from __future__ import annotations

import json
from pathlib import Path


def read_records(path: Path) -> list:
    """The records of a ``.jsonl`` file, oldest first."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"--summary: {path} does not exist")
    out = []
    for k, line in enumerate(path.read_text().splitlines(), 1):
        if line.strip():
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError as e:
                raise ValueError(f"--summary: {path} line {k} is not JSON ({e.msg})") from None
    return sorted(out, key=lambda r: r.get("provenance", {}).get("date", ""))


def _settings(r: dict) -> str:
    """The scene keys a record's run set (``jsph bench --set``), e.g. ``kernel=wendland``; "" if none."""
    return ", ".join(f"{k}={v}" for k, v in sorted((r.get("overrides") or {}).items()))


def _key(r: dict) -> tuple:
    return (r["case"], r["n_particles"], r["format"], r.get("row_devices"), r.get("sim_time") is not None, _settings(r))


def _g(v, spec: str) -> str:
    return "–" if v is None else format(v, spec)


COLUMNS = (
    ("case", lambda r: r["case"] + (f", whole run to {r['sim_time']:g} s" if r.get("sim_time") else "")),
    ("set", lambda r: _settings(r) or "–"),
    ("N", lambda r: f"{r['n_particles']:,}"),
    ("list", lambda r: r["format"]),
    ("devices", lambda r: _g(r.get("row_devices"), "d")),
    ("s / RK4 step", lambda r: _g(r.get("s_per_step"), ".4g")),
    ("pairs/s", lambda r: _g(r.get("pair_interactions_per_s"), ".3g")),
    ("force pass pairs/s", lambda r: _g(r.get("force_pass_pairs_per_s"), ".3g")),
    ("wall s / sim s", lambda r: _g(r.get("wall_s_per_sim_s"), ".4g")),
    ("rebuilds", lambda r: _g(r.get("rebuilds"), "d")),
    ("chunk kB / particle", lambda r: _g(r.get("chunk_mem_per_particle_kb"), ".3g")),
    ("commit", lambda r: (r.get("provenance", {}).get("commit") or "–")[:7]),
    ("date", lambda r: r.get("provenance", {}).get("date", "–")[:10]),
)


def _table(records: list) -> list:
    lines = ["| " + " | ".join(c for c, _ in COLUMNS) + " |", "|" + " --- |" * len(COLUMNS)]
    lines += ["| " + " | ".join(fn(r) for _, fn in COLUMNS) + " |" for r in records]
    return lines


def _device(d: dict) -> str:
    if d.get("platform") == "cpu":
        return f"cpu, {d.get('cpu_model')}, {d.get('cpu_cores')} cores as {d.get('device_count')} JAX device(s)"
    return f"{d.get('platform')} ({d.get('device_kind')})"


def _pct(v) -> str:
    return "–" if v is None else f"{100 * v:+.1f} %"


def error_against_cost(records: list, reference: dict | None) -> list:
    """The soliton's error against its cost: each whole soliton run's wall time, crest at 2 m
    and celerity error (newest record per δx), beside the reference code's rows."""
    runs = {}
    for r in records:
        if r["case"] == "soliton" and r.get("sim_time") and r.get("crest_2m_over_a") is not None:
            runs[(r["dx"], r.get("row_devices"), _settings(r))] = r
    if not runs:
        return []
    lines = [
        "",
        "### The soliton's error against its cost",
        "",
        "A whole run of the soliton flume (a/h = 0.25, h = 0.1 m, 5 m) from rest: the crest at 2 m over a "
        "(a sech² fitted over its passage) and the celerity's error against √(g(h + a)) (Lu et al. 2021, "
        "eq. 16) from the crest times at the gauges 0.5–2 m, read off the run's own records "
        "(`jsph bench soliton --format cells --sim-time 3.5 --dx DX`).",
        "",
        "| code | δx (m) | particles over h | N | wall s (run) | wall s / sim s | crest at 2 m / a | celerity "
        "| commit |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for (dx, _, settings), r in sorted(runs.items(), key=lambda kv: (-kv[0][0], kv[0][2])):
        wall = r["wall_s_per_sim_s"] * r["sim_time"]
        code = f"jsph ({settings})" if settings else "jsph"
        lines.append(
            f"| {code} | {dx:g} | {0.1 / dx:.0f} | {r['n_particles']:,} | {wall:.0f} | {r['wall_s_per_sim_s']:.4g} | "
            f"{r['crest_2m_over_a']:.3f} | {_pct(r.get('celerity_error'))} | "
            f"{(r.get('provenance', {}).get('commit') or '–')[:7]} |"
        )
    if reference:
        for row in reference.get("rows", []):
            if row["case"] != "soliton":
                continue
            lines.append(
                f"| {reference['code']} | {row['dx']:g} | {0.1 / row['dx']:.0f} | – | {row['wall_s']:.0f} | "
                f"{row['wall_s'] / row['sim_time']:.4g} | {_g(row.get('crest_2m_over_a'), '.3f')} | "
                f"{_pct(row.get('celerity_error'))} | – |"
            )
        lines += ["", f"{reference['code']} ({reference['build']}): {reference['source']}; {reference['device']}."]
        for row in reference.get("rows", []):
            if row["case"] == "dam-break":
                lines.append(
                    f"Its dam break ({row['what']}; {row['scheme']}, {row['steps']:,} steps): "
                    f"{row['wall_s']:g} s, {row['wall_s_per_sim_s']:g} wall s per simulated s."
                )
    return lines


def write_summary(paths: list, out: Path, attempts: Path | None = None, reference: Path | None = None) -> None:
    """Writes ``out`` from the record files ``paths``, the account ``attempts`` and another
    code's figures ``reference`` (a JSON file, see ``benchmarks/results/dualsphysics.json``)."""
    out = Path(out)
    lines = [
        "# Performance",
        "",
        "Generated by `jsph bench --summary "
        + " ".join(str(p) for p in paths)
        + f" --summary-to {out}"
        + (f" --attempts {attempts}" if attempts else "")
        + (f" --reference {reference}" if reference else "")
        + "` from the",
        "benchmark records; do not edit by hand. Each record comes from `jsph bench ... --json FILE.jsonl`",
        "and carries its commit, versions, command, date and device (`provenance`). `s / RK4 step` is one",
        "step of four right-hand sides, the neighbour update and the checks; `pairs/s` counts the fluid",
        "rows' pairs × 4 stages per step; `force pass` is one right-hand side timed alone; a whole run",
        "(`--sim-time T`) is timed from rest with its rebuilds and host round trips.",
    ]
    for path in paths:
        records = read_records(Path(path))
        newest = {}
        for r in records:
            newest[_key(r)] = r
        latest = sorted(newest.values(), key=lambda r: (r["case"], r["n_particles"], r["format"]))
        older = [r for r in records if newest[_key(r)] is not r]
        devices = sorted({_device(r.get("provenance", {}).get("device", {})) for r in latest})
        lines += ["", f"## {Path(path).stem}", "", "Devices of the newest records: " + "; ".join(devices) + ".", ""]
        lines += _table(latest)
        commands = sorted({r.get("provenance", {}).get("command", "") for r in latest})
        lines += ["", "Commands that made them:", ""] + [f"- `{c}`" for c in commands if c]
        notes = sorted({r.get("provenance", {}).get("reconstructed") or "" for r in records} - {""})
        if notes:
            lines += ["", "Records whose provenance was reconstructed from the commit that added them:", ""]
            lines += [f"- {n}" for n in notes]
        lines += error_against_cost(records, json.loads(Path(reference).read_text()) if reference else None)
        if older:
            lines += ["", f"### Earlier records ({len(older)})", ""] + _table(older[::-1])
    if attempts is not None:
        text = Path(attempts).read_text().strip()
        lines += ["", "## What was tried, and what did not help", ""]
        lines += [f"Kept by hand in `{attempts}`, keyed by commit.", "", text]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
