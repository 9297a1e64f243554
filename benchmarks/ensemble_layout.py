"""An ensemble on one machine's cores: one process splitting each member's rows over them, or
one process per core, each running its own members whole.

    python benchmarks/ensemble_layout.py [--twins 2] [--processes 2] [--repeats 2] [--record FILE.jsonl]
        [-- ENSEMBLE ARGS]   # default: dam-break --dx 0.01 --t-end 0.1 --set c0_factor=20 --set cfl=1.2

Each layout runs ``jsph ensemble SCENE --twins N`` from a fresh process (the layouts
alternated, ``--repeats`` rounds), and the wall time of the whole ensemble (start to the
last process's exit, compilation included) is printed, with each member's own wall time
from its ``ensemble.json``:

- ``rows split``: one process, its CPU devices one per core (jsph's default), each member's
  fluid rows split over them, the members one after the other;
- ``processes``: P processes joined by ``jax.distributed`` on this host
  (``--coordinator 127.0.0.1:PORT``), each with one CPU device (``JSPH_CPU_DEVICES=1``),
  member k in process k mod P.

Whether the two layouts give the same records is printed too (member digests): a member on
one device sums its rows in one piece, so its float32 records may differ from the split
run's in the last bits.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time

DEFAULT = ["dam-break", "--dx", "0.01", "--t-end", "0.1", "--set", "c0_factor=20", "--set", "cfl=1.2"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_layout(layout: str, args: list, twins: int, processes: int, out_dir: str) -> dict:
    """Runs the ensemble in ``layout`` ("rows split" or "processes"); its wall time (s) and record."""
    cmd = [sys.executable, "-m", "jsph.cli", "ensemble", *args, "--twins", str(twins), "--out-dir", out_dir]
    env = {**os.environ, "JAX_PLATFORMS": "cpu"}
    t0 = time.perf_counter()
    if layout == "rows split":
        env.pop("JSPH_CPU_DEVICES", None)
        procs = [subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)]
    else:
        env["JSPH_CPU_DEVICES"] = "1"
        port = _free_port()
        extra = ["--processes", str(processes), "--coordinator", f"127.0.0.1:{port}"]
        procs = [
            subprocess.Popen(
                [*cmd, *extra, "--process-id", str(i)],
                env=env,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                text=True,
            )
            for i in range(processes)
        ]
    outs = [p.communicate()[0] for p in procs]
    wall = time.perf_counter() - t0
    if any(p.returncode for p in procs):
        raise SystemExit(f"{layout}: an ensemble process failed:\n" + "\n".join(o[-3000:] for o in outs))
    with open(os.path.join(out_dir, "ensemble.json")) as f:
        record = json.load(f)
    return {"wall_s": wall, "record": record}


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    rest = DEFAULT
    if "--" in argv:
        k = argv.index("--")
        argv, rest = argv[:k], argv[k + 1 :]
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--twins", type=int, default=2)
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--record", help="append the figures to this JSON-lines file")
    opts = parser.parse_args(argv)

    from jsph import provenance

    layouts = ("rows split", "processes")
    walls = {name: [] for name in layouts}
    members = {name: [] for name in layouts}
    digests = {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(opts.repeats):
            for name in layouts:
                out = run_layout(name, rest, opts.twins, opts.processes, os.path.join(tmp, f"{r}-{name}"))
                walls[name].append(out["wall_s"])
                members[name].append([m["wall_time_s"] for m in out["record"]["members"]])
                digests[name] = [m["digest"] for m in out["record"]["members"]]
                each = ", ".join(f"{w:.1f}" for w in members[name][-1])
                print(f"round {r + 1}, {name}: {out['wall_s']:.1f} s (members {each} s)", flush=True)
    med = {name: statistics.median(walls[name]) for name in layouts}
    same = digests["rows split"] == digests["processes"]
    print(f"\n{'layout':12s} {'wall s (median)':>16s}  runs")
    for name in layouts:
        print(f"{name:12s} {med[name]:16.1f}  {', '.join(f'{w:.1f}' for w in walls[name])}")
    print(f"processes / rows split: {med['rows split'] / med['processes']:.2f}x faster; same records: {same}")
    if opts.record:
        entry = {
            "benchmark": "ensemble_layout",
            "ensemble_args": rest,
            "twins": opts.twins,
            "processes": opts.processes,
            "wall_s": walls,
            "member_wall_s": members,
            "median_wall_s": med,
            "speedup": med["rows split"] / med["processes"],
            "same_records": same,
            **provenance.record(provenance.command_line()),
        }
        with open(opts.record, "a") as f:
            f.write(json.dumps(entry) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
