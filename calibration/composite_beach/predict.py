"""A prediction from a fit: the composite beach downstream of G4, with the fitted wave and no
further tuning.

Reads a fit of ``full_flume.py`` (its ``params``: the paddle's gain and h — of a fit stopped
early, its last iteration's, the output says which —; its ``config``: δx),
runs the shipped ``composite-beach`` scene with them and the fit's scene keys (the
laboratory's whole flume, the case's recorded paddle times the gain) to t_end, and writes
``calibration/composite_beach/prediction_case_X_FIT.json`` (X the fit's case, a, b or c; FIT
the fit file's name, e.g. ``prediction_case_b_full_flume_0.02725.json``): per
laboratory gauge position (15.04, 17.22, 19.40, 20.86, 22.33, 22.80 m, and the case's G4)
the series ``t`` (s, the
laboratory's clock: the run's t + the fit's t0, else stroke_t0) and ``eta`` (m), its largest value and when,
and the largest run-up on the wall (m above the still water), with the fit it came from and
the run's provenance. The run file goes beside it (``.h5``, not committed). Its default
t_end is the model flume's (below), on the paddle's clock.

Or reads a fit of ``run.py`` (the model flume: a Goring piston 4 m before its gauge; its
``params`` a, h and t0) and runs ``prediction_flume.toml``: the same piston, at the
laboratory's x = G4 - 4 m, with the fit's (a, h) and δx, and the laboratory's flume
downstream of there (the composite beach, the wall); its clock is the fit's t0, and it runs
until a wave at c = √(g (h + H)) from the measured crest H at G4 would have gone to the wall
and back to G4 (on the laboratory's clock: case a 285.7 s, b 281.0 s, c 277.9 s at the fitted
h), written as ``prediction_case_X.json``.

Or, with ``paddle`` in place of a fit, the laboratory's own paddle and nothing fitted: the
``composite-beach`` scene with the case's recorded stroke as it is (gain 1), the stated depth
0.218 m, its gauges on the paddle's clock, at ``dx=DX`` (default d/8) and any further scene
keys (``KEY=VALUE`` as ``--set`` takes them, e.g. ``diffusion=delta-sph``), to the same
t_end; written as ``prediction_case_X_paddle_DX[_KEY-VALUE...].json``. The zero-parameter
prediction: what the whole flume makes of the measured paddle motion alone.

Run from the repository root:
    python calibration/composite_beach/predict.py paddle case=a|b|c [dx=DX] [KEY=VALUE ...] [T_END]
    python calibration/composite_beach/predict.py calibration/composite_beach/full_flume_0.02725.json [T_END]
    (T_END in s of the run, its t = 0 the paddle's stroke_t0)
    python calibration/composite_beach/predict.py calibration/composite_beach/result_0.0218.json [T_END] [dx=DX]

``dx=DX`` runs a model-flume fit's wave at another δx (``prediction_case_X_dx-DX.json``): the
same fitted (a, h, t0), resolved otherwise over the beach.

Or, with ``window`` and a whole-flume prediction's run file (``.h5``), a nested window
(:mod:`jsph.window`) from the coarse run's gauge nearest ``x_c=X`` (m, default G5 at the
slope's toe, 15.04 m) to the wall at ``dx=DX``: the same scene keys as the coarse run (its
depth, gain, diffusion, ...), the piston at the line of the window's lattice nearest X replaying
the coarse run's flux there, the laboratory's gauges past it, to the coarse run's end; written
as ``prediction_case_X_window_X_DX_from_COARSE.json`` on the laboratory's clock (the coarse
run's t + its stroke_t0). What the beach makes of the same incident wave at a finer δx. The
window starts with the flume (``window_t0=0``, the default: its still water settles over the
beach as the whole flume's does), or at ``window_t0=T`` (s of the coarse run); ``_t0-T`` ends
the name. ``window_t0=auto`` starts it from rest shortly before the wave reaches x_c
(:func:`jsph.window.piston_stroke`; no suffix) for half the steps, over water that has not
settled: in case b at d/10 its crests come 2–8 % and its run-up 35 % above the whole flume's.

    python calibration/composite_beach/predict.py window COARSE.h5 dx=DX [x_c=X] [window_t0=T|auto]
"""

import json
import math
import sys
from pathlib import Path

import numpy as np
from lab import CASES, STATED_D

from jsph import calibrate as cal
from jsph import data, provenance, runner, scenes
from jsph import wavemaker as wm
from jsph.config import parse_assignment

