"""Command line: ``jsph run``, ``ensemble``, ``plot``, ``export``, ``scenes``, ``bench``, ``calibrate``,
``validate``."""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

from jsph.config import ConfigError, parse_assignment


def _overrides(args) -> dict:
    over = {}
    for item in args.set or []:
        k, v = parse_assignment(item)
        over[k] = v
    for key in ("dx", "t_end", "snapshot_every", "dtype"):
        v = getattr(args, key, None)
        if v is not None:
            over[key] = v
    return over


def cmd_run(args) -> int:
    import jax

    over = _overrides(args)
    if args.resume:
        from jsph.io import check_run_file, read_attrs

        check_run_file(args.resume, "--resume")
        if args.scene or set(over) - {"t_end"}:
            raise ConfigError("--resume FILE.h5 continues that run as it was configured; give only --t-end with it")
        attrs = read_attrs(args.resume)
        args.scene = attrs["scene"]
        if attrs["config"]["dtype"] == "float64":
            jax.config.update("jax_enable_x64", True)
    elif not args.scene:
        raise ConfigError("jsph run needs a SCENE (see 'jsph scenes') or --resume FILE.h5")
    elif over.get("dtype") == "float64":
        jax.config.update("jax_enable_x64", True)
    from tqdm import tqdm

    from jsph import runner, scenes

    out = args.resume or args.out or f"{args.scene}.h5"
    window = None
    if args.coarse:
        if args.resume or over.get("window_start") is None:
            raise ConfigError("--coarse FILE.h5 drives a nested window: give --set window_start=X (m) with it")
        from jsph import window as win

        stroke = str(Path(out).with_suffix(".stroke.csv"))
        window = win.coupling(args.coarse, float(over["window_start"]), stroke, over.get("window_t0"))
        over = {**over, "window_stroke": window["window_stroke"], "window_t0": window["window_t0"]}
        over.setdefault("t_end", window["t_end"])
    setup = runner.resume_setup(args.resume, over.get("t_end")) if args.resume else scenes.build(args.scene, over)
    n_steps = int(round(setup.t_end / setup.dt))
    print(
        f"jsph run {args.scene}: {setup.model.n_fluid} particles, {setup.model.n_ghosts} ghosts, "
        f"dx = {setup.dx:g} m, dt = {setup.dt:.3g} s, c0 = {setup.c0:.3g} m/s, {n_steps} steps -> {out}"
        + (" (resumed)" if args.resume else ""),
        file=sys.stderr,
    )
    if window is not None:
        print(win.describe(setup, window), file=sys.stderr)
    bar = tqdm(total=n_steps, unit="step", file=sys.stderr, dynamic_ncols=True)

    def progress(t, step, n, sps):
        bar.update(step - bar.n)
        bar.set_postfix_str(f"t = {t:.4f} s, {sps:.0f} steps/s")

    try:
        res = runner.run(setup, out=out, progress=progress, resume=bool(args.resume))
    except KeyboardInterrupt:
        bar.close()
        print(
            f"interrupted; {out} keeps what was computed (status 'interrupted'); "
            f"continue with: jsph run --resume {out}",
            file=sys.stderr,
        )
        return 130
    bar.close()
    if window is not None:
        win.mark(out, args.coarse, setup, window)
    print(f"{res.status}: t = {res.t:.4g} s, {res.steps} steps in {res.wall_time_s:.1f} s", file=sys.stderr)
    if res.failure:
        print(res.failure, file=sys.stderr)
    if args.plot:
        from jsph.plot import plot_series, plot_snapshots

        for p in plot_snapshots(out) + plot_series(out):
            print(p)
    return 0 if res.status == "completed" else 3


def _impact_line(q: dict) -> str:
    """One probe's impact readings over an ensemble (``ensemble.impact_spread``), in mbar and Pa s."""

    def part(what, key, scale, unit):
        sp = q[key]
        if not sp["n"]:
            return f"{what} -"
        return f"{what} {sp['mean'] * scale:.4g} ± {sp['sd'] * scale:.3g} {unit}"

    if not q["t_impact"]["n"]:
        return "not wetted in any member"
    parts = [part("first peak", "first_peak", 0.01, "mbar"), part("plateau", "plateau", 0.01, "mbar")]
    parts += [part("impulse over 50 ms", "impulse", 1.0, "Pa s"), part("wetted at", "t_impact", 1.0, "s")]
    return ", ".join(parts) + f" over {q['t_impact']['n']} members"


