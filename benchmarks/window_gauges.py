"""A nested window's gauges beside the whole flume's at the same places: where the two part.

    sh benchmarks/window_ensemble.sh DIR 0.04 0.04 4 8.0
    jsph run impact --dx 0.04 --t-end 9.5 --snapshot-every 9.5 --set cfl=1.0 \\
        --set "gauges=[8.24,8.48,8.72,8.96,9.2,13.5]" --set window_start=8.0 --set window_t0=0 \\
        --set window_stroke=DIR/window_0.04_from_0.04_at_8.0.stroke.csv --out DIR/window_gauges.h5
    python benchmarks/window_gauges.py DIR/full_0.04_row_8.0.h5 DIR/window_gauges.h5 [--at 1 4 6]

For every gauge x the two run files share, on the whole flume's clock (the window's times
shifted by its ``window_t0``: the composite beach's window of ``calibration/composite_beach/
predict.py window`` starts when the wave nears x_c), prints the crest (``jsph.analysis.crest``)
of each and the window's against the whole flume's, the difference of the crest's time and of
the time the elevation first passes half the crest, the volume through the gauge ∫ q dt over
``--volume-from``–``--volume-to``, and the elevation at the times ``--at`` (the still water
before the wave). A gauge the window's piston passes (within its stroke) reads the piston,
not the wave.
"""

import argparse

import numpy as np


def gauges_by_x(path: str) -> dict:
    """The run file's gauges by their x (m, rounded to a mm), their times on the clock of the
    run it is a window of (shifted by its ``window_t0``, s)."""
    from jsph.io import read_attrs, read_series

    shift = float(read_attrs(path)["config"].get("window_t0") or 0.0)
    gauges = read_series(path, "gauges").values()
    return {round(float(g["attrs"]["x"]), 3): {**g, "t": g["t"] + shift} for g in gauges}


def compare(full: dict, window: dict, volume: tuple, at: list) -> dict:
    """One gauge of each run: crests (m), the window's crest over the whole flume's - 1, the
    differences (window - whole, s) of the crest's time and of the half-crest passage, the
    volume through it (m²) of each, and the elevation (m) of each at the times ``at`` (s)."""
    from jsph.analysis import crest

    out = {}
    for name, g in (("full", full), ("window", window)):
        t, eta, q = g["t"], g["eta"], g["q"]
        t_crest, top = crest(t, eta)
        span = (t >= volume[0]) & (t <= volume[1])
        out[name] = {
            "crest": float(top),
            "t_crest": float(t_crest),
            "t_half": float(t[np.argmax(eta > 0.5 * top)]),
            "volume": float(np.trapezoid(q[span], t[span])),
            "eta_at": [float(np.interp(s, t, eta)) for s in at],
        }
    f, w = out["full"], out["window"]
    out["crest_ratio"] = w["crest"] / f["crest"] - 1.0
    out["dt_crest"] = w["t_crest"] - f["t_crest"]
    out["dt_half"] = w["t_half"] - f["t_half"]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("full", help="the whole flume's run file")
    ap.add_argument("window", help="the window's run file")
    ap.add_argument("--at", type=float, nargs="*", default=[1.0, 4.0, 6.0], help="times of the still water (s)")
    ap.add_argument("--volume-from", type=float, default=4.0, help="start of the volume's integral (s)")
    ap.add_argument("--volume-to", type=float, default=8.3, help="end of the volume's integral (s)")
    args = ap.parse_args(argv)
    full, window = gauges_by_x(args.full), gauges_by_x(args.window)
    shared = sorted(set(full) & set(window))
    if not shared:
        raise SystemExit(f"{args.full} and {args.window} have no gauge at the same x")
    at = " | ".join(f"η at {s:g} s (mm)" for s in args.at)
    print(f"| x (m) | crest (mm) | window / whole - 1 | crest time | half-crest time | volume (m²) | {at} |")
    print("|---|---|---|---|---|---|" + "---|" * len(args.at))
    for x in shared:
        c = compare(full[x], window[x], (args.volume_from, args.volume_to), args.at)
        f, w = c["full"], c["window"]
        levels = " | ".join(f"{1000 * a:.2f} / {1000 * b:.2f}" for a, b in zip(f["eta_at"], w["eta_at"]))
        print(
            f"| {x:g} | {1000 * f['crest']:.1f} / {1000 * w['crest']:.1f} | {100 * c['crest_ratio']:+.1f} % | "
            f"{1000 * c['dt_crest']:+.0f} ms | {1000 * c['dt_half']:+.0f} ms | {f['volume']:.4f} / {w['volume']:.4f} | "
            f"{levels} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