HERE = Path(__file__).parent
DOWNSTREAM = (15.04, 17.22, 19.40, 20.86, 22.33, 22.80)  # m from the paddle at rest
G4 = {case: x for case, (x, _) in CASES.items()}  # m: the incident gauge of each case
SERIES_DT = 0.01  # s: about the spacing of the written series
WALL_X = 23.23  # m: the laboratory's vertical wall


def main():
    args = [a for a in sys.argv[1:] if "=" not in a]
    dx = next((float(a[3:]) for a in sys.argv[1:] if a.startswith("dx=")), None)
    if not args:
        raise SystemExit(
            "usage: python calibration/composite_beach/predict.py FIT.json [T_END] [dx=DX]"
            " | paddle case=a|b|c [dx=DX] [KEY=VALUE ...] [T_END]"
        )
    if args[0] == "window":
        sets = dict(parse_assignment(a) for a in sys.argv[1:] if "=" in a and not a.startswith("dx="))
        if dx is None or len(args) != 2 or set(sets) - {"x_c", "window_t0"}:
            raise SystemExit(
                "usage: python calibration/composite_beach/predict.py window COARSE.h5 dx=DX [x_c=X] [window_t0=T|auto]"
            )
        t0 = sets.get("window_t0", 0.0)  # auto: from rest just before the wave
        x_c = float(sets.get("x_c", DOWNSTREAM[0]))
        return from_window(Path(args[1]), dx, x_c, None if t0 == "auto" else float(t0))
    if args[0] == "paddle":
        sets = dict(parse_assignment(a) for a in sys.argv[1:] if "=" in a and not a.startswith("dx="))
        return from_paddle(str(sets.pop("case", "b")), dx, sets, float(args[1]) if len(args) > 1 else None)
    if any("=" in a and not a.startswith("dx=") for a in sys.argv[1:]):
        raise SystemExit("KEY=VALUE: only a prediction from the paddle (predict.py paddle ...) takes scene keys")
    fit_path = Path(args[0])
    given = float(args[1]) if len(args) > 1 else None  # T_END
    fit = json.loads(fit_path.read_text())
    if "a" in fit.get("params", {}):  # run.py's: the model flume's Goring wave
        return from_model_flume(fit, fit_path, given, dx)
    if dx is not None:
        raise SystemExit("dx=: only a model-flume fit's prediction runs at another δx")
    if fit.get("status") == "done":
        params = fit["params"]
    elif fit.get("iterations_so_far"):  # a fit stopped early: its last iteration, said so in the output
        last = fit["iterations_so_far"][-1]
        params = {k: last[k] for k in fit.get("fit", ("gain", "h"))}
    else:
        raise SystemExit(f"{fit_path}: holds no fitted values yet (status {fit.get('status')!r})")
    case = fit.get("case", "b")
    # its δx and whatever scene keys it ran with (viscosity, ...)
    keys = {**fit["config"], "stroke_gain": params["gain"], "h": params["h"]}
    fitted = {
        "file": str(fit_path),
        "status": fit.get("status"),
        "iterations": len(fit.get("iterations_so_far", [])),
        "params": params,
        "stderr": fit.get("stderr"),
        "rms_residual": fit.get("rms_residual"),
    }
    flume = "composite-beach: the laboratory's whole flume, its recorded paddle times the fitted gain"
    # the gauges' clock: the paddle's (stroke_t0) unless the fit found the gauge's own (t0)
    return whole_flume(case, keys, given, f"prediction_case_{case}_{fit_path.stem}", fitted, flume, params.get("t0"))


def from_paddle(case: str, dx: float | None, sets: dict, t_end: float | None) -> int:
    """The zero-parameter prediction of ``case``: the laboratory's whole flume driven by its
    recorded paddle (gain 1) over the stated depth, at ``dx`` (m, default d/8) with the scene
    keys ``sets`` (``h`` and ``stroke_gain`` among them: a depth and gain found elsewhere, e.g.
    by ``sgn_reference.py``), written as ``prediction_case_X_paddle_DX[_KEY-VALUE...].json``."""
    if case not in CASES:
        raise SystemExit(f"case={case}: allowed a, b, c")
    dx = STATED_D / 8 if dx is None else dx
    keys = {"dx": dx, "stroke_column": f"case_{case}", "stroke_gain": 1.0, "h": STATED_D, **sets}
    name = f"prediction_case_{case}_paddle_{dx:g}" + "".join(f"_{k}-{v}" for k, v in sets.items())
    gain, h = float(keys["stroke_gain"]), float(keys["h"])
    given = (gain, h) != (1.0, STATED_D)
    note = "nothing fitted: the recorded paddle" + (", its gain and the depth as given" if given else "")
    fitted = {"file": None, "params": {"gain": gain, "h": h}, "note": note}
    depth = f"h = {h:g} m, the stroke times {gain:g}" if given else "the stated depth"
    flume = f"composite-beach: the laboratory's whole flume, its recorded paddle as it is, {depth}"
    return whole_flume(case, keys, t_end, name, fitted, flume)