def cmd_ensemble(args) -> int:
    from jsph import ensemble

    # joins the processes before JAX starts its backends
    ensemble.initialize(args.coordinator, args.processes, args.process_id, args.distributed)
    over = _overrides(args)
    if over.get("dtype") == "float64":
        import jax

        jax.config.update("jax_enable_x64", True)
    if (args.twins is None) == (args.sweep is None):
        raise ConfigError("jsph ensemble needs one of --twins N or --sweep KEY=V1,V2,...")
    if args.twins is not None:
        configs = ensemble.twins(over, args.twins)
    else:
        key, values = parse_assignment(args.sweep)
        if isinstance(values, str):  # KEY=V1,V2,...: each value read as --set reads one
            values = [parse_assignment(f"{key}={v}")[1] for v in values.split(",") if v.strip()]
        configs = ensemble.sweep(over, key, values if isinstance(values, list) else [values])

    def progress(k, res):
        print(f"member {k}: {res.status}, t = {res.t:.4g} s, {res.steps} steps in {res.wall_time_s:.1f} s", flush=True)

    rec = ensemble.run(args.scene, configs, args.out_dir, progress, resume=args.resume)
    if rec["processes"] == 1 or args.process_id in (None, 0):
        for label, s in rec["spread"].items():
            print(f"{label}: maximum {s['mean']:.6g} ± {s['sd']:.3g} over {s['members']} members")
        for label, q in rec.get("impacts", {}).items():
            print(f"impact at {label}: " + _impact_line(q))
        print(f"{len(rec['members'])} members -> {args.out_dir}/ensemble.json")
    return 0


def cmd_plot(args) -> int:
    from jsph.io import check_run_file
    from jsph.plot import plot_series, plot_snapshots

    check_run_file(args.file, "jsph plot")
    if args.exaggerate <= 0:
        raise ConfigError(f"--exaggerate {args.exaggerate}: allowed a number > 0")
    if args.xlim and not args.xlim[0] < args.xlim[1]:
        raise ConfigError(f"--xlim {args.xlim[0]} {args.xlim[1]}: allowed X0 < X1 (m)")
    snaps = plot_snapshots(args.file, args.times, args.out_dir, exaggerate=args.exaggerate, xlim=args.xlim)
    for p in snaps + plot_series(args.file, args.out_dir):
        print(p)
    return 0


def cmd_export(args) -> int:
    from jsph.export import write_xdmf

    print(write_xdmf(args.file, args.out))
    return 0


def cmd_scenes(args) -> int:
    from jsph.scenes import BROKEN_SCENES, SCENES, describe, load

    if args.name:
        sc = load(args.name)
        for line in describe(sc):
            print(line)
        _print_schema(sc)
        return 0
    for sd in SCENES.values():
        pieces = ", ".join(
            [f"terms {'+'.join(sd.terms)}", f"walls {'/'.join(sd.wall_names)}"]
            + ([f"wave maker {sd.wave_maker['kind']}"] if sd.wave_maker else [])
            + (["damping zone"] if sd.damping else [])
            + ([f"observables {'/'.join(sd.observables)}"] if sd.observables else [])
        )
        print(f"{sd.name}: {sd.description}\n  [{pieces}]")
        _print_schema(sd)
        print()
    for name, error in BROKEN_SCENES.items():
        print(f"{name}: does not read: {error}\n")
    return 0


def _print_schema(sc) -> None:
    for p in sc.schema().values():
        unit = "" if p.unit in ("", "-") else f" ({p.unit})"
        default = sc.derived[p.name] if p.default is None and p.name in sc.derived else p.default
        print(f"  {p.name}{unit} = {default!r}: {p.doc}; {p.range_text()}")


def _summary(args, write) -> int:
    """``--summary``: rewrite a docs page from existing records, running nothing."""
    if args.cases:
        raise ConfigError("--summary rewrites a page from existing records: give no CASE with it")
    try:
        write()
    except (FileNotFoundError, ValueError) as e:
        raise ConfigError(str(e)) from None
    print(f"summary: {args.summary_to}")
    return 0


