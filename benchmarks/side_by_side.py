"""One `jsph` command run with an older commit's code and with this checkout's, alternated.

A speed target is a ratio between two commits measured in one sitting on one machine, so
that no machine's speed enters it. This script checks the older commit out in a git worktree
beside the checkout (``../wt-REV``, made if missing), runs the same ``jsph`` command (a
``jsph bench``, whose records it reads, or any other, whose wall time it takes) with each
code in turn (old, new, old, new, …; each a fresh process, so each compiles), reads
the records the command writes, and prints the median of each measure and the ratio
old / new (> 1: the new code is faster)::

    python benchmarks/side_by_side.py --old 6bf4996 --repeats 3 \\
        --record benchmarks/results/side_by_side.jsonl -- \\
        bench dam-break --format cells --cfl 1.2 --sim-time 0.6

``--new-set KEY=VALUE`` (repeatable) adds ``--set KEY=VALUE`` to the newer code's command only:
the older commit's defaults against a choice of the newer code's (e.g. ``kernel=wendland``),
still in one sitting.

Which code runs is set by ``PYTHONPATH`` (the checkout's own editable install is shadowed by
it), so the older commit needs no install of its own.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MEASURES = ("wall_s_per_sim_s", "s_per_step", "force_pass_s", "rebuild_s", "wall_s")


def worktree(rev: str) -> Path:
    """The worktree of commit ``rev`` beside the checkout, made if missing."""
    commit = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "--short", rev], capture_output=True, text=True, check=True
    ).stdout.strip()
    path = ROOT.parent / f"wt-{commit}"
    if not path.exists():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "-f", str(path), commit], check=True)
    return path


def read_records(path: Path) -> list[dict]:
    """The records an older or newer ``jsph bench --json`` wrote: a JSON list or JSON lines."""
    text = path.read_text().strip()
    if not text:
        return []
    try:
        data = json.loads(text)
        return data if isinstance(data, list) else [data]
    except json.JSONDecodeError:
        return [json.loads(line) for line in text.splitlines() if line.strip()]


def run_once(code: Path, jsph_args: list[str]) -> list[dict]:
    """Runs ``jsph ARGS`` with the package at ``code`` in a scratch folder. Returns the
    records of ``jsph bench ... --json F``; for any other command one record of its wall
    time (``wall_s``, the process's, compilation included)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "records.jsonl"
        env = {**os.environ, "PYTHONPATH": str(code)}
        cmd = [sys.executable, "-c", "import sys; from jsph.cli import main; sys.exit(main())"]
        bench = jsph_args[0] == "bench"
        t0 = time.perf_counter()
        subprocess.run([*cmd, *jsph_args, *(["--json", str(out)] if bench else [])], env=env, cwd=tmp, check=True)
        wall = time.perf_counter() - t0
        if bench:
            return read_records(out)
        return [{"case": jsph_args[0], "format": "-", "n_particles": 0, "wall_s": wall}]


def medians(runs: list[list[dict]]) -> list[dict]:
    """Per record position (one per case and format), the median of each measure over runs."""
    out = []
    for rows in zip(*runs):
        row = {"case": rows[0]["case"], "format": rows[0]["format"], "n_particles": rows[0]["n_particles"]}
        for key in MEASURES:
            values = [r[key] for r in rows if r.get(key) is not None]
            if values:
                row[key] = statistics.median(values)
                row[key + "_all"] = values
        out.append(row)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--old", required=True, help="the older commit (any git revision)")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each code, alternated (default 3)")
    parser.add_argument("--record", help="append the comparison, with provenance, to this JSONL file")
    parser.add_argument(
        "--new-set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a --set added to the newer code's command only (repeatable)",
    )
    parser.add_argument("jsph_args", nargs=argparse.REMAINDER, help="-- then the jsph command, e.g. bench dam-break")
    args = parser.parse_args(argv)
    jsph_args = args.jsph_args[1:] if args.jsph_args[:1] == ["--"] else args.jsph_args
    if not jsph_args:
        parser.error("jsph_args: give the jsph command after --, e.g. -- bench dam-break --sim-time 0.6")
    if args.repeats < 1:
        parser.error(f"--repeats {args.repeats}: must be at least 1")
    old_code = worktree(args.old)
    new_args = [*jsph_args, *(a for kv in args.new_set for a in ("--set", kv))]
    runs = {"old": [], "new": []}
    for i in range(args.repeats):
        for which, code, cmd in (("old", old_code, jsph_args), ("new", ROOT, new_args)):
            print(f"[{i + 1}/{args.repeats}] {which}: jsph {' '.join(cmd)}", flush=True)
            runs[which].append(run_once(code, cmd))
    old, new = medians(runs["old"]), medians(runs["new"])
    print(f"\nmedians of {args.repeats} alternated runs; ratio = old / new (> 1: faster now)")
    print(f"{'case':10s} {'format':6s} {'N':>8s} {'measure':18s} {'old':>10s} {'new':>10s} {'ratio':>7s}")
    for o, n in zip(old, new):
        for key in MEASURES:
            if key in o and key in n:
                ratio = o[key] / n[key]
                n[key + "_ratio"] = ratio
                print(
                    f"{o['case']:10s} {o['format']:6s} {o['n_particles']:8d} {key:18s} "
                    f"{o[key]:10.4g} {n[key]:10.4g} {ratio:7.3f}"
                )
    if args.record:
        from jsph.cli import write_records

        old_commit = subprocess.run(
            ["git", "-C", str(old_code), "rev-parse", "HEAD"], capture_output=True, text=True, check=True
        ).stdout.strip()
        entry = {"old_commit": old_commit, "repeats": args.repeats, "jsph_command": ["jsph", *jsph_args]}
        if args.new_set:
            entry["new_jsph_command"] = ["jsph", *new_args]
        write_records(args.record, [{**entry, "old": old, "new": new}])
        print(f"appended to {args.record}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