def whole_flume(case, keys, t_end, name, fitted, flume, t0=None) -> int:
    """Runs the shipped ``composite-beach`` scene with ``keys`` (δx, paddle, h, ...) and the
    gauges at G4 and downstream to ``t_end`` (s of the run; default until the crest would be
    back at G4, :func:`back_at_g4`) and writes ``NAME.json``, on the clock t + ``t0`` (s,
    default the paddle's stroke_t0)."""
    positions = (G4[case],) + DOWNSTREAM
    stroke_t0 = float(keys.get("stroke_t0", scenes.load("composite-beach").schema()["stroke_t0"].default))
    t_end = back_at_g4(case, float(keys["h"])) - stroke_t0 if t_end is None else t_end
    cfg = {**keys, "gauges": list(positions), "t_end": t_end, "snapshot_every": t_end}
    setup = scenes.build("composite-beach", cfg)
    res = runner.run(setup, out=str(HERE / f"{name}.h5"))
    t0 = float(setup.config.stroke_t0 if t0 is None else t0)
    return write(case, "composite-beach", cfg, flume, fitted, positions, res, setup.dt, t0, 0.0, name)


# the coarse run's keys a window does not take over: its resolution, outputs and window
NOT_CARRIED = ("dx", "t_end", "snapshot_every", "snapshot_start", "checkpoint_every", "gauges")


def from_window(coarse: Path, dx: float, x_c: float, t0: float | None = None) -> int:
    """A nested window of the whole-flume run file ``coarse`` from its gauge nearest ``x_c``
    (m) at ``dx`` (m), with the coarse run's scene keys, started at ``t0`` (s of the coarse
    run; default shortly before the wave), written as
    ``prediction_case_X_window_XC_DX_from_COARSE[_t0-T].json``."""
    from jsph import window as win
    from jsph.io import check_run_file, read_attrs

    check_run_file(str(coarse), "window")
    attrs = read_attrs(str(coarse))
    if attrs["scene"] != "composite-beach":
        raise SystemExit(f"window {coarse}: scene {attrs['scene']!r}; allowed a composite-beach run")
    keys = {k: v for k, v in attrs["config"].items() if k not in NOT_CARRIED and not k.startswith("window_")}
    case = str(keys["stroke_column"]).removeprefix("case_")
    spacing = WALL_X / round(WALL_X / dx)  # the whole flume's lattice from the paddle at rest (x = 0)
    start = round(x_c / spacing) * spacing
    name = f"prediction_case_{case}_window_{x_c:g}_{dx:g}_from_{coarse.stem.removeprefix(f'prediction_case_{case}_')}"
    name += "" if t0 is None else f"_t0-{t0:g}"
    info = win.coupling(str(coarse), start, str(HERE / f"{name}.stroke.csv"), t0)
    positions = tuple(x for x in DOWNSTREAM if x > start + dx)
    cfg = {
        **keys,
        "dx": dx,
        "window_start": start,
        "window_stroke": info["window_stroke"],
        "window_t0": info["window_t0"],
        "gauges": list(positions),
        "t_end": info["t_end"],
        "snapshot_every": info["t_end"],
    }
    setup = scenes.build("composite-beach", cfg)
    print(win.describe(setup, info), file=sys.stderr)
    if t0 is None:
        print(
            "window: started from rest just before the wave, over still water that has not settled as the "
            "whole flume's has (case b at d/10: crests 2-8 %, run-up 35 % high); window_t0=0 (the default) "
            "starts it with the flume",
            file=sys.stderr,
        )
    out = str(HERE / f"{name}.h5")
    res = runner.run(setup, out=out)
    win.mark(out, str(coarse), setup, info)
    fitted = {"file": str(coarse), "params": {"gain": keys.get("stroke_gain"), "h": keys.get("h")}}
    fitted["note"] = f"a window of {coarse.name} (δx {float(attrs['dx']):g} m) from x = {start:.6g} m: nothing fitted"
    flume = f"composite-beach from x = {start:.6g} m, its piston replaying the coarse run's flux there"
    t0 = float(keys["stroke_t0"]) + float(info["window_t0"])
    return write(case, "composite-beach", cfg, flume, fitted, positions, res, setup.dt, t0, 0.0, name)