BENCH_CASES = ("block", "block-jaxmd", "dam-break", "soliton", "impact")


def cmd_bench(args) -> int:
    from jsph import bench

    unknown = [c for c in args.cases if c not in BENCH_CASES]
    if unknown:
        raise ConfigError(f"jsph bench {unknown[0]!r}: allowed {', '.join(BENCH_CASES)}")

    if args.summary:
        from jsph import perf_report

        return _summary(
            args, lambda: perf_report.write_summary(args.summary, args.summary_to, args.attempts, args.reference)
        )

    records = bench.main(
        args.cases or ["block"],
        n=args.n,
        dx=args.dx,
        steps=args.steps,
        formats=args.format,
        cfl=args.cfl,
        sim_time=args.sim_time,
        overrides=dict(map(parse_assignment, args.set or [])),
    )
    if args.json:
        write_records(args.json, records)
    return 0


def write_records(path: str, records: list) -> None:
    """Each benchmark record with its provenance (:func:`jsph.provenance.record`): appended, a
    line each, to a ``.jsonl`` file (one per machine kind, as ``benchmarks/results/`` keeps
    them), or written as one JSON list to any other name."""
    from jsph import provenance

    made = provenance.record()
    records = [{**r, "provenance": made} for r in records]
    if path.endswith(".jsonl"):
        with open(path, "a") as fh:
            for r in records:
                fh.write(json.dumps(r) + "\n")
    else:
        with open(path, "w") as fh:
            json.dump(records, fh, indent=1)


def cmd_validate(args) -> int:
    from jsph import validate as val

    if args.summary:
        return _summary(args, lambda: val.write_summary(args.summary, args.summary_to))
    settings = _overrides(args)
    from jsph.scenes import NUMERICS

    unknown = sorted(set(settings) - set(NUMERICS))
    if unknown:
        raise ConfigError(
            f"jsph validate --set {', '.join(unknown)}: every case's runs take numerics keys only; "
            f"allowed {', '.join(sorted(NUMERICS))}"
        )
    for k, v in settings.items():
        NUMERICS[k].check(v)  # a value out of range is named before any case runs
    command = "jsph validate " + " ".join(
        args.cases
        + ["--tier", args.tier, "--out", args.out]
        + (["--runs", args.runs] if args.runs else [])
        + [f"--set {item}" for item in args.set or []]
    )

    def progress(name, case, wall):
        print(f"{name}: {'passed' if val.case_passed(case) else 'FAILED'} ({wall:.0f} s)", flush=True)

    try:
        cases = val.validate(
            args.cases,
            args.tier,
            args.out,
            command=command.strip(),
            progress=progress,
            runs=args.runs,
            settings=settings,
        )
    except ValueError as e:
        raise ConfigError(str(e)) from None
    failed = [c.name for c in cases if not val.case_passed(c)]
    print(f"report: {args.out}/report.md; " + (f"failed: {', '.join(failed)}" if failed else "every case passed"))
    return 1 if failed else 0


def _pairs(text: str | None, what: str) -> dict:
    out = {}
    for item in (text or "").split(","):
        if item.strip():
            if "=" not in item:
                raise ConfigError(f"{what} {text!r}: expected KEY=VALUE[,KEY=VALUE ...]")
            k, v = item.split("=", 1)
            try:
                out[k.strip()] = float(v)
            except ValueError:
                raise ConfigError(f"{what} {text!r}: {v!r} is not a number") from None
    return out


def _traces(cal, paths: list, gauges: list):
    """The traces of ``--trace`` (each file once or more) and ``--trace-gauge`` (a column or
    gauge name each): one file with several names is read once per name; several files
    pair with the names in order (or take their ``eta`` column / need no name)."""
    if len(paths) == 1:
        if len(gauges) > 1:
            return [cal.read_trace(paths[0], g) for g in gauges]
        return cal.read_trace(paths[0], *gauges[:1])
    if gauges and len(gauges) != len(paths):
        raise ConfigError(
            f"--trace-gauge: {len(gauges)} names for {len(paths)} --trace files; give one per file or none"
        )
    return [cal.read_trace(p, gauges[k] if gauges else None) for k, p in enumerate(paths)]


def cmd_calibrate(args) -> int:
    import jax

    over = _overrides(args)
    if over.get("dtype") == "float64":
        jax.config.update("jax_enable_x64", True)
    from tqdm import tqdm

    from jsph import calibrate as cal

    trace = _traces(cal, args.trace, args.trace_gauge or [])
    gauge_x = [x for group in args.gauge_x for x in group]
    n_traces = len(trace) if isinstance(trace, list) else 1
    if len(gauge_x) != n_traces:
        raise ConfigError(f"--gauge-x: {len(gauge_x)} positions for {n_traces} traces; give one per trace")
    from jsph import scenes

    given = tuple(p.strip() for p in args.fit.split(",") if p.strip()) if args.fit else None
    bounds = {}
    for item in args.bounds or []:
        name, _, pair = item.partition("=")
        lo, sep, hi = pair.partition(":")
        try:
            bounds[name.strip()] = (float(lo), float(hi))
        except ValueError:
            raise ConfigError(f"--bounds {item}: allowed NAME=LO:HI, e.g. h=0.2:0.24") from None
        if not sep:
            raise ConfigError(f"--bounds {item}: allowed NAME=LO:HI, e.g. h=0.2:0.24")
    fit_params, _, bounds = cal.fit_settings(scenes.load(args.scene), given, None, bounds)
    bar = tqdm(total=args.max_iterations * (args.rebuilds + 1), unit="it", file=sys.stderr, dynamic_ncols=True)

    def progress(k, loss, theta):
        bar.update(1)
        bar.set_postfix_str(f"loss = {loss:.3g} m², " + ", ".join(f"{n} = {theta[n]:.5g}" for n in fit_params))

    result = cal.fit(
        trace,
        args.scene,
        gauge_x=gauge_x if len(gauge_x) > 1 else gauge_x[0],
        noise=[x for group in args.noise for x in group] if args.noise else None,
        init=_pairs(args.init, "--init"),
        fit_params=fit_params,
        bounds=bounds,
        overrides=over,
        window=tuple(args.window) if args.window else (None, None),
        method=args.method,
        mode=args.mode,
        line_search=args.line_search,
        max_iterations=args.max_iterations,
        progress=progress,
        rebuilds=args.rebuilds,
    )
    bar.close()
    summary = result.to_json()
    keys = ("params", "stderr", "stderr_correlated", "effective_samples", "rms_residual", "iterations", "wall_time_s")
    keys += ("at_bounds", "unconstrained", "variance_inflation")
    print(json.dumps({k: summary[k] for k in keys}))
    from jsph import provenance

    made = provenance.record()
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({**summary, "provenance": made}, fh, indent=1)
    if args.out:
        paths = args.trace[0] if len(args.trace) == 1 else json.dumps(args.trace)
        result.write_hdf5(args.out, trace=paths, scene=args.scene, provenance=json.dumps(made))
    return 0


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="jsph", description="JAX weakly compressible SPH for water waves")
    sub = ap.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a scene and write an HDF5 file")
    r.add_argument("scene", nargs="?", help="scene name (see 'jsph scenes'); omit with --resume")
    r.add_argument("--resume", metavar="FILE.h5", help="continue an interrupted run from its checkpoint")
    r.add_argument("--dx", type=float, help="particle spacing (m)")
    r.add_argument("--t-end", dest="t_end", type=float, help="simulated time (s)")
    r.add_argument("--snapshot-every", dest="snapshot_every", type=float, help="snapshot interval (s)")
    r.add_argument("--dtype", choices=("float32", "float64"))
    r.add_argument("--set", action="append", metavar="KEY=VALUE", help="any scene or numerics key")
    r.add_argument("--out", metavar="FILE.h5")
    r.add_argument(
        "--coarse",
        metavar="FILE.h5",
        help="a coarser run of the whole flume driving this one's window (--set window_start=X; its gauge at X)",
    )
    r.add_argument("--plot", action="store_true", help="also write PNGs of the run")
    r.set_defaults(func=cmd_run)

    e = sub.add_parser(
        "ensemble", help="run a scene's round-off twins or a parameter sweep, over processes (jax.distributed)"
    )
    e.add_argument("scene", help="scene name (see 'jsph scenes')")
    e.add_argument("--twins", type=int, metavar="N", help="N round-off twins, ρ0 × (1 + k 1e-6)")
    e.add_argument("--sweep", metavar="KEY=V1,V2,...", help="one member per value of a scene key")
    e.add_argument("--out-dir", dest="out_dir", default="ensemble", help="member_KKK.h5 and ensemble.json")
    e.add_argument("--dx", type=float, help="particle spacing (m)")
    e.add_argument("--t-end", dest="t_end", type=float, help="simulated time (s)")
    e.add_argument("--snapshot-every", dest="snapshot_every", type=float, help="snapshot interval (s)")
    e.add_argument("--dtype", choices=("float32", "float64"))
    e.add_argument("--set", action="append", metavar="KEY=VALUE", help="any scene or numerics key")
    e.add_argument(
        "--resume",
        action="store_true",
        help="read the members whose run file in --out-dir is complete, continue the interrupted ones",
    )
    e.add_argument("--processes", type=int, help="processes of the ensemble (jax.distributed), one command each")
    e.add_argument("--process-id", dest="process_id", type=int, help="this process's index, 0 … P-1")
    e.add_argument("--coordinator", metavar="HOST:PORT", help="process 0's address, the same for every process")
    e.add_argument(
        "--distributed", action="store_true", help="take the processes from the job scheduler (Slurm, Open MPI)"
    )
    e.set_defaults(func=cmd_ensemble)

    p = sub.add_parser(
        "plot", help="PNGs of particles coloured by pressure, and of gauges, probes, run-up and wall load"
    )
    p.add_argument("file")
    p.add_argument("--times", type=float, nargs="+", help="times (s); default: four spread over the run")
    p.add_argument("--out-dir")
    p.add_argument(
        "--exaggerate", type=float, default=1.0, metavar="F", help="vertical exaggeration of the particle pictures"
    )
    p.add_argument("--xlim", type=float, nargs=2, metavar=("X0", "X1"), help="draw only x in [X0, X1] (m)")
    p.set_defaults(func=cmd_plot)

    e = sub.add_parser("export", help="an XDMF file beside FILE.h5, so ParaView opens the snapshots as a time series")
    e.add_argument("file")
    e.add_argument("--out", metavar="FILE.xdmf")
    e.set_defaults(func=cmd_export)

    s = sub.add_parser("scenes", help="list scenes and their parameters, or say what one builds")
    s.add_argument("name", nargs="?", help="a scene name or a path to a scene file: its walls, fluid, terms, count")
    s.set_defaults(func=cmd_scenes)

    b = sub.add_parser("bench", help="throughput benchmark")
    b.add_argument("cases", nargs="*", metavar="CASE", help=f"of {', '.join(BENCH_CASES)} (default block)")
    b.add_argument("--n", type=int, nargs="+", help="particle counts for the block")
    b.add_argument("--dx", type=float, help="spacing for the scenes (m; dam break 0.01, soliton 0.01, impact 0.02)")
    b.add_argument("--steps", type=int, default=5)
    b.add_argument("--cfl", type=float, help="time step as CFL = δt c0 / ε (default: the scene's)")
    b.add_argument("--set", action="append", metavar="KEY=VALUE", help="a scene or numerics key for every case")
    b.add_argument(
        "--sim-time",
        type=float,
        metavar="T",
        help="time a whole run of the scenes from t = 0 to T (s), in chunks of --steps, rebuilds included",
    )
    b.add_argument(
        "--format",
        nargs="+",
        choices=["cells", "dense", "sparse"],
        default=["cells", "dense"],
        help="neighbour lists: jsph's cell list, jax-md's Dense and Sparse (the reference)",
    )
    b.add_argument("--json", metavar="FILE", help="records with provenance: appended to FILE.jsonl, else a JSON list")
    b.add_argument("--summary", nargs="+", metavar="FILE.jsonl", help="run nothing: write --summary-to from records")
    b.add_argument("--summary-to", dest="summary_to", default="docs/performance.md", metavar="FILE")
    b.add_argument("--attempts", metavar="FILE.md", help="the account of what was tried, included in the summary")
    b.add_argument(
        "--reference",
        metavar="FILE.json",
        help="another code's figures on the same cases (benchmarks/results/dualsphysics.json), shown beside jsph's",
    )
    b.set_defaults(func=cmd_bench)

    c = sub.add_parser(
        "calibrate",
        help="fit a solitary wave's (a, h), or a recorded paddle's gain and h, to gauge traces through SPH",
    )
    c.add_argument(
        "--trace",
        required=True,
        action="append",
        metavar="FILE",
        help="CSV (columns t, eta) or a jsph HDF5 file; again for another gauge's",
    )
    c.add_argument(
        "--trace-gauge",
        action="append",
        metavar="NAME",
        help="the gauge of an HDF5 trace (e.g. G1) or the column of a CSV one (default eta); again for more",
    )
    c.add_argument(
        "--scene",
        default="soliton",
        help="a scene with a Goring piston or a recorded paddle and still water below h (default soliton)",
    )
    c.add_argument(
        "--gauge-x",
        dest="gauge_x",
        type=float,
        nargs="+",
        action="append",
        required=True,
        help="gauge position (m from the piston), one per trace",
    )
    c.add_argument(
        "--noise",
        type=float,
        nargs="+",
        action="append",
        metavar="M",
        help="each trace's noise level (m) for the weights of several gauges (default: estimated)",
    )
    c.add_argument("--window", type=float, nargs=2, metavar=("T0", "T1"), help="time window of the fit (s)")
    c.add_argument(
        "--init",
        metavar="a=...,h=...",
        help="starting values (default: sech² fit of the trace; a recorded paddle: gain 1, the scene's h, stroke_t0)",
    )
    c.add_argument(
        "--fit",
        help="parameters to fit, of a, h, t0, offset; a recorded paddle: of gain, h, t0, offset; and alpha with "
        "--set viscosity=true (default: the scene's [calibrate] fit, else a,h or gain,h)",
    )
    c.add_argument(
        "--bounds",
        action="append",
        metavar="NAME=LO:HI",
        help="keep a fitted parameter in [LO, HI] (repeat for several; over the scene's [calibrate] bounds)",
    )
    c.add_argument("--method", choices=("gauss-newton", "adam", "lbfgs"), default="gauss-newton")
    c.add_argument("--mode", choices=("forward", "reverse"), default="forward", help="derivatives")
    c.add_argument(
        "--line-search",
        dest="line_search",
        choices=("sequential", "batch"),
        default="sequential",
        help="after a rejected Gauss-Newton step: its stronger dampings one after the other with their "
        "tangents (default), or as one batch without them, then the best with them",
    )
    c.add_argument("--max-iterations", dest="max_iterations", type=int, default=15)
    c.add_argument(
        "--rebuilds", type=int, default=0, help="build the flume again at the fitted values and fit on, N times"
    )
    c.add_argument("--dx", type=float, help="particle spacing (m)")
    c.add_argument("--dtype", choices=("float32", "float64"))
    c.add_argument("--set", action="append", metavar="KEY=VALUE", help="any scene or numerics key")
    c.add_argument("--out", metavar="FILE.h5", help="measured and fitted traces, loss history")
    c.add_argument(
        "--json",
        metavar="FILE",
        help="params, stderr, stderr_correlated, effective_samples, rms_residual, iterations, wall_time_s",
    )
    c.set_defaults(func=cmd_calibrate)

    v = sub.add_parser("validate", help="run the validation catalogue and write a report of error against run time")
    v.add_argument("cases", nargs="*", metavar="CASE", help="cases (default: all of the tier's)")
    v.add_argument("--tier", choices=("quick", "standard", "paper"), default="quick")
    v.add_argument("--out", default="validation", metavar="DIR", help="report.md, results.json, PNGs")
    v.add_argument(
        "--runs",
        metavar="DIR",
        help="keep the impact case's run files here, and read a completed one of the same configuration "
        "instead of running it again",
    )
    v.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="a numerics key laid over every case's runs (e.g. kernel=wendland); the report records it",
    )
    v.add_argument(
        "--summary",
        nargs="+",
        metavar="DIR",
        help="run nothing: write the summary of these tiers' results.json to --summary-to",
    )
    v.add_argument("--summary-to", dest="summary_to", default="docs/validation.md", metavar="FILE")
    v.set_defaults(func=cmd_validate)
    return ap


def main(argv=None) -> int:
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as e:
        print(f"jsph: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