def back_at_g4(case: str, h: float) -> float:
    """When (s, the laboratory's clock) the measured crest H at G4 of ``case``, going on at the
    solitary wave's c = √(g (h + H)) over the depth ``h`` (m), would be back at G4 from the wall."""
    trace = cal.read_trace(str(data.path(f"composite_beach_incident/case_{case}_gauge4.csv"))).window(*CASES[case][1])
    k = int(np.argmax(trace.eta))
    c = math.sqrt(wm.G * (h + trace.eta[k]))
    return float(trace.t[k]) + 2.0 * (WALL_X - G4[case]) / c


def from_model_flume(fit: dict, fit_path: Path, t_end, dx=None) -> int:
    """The prediction of a model-flume fit (``run.py``'s a, h, t0): ``prediction_flume.toml``
    with its piston at the laboratory's x = G4 - the fit's gauge distance; at the fit's δx, or
    at ``dx`` (m) with the same fitted wave (written as ``prediction_case_X_dx-DX.json``)."""
    case = fit.get("case", "b")
    params = fit["params"]
    piston_x = G4[case] - float(fit["gauge_x"])
    positions = (G4[case],) + DOWNSTREAM
    if t_end is None:
        t_end = back_at_g4(case, params["h"]) - float(params["t0"])
    cfg = {
        **fit["config"],  # its δx
        **({"dx": dx} if dx is not None else {}),
        "a": params["a"],
        "h": params["h"],
        "piston_x": piston_x,
        "gauges": [x - piston_x for x in positions],
        "t_end": t_end,
        "snapshot_every": t_end,
    }
    scene = HERE / "prediction_flume.toml"
    setup = scenes.build(str(scene), cfg)
    name = f"prediction_case_{case}" + (f"_dx-{dx:g}" if dx is not None else "")
    res = runner.run(setup, out=str(HERE / f"{name}.h5"))
    fitted = {k: fit.get(k) for k in ("params", "stderr", "stderr_correlated", "rms_residual", "iterations")}
    flume = (
        f"prediction_flume.toml: a Goring piston at the laboratory's x = {piston_x:.2f} m (the model flume's, "
        "4 m before G4), then the laboratory's flume"
    )
    scene_name = "calibration/composite_beach/prediction_flume.toml"
    return write(
        case,
        scene_name,
        cfg,
        flume,
        {"file": str(fit_path), **fitted},
        positions,
        res,
        setup.dt,
        float(params["t0"]),
        piston_x,
        name,
    )


def write(case, scene, cfg, flume, fitted, positions, res, dt, t0, piston_x, name=None) -> int:
    """Writes ``NAME.json`` (``prediction_case_X`` by default) of a run ``res`` whose gauges
    are at ``positions`` (the laboratory's x), its clock the run's t + t0 (s)."""
    obs = res.observables
    t_lab = np.asarray(obs["t"], dtype=float) + t0
    eta = np.asarray(obs["eta"], dtype=float)
    stride = max(1, int(round(SERIES_DT / dt)))
    gauges = {}
    for k, x in enumerate(positions):
        i = int(np.argmax(eta[:, k]))
        gauges[f"{x:.2f}"] = {
            "x": x,
            "max_eta": float(eta[i, k]),
            "max_eta_t": float(t_lab[i]),
            "t": t_lab[::stride].tolist(),
            "eta": eta[::stride, k].tolist(),
        }
    runup = np.asarray(obs["runup"], dtype=float).reshape(len(t_lab), -1)[:, 0]
    j = int(np.argmax(runup))
    out = {
        "scene": scene,
        "case": case,
        "config": cfg,
        "flume": flume,
        "piston_x": piston_x,  # m: the laboratory's x of the run's x = 0
        "fit": fitted,
        "clock": f"laboratory: the run's t + {t0:.4f} s (the fit's t0, else stroke_t0); series every {stride} steps",
        "gauges": gauges,
        # at_start: the reading at rest (the highest particle's cell top by the wall stands up
        # to a third of δx off the still level on the lattice over a sloping bed)
        "max_runup": {"runup": float(runup[j]), "t": float(t_lab[j]), "at_start": float(runup[0])},
        "run": {"status": res.status, "steps": res.steps, "wall_time_s": res.wall_time_s},
        "provenance": provenance.record(),
    }
    (HERE / f"{name or f'prediction_case_{case}'}.json").write_text(json.dumps(out, indent=1))
    print(json.dumps({x: (g["max_eta"], g["max_eta_t"]) for x, g in gauges.items()}), out["max_runup"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
