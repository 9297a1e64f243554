"""The recorded paddle's wave in the Serre–Green–Naghdi equations, at the composite beach's
flat-bed gauges: a reference for the whole flume's G4 and G5, independent of SPH.

For each case, the SGN equations (``jsph.sgn.paddle``: fully nonlinear, weakly dispersive,
float64) in a flat flume of the stated depth 0.218 m, driven by the case's recorded paddle
motion as the ``composite-beach`` scene's SPH paddle is (``paddle_stroke.csv`` from the
laboratory's t = 258 s), gauged at G4 and at G5 (15.04 m, where the flat bed ends; the slopes
beyond are not in this model, and what they reflect reaches G4 after its crest window).
Against the laboratory's records over each gauge's crest window: the crest and its time, the
RMS difference, the shape error (the RMS left after the best time shift and amplitude factor,
``jsph.analysis.shape_error``) and the sech² time scale. Then fitted to the laboratory by
Levenberg–Marquardt (``jsph.calibrate.damped_step``, forward differences at 10⁻⁴: SGN is
smooth in its parameters), standard errors from the residuals' effective sample size
(``jsph.calibrate.effective_samples``): the paddle's gain and h on the paddle's clock, and
with the gauges' clock offset t0 free, on G4 and on G4 and G5 together (one clock). Beside
them, where committed, the SPH whole flume's zero-parameter prediction at G4 and G5
(``prediction_case_X_paddle_0.0218_diffusion-delta-sph.json``) read the same way.

Run from the repository root:
    python calibration/composite_beach/sgn_reference.py [case=a|b|c ...]
(default all three). Writes ``calibration/composite_beach/sgn_reference.json`` (the cases
run, merged into the file's other cases, each with its own provenance) and
``docs/figures/sgn_reference_case-X.png``.
"""

import functools
import json
import sys
import time
from pathlib import Path

import jax.numpy as jnp
import numpy as np
from lab import CASES, STATED_D

from jsph import analysis, provenance, scenes, sgn
from jsph import calibrate as cal
from jsph.data import path as data_path

HERE = Path(__file__).parent
ROOT = HERE.parent.parent
OUT = HERE / "sgn_reference.json"
G5 = 15.04  # m: the laboratory's G5, the toe of the 1:53 slope
STROKE_T0 = 258.0  # s: the laboratory's time of the paddle record's first sample used
LENGTH = 20.0  # m: the SGN flume, flat to a wall beyond G5 (its reflection is back at G5 after the windows)
SPACING = STATED_D / 20.0  # m
CFL = 0.5  # of √(2 g h); the crest at G4 moves by 0.01 mm at 0.25, by 0.04 mm at h/40
STEP = 1e-4  # forward differences' relative step in the gain and h
SPH = "prediction_case_{case}_paddle_0.0218_diffusion-delta-sph.json"
FITS = {  # name: (free parameters, gauges)
    "gain,h on the paddle's clock, G4": (("gain", "h"), ("G4",)),
    "gain,h,t0, G4": (("gain", "h", "t0"), ("G4",)),
    "gain,h on the paddle's clock, G4 and G5": (("gain", "h"), ("G4", "G5")),
    "gain,h,t0, G4 and G5": (("gain", "h", "t0"), ("G4", "G5")),
}


def main() -> int:
    cases = [a.split("=", 1)[1] for a in sys.argv[1:] if a.startswith("case=")] or list(CASES)
    for case in cases:
        if case not in CASES:
            raise SystemExit(f"case={case}: allowed a, b, c")
    record = json.loads(OUT.read_text()) if OUT.exists() else {"cases": {}}
    for case in cases:
        started = time.time()
        record["cases"][case] = reference(case)
        record["cases"][case]["wall_time_s"] = round(time.time() - started, 1)
        record["cases"][case]["provenance"] = provenance.record()
        figure(case, record["cases"][case])
    record.update(
        {
            "model": "jsph.sgn.paddle: the Serre-Green-Naghdi equations, flat bed, float64",
            "flume": {"length_m": LENGTH, "spacing_m": SPACING, "cfl": CFL, "stroke_t0_s": STROKE_T0},
            "command": "python calibration/composite_beach/sgn_reference.py " + " ".join(sys.argv[1:]),
            "provenance": provenance.record(),
        }
    )
    OUT.write_text(json.dumps(record, indent=1) + "\n")
    print(f"wrote {OUT}")
    return 0


@functools.cache
def laboratory(case: str) -> dict:
    """{gauge: (t (s, laboratory clock), eta (m), window (s, s), x (m))} of G4 and G5."""
    lab = np.genfromtxt(data_path(f"composite_beach_incident/case_{case}_gauges4-10.csv"), delimiter=",", names=True)
    x4, w4 = CASES[case]
    t = lab["t"]
    # G5's crest window: the same rule as G4's (above 5 % of its crest, widened by 0.8 s),
    # its crest the highest value within 1.5 s after G4's
    i4 = int(np.argmax(np.where((t > w4[0]) & (t < w4[1]), lab["G4"], -np.inf)))
    near = (t > t[i4]) & (t < t[i4] + 1.5)
    i5 = int(np.flatnonzero(near)[np.argmax(lab["G5"][near])])
    crest5 = lab["G5"][i5]
    low = np.flatnonzero(lab["G5"][:i5] < 0.05 * crest5)
    high = np.flatnonzero(lab["G5"][i5:] < 0.05 * crest5)
    w5 = (float(t[low[-1]]) - 0.8, float(t[i5 + high[0]]) + 0.8)
    return {"G4": (t, lab["G4"], w4, x4), "G5": (t, lab["G5"], w5, G5)}


@functools.cache
def run(case: str, gain: float, h: float, positions: tuple, duration: float):
    """The SGN flume's (t on the laboratory's clock (s), eta [t, gauge] (m), volume error);
    kept, so that the figure reads the runs the record was made of."""
    t_s, x_s = scenes.read_stroke_file("data:composite_beach_incident/paddle_stroke.csv", f"case_{case}")
    r = sgn.paddle(
        t_s - STROKE_T0,
        gain * x_s,
        h,
        positions,
        length=LENGTH,
        duration=duration,
        spacing=SPACING,
        cfl=CFL,
    )
    return r.t + STROKE_T0, r.eta, float(np.max(np.abs(r.volume_error)))


def read(t_model, eta_model, t, eta, window, h, shift=0.0) -> dict:
    """A model's record at a gauge against the laboratory's over ``window``."""
    inside = (t >= window[0]) & (t <= window[1])
    ts, measured = t[inside], eta[inside]
    model = np.interp(ts - shift, t_model, eta_model)
    i_lab, i_mod = int(np.argmax(measured)), int(np.argmax(model))
    fit_m = analysis.sech2_fit(t_model, eta_model, h, after=window[0] - shift, before=window[1] - shift)
    return {
        "crest_m": float(model[i_mod]),
        "crest_measured_m": float(measured[i_lab]),
        "crest_time_s": float(ts[i_mod]),
        "crest_time_measured_s": float(ts[i_lab]),
        "rms_m": float(np.sqrt(np.mean((model - measured) ** 2))),
        **analysis.shape_error(ts, measured, t_model + shift, eta_model),
        "sech2_time_scale_s": float(fit_m[2]),
        "sech2_time_scale_measured_s": float(analysis.sech2_fit(ts, measured, h)[2]),
        "window_s": list(window),
    }


def reference(case: str) -> dict:
    lab = laboratory(case)
    duration = max(w[1] for _, _, w, _ in lab.values()) - STROKE_T0 + 0.5
    positions = tuple(lab[g][3] for g in ("G4", "G5"))
    t_m, eta_m, vol = run(case, 1.0, STATED_D, positions, duration)
    out = {
        "gauges_m": dict(zip(("G4", "G5"), positions)),
        "stated": {
            "gain": 1.0,
            "h_m": STATED_D,
            "volume_error": vol,
            **{g: read(t_m, eta_m[:, j], *lab[g][:3], STATED_D) for j, g in enumerate(("G4", "G5"))},
        },
        "fits": {},
    }
    _say(case, "SGN, recorded paddle, stated depth", out["stated"])
    sph = HERE / SPH.format(case=case)
    if sph.exists():
        pred = json.loads(sph.read_text())
        out["sph_paddle"] = {"file": sph.name, "dx_m": pred["config"]["dx"]}
        for g, x in zip(("G4", "G5"), positions):
            series = pred["gauges"][f"{x:.2f}"]
            out["sph_paddle"][g] = read(np.asarray(series["t"]), np.asarray(series["eta"]), *lab[g][:3], STATED_D)
        _say(case, f"SPH whole flume, recorded paddle, dx {pred['config']['dx']:g} m", out["sph_paddle"])
    for name, (free, gauges) in FITS.items():
        out["fits"][name] = fit(case, lab, free, gauges, duration)
        _say(case, f"SGN fitted: {name}", out["fits"][name])
    return out


def fit(case, lab, free, gauges, duration) -> dict:
    """Levenberg–Marquardt over z = (log gain, log h[, t0 - 258 s]) on ``gauges``' windows."""
    positions = tuple(lab[g][3] for g in gauges)
    has_t0 = "t0" in free

    def residuals(z):
        gain, h = float(np.exp(z[0])), float(np.exp(z[1]))
        shift = float(z[2]) if has_t0 else 0.0
        t_m, eta_m, _ = run(case, gain, h, positions, duration)
        r, slope = [], []
        for j, g in enumerate(gauges):
            t, eta, window, _ = lab[g]
            inside = (t >= window[0]) & (t <= window[1])
            r.append(np.interp(t[inside] - shift, t_m, eta_m[:, j]) - eta[inside])
            slope.append(-np.interp(t[inside] - shift, t_m, np.gradient(eta_m[:, j], t_m)))
        return np.concatenate(r), np.concatenate(slope)

    def step_fn(z):
        z = np.asarray(z, float)
        r, slope = residuals(z)
        cols = []
        for k in (0, 1):
            dz = np.zeros_like(z)
            dz[k] = STEP
            cols.append((residuals(z + dz)[0] - r) / STEP)
        if has_t0:
            cols.append(slope)
        return jnp.asarray(r), jnp.asarray(np.stack(cols, axis=1)), False

    z = np.array([0.0, np.log(STATED_D)] + ([0.0] if has_t0 else []))
    r, J, _ = step_fn(z)
    loss, lam, history = 0.5 * float(jnp.sum(r**2)), 1e-3, []
    for _ in range(12):
        accepted, z_new, r, J, lam, _ = cal.damped_step(step_fn, None, jnp.asarray(z), r, J, lam, loss)
        if not accepted:
            break
        new_loss = 0.5 * float(jnp.sum(r**2))
        z = np.asarray(z_new, float)
        history.append({"gain": float(np.exp(z[0])), "h_m": float(np.exp(z[1])), "loss_m2": new_loss})
        done = loss - new_loss < 1e-4 * loss
        loss = new_loss
        if done:
            break
    r = np.asarray(r)
    theta = np.array([np.exp(z[0]), np.exp(z[1])] + ([z[2]] if has_t0 else []))
    J_theta = np.asarray(J) / np.array([theta[0], theta[1]] + ([1.0] if has_t0 else []))
    n_eff = cal.effective_samples(r)
    cov = np.asarray(cal._covariance(J_theta, r)) * len(r) / n_eff
    names = ["gain", "h_m"] + (["t0_minus_258_s"] if has_t0 else [])
    gain, h = float(theta[0]), float(theta[1])
    shift = float(z[2]) if has_t0 else 0.0
    t_m, eta_m, vol = run(case, gain, h, tuple(lab[g][3] for g in ("G4", "G5")), duration)
    return {
        "free": list(free),
        "gauges": list(gauges),
        "params": dict(zip(names, theta.tolist())),
        "stderr": {k: float(np.sqrt(max(cov[i, i], 0.0))) for i, k in enumerate(names)},
        "h_vs_stated": h / STATED_D - 1.0,
        "rms_m": float(np.sqrt(np.mean(r**2))),
        "effective_samples": n_eff,
        "samples": len(r),
        "iterations": history,
        "volume_error": vol,
        **{g: read(t_m, eta_m[:, j], *lab[g][:3], h, shift) for j, g in enumerate(("G4", "G5"))},
    }


def _say(case, label, d) -> None:
    params = d.get("params")
    head = f"case {case}, {label}:"
    if params:
        head += " " + ", ".join(f"{k} {v:.5g}" for k, v in params.items()) + f"; RMS {d['rms_m'] * 1e3:.2f} mm"
    print(head)
    for g in ("G4", "G5"):
        x = d[g]
        print(
            f"  {g}: crest {x['crest_m'] * 1e3:.1f} mm ({x['crest_m'] / x['crest_measured_m'] - 1:+.1%}) "
            f"at {x['crest_time_s']:.2f} s ({x['crest_time_s'] - x['crest_time_measured_s']:+.2f} s); "
            f"RMS {x['rms_m'] * 1e3:.2f} mm; shape {x['rms_incident_best_m'] * 1e3:.2f} mm "
            f"({x['best_shift_s']:+.3f} s, x {x['best_scale']:.3f}); sech² T {x['sech2_time_scale_s']:.3f} s "
            f"(measured {x['sech2_time_scale_measured_s']:.3f})"
        )


def figure(case: str, d: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lab = laboratory(case)
    duration = max(w[1] for _, _, w, _ in lab.values()) - STROKE_T0 + 0.5
    positions = tuple(lab[g][3] for g in ("G4", "G5"))
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    stated = run(case, 1.0, STATED_D, positions, duration)
    best = d["fits"]["gain,h on the paddle's clock, G4 and G5"]
    fitted = run(case, best["params"]["gain"], best["params"]["h_m"], positions, duration)
    sph = HERE / SPH.format(case=case)
    pred = json.loads(sph.read_text()) if sph.exists() else None
    for j, (ax, g) in enumerate(zip(axes, ("G4", "G5"))):
        t, eta, window, x = lab[g]
        inside = (t >= window[0] - 1.0) & (t <= window[1] + 1.0)
        ax.plot(t[inside], 1e3 * eta[inside], "k.", ms=3, label="laboratory")
        for (t_m, e_m, _), style, label in (
            (stated, "C0-", f"SGN, h = {STATED_D} m (stated), gain 1"),
            (fitted, "C3--", f"SGN fitted, h = {best['params']['h_m']:.4f} m, gain {best['params']['gain']:.3f}"),
        ):
            keep = (t_m >= window[0] - 1.0) & (t_m <= window[1] + 1.0)
            ax.plot(t_m[keep], 1e3 * e_m[keep, j], style, lw=1.2, label=label)
        if pred is not None:
            s = pred["gauges"][f"{x:.2f}"]
            ts, es = np.asarray(s["t"]), np.asarray(s["eta"])
            keep = (ts >= window[0] - 1.0) & (ts <= window[1] + 1.0)
            ax.plot(ts[keep], 1e3 * es[keep], "C2-", lw=1.0, label=f"SPH whole flume, dx {pred['config']['dx']:g} m")
        ax.axvspan(*window, color="0.9", zorder=0)
        ax.set_title(f"case {case}, {g} (x = {x:g} m)")
        ax.set_xlabel("laboratory time (s)")
    axes[0].set_ylabel("elevation (mm)")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    out = ROOT / "docs" / "figures" / f"sgn_reference_case-{case}.png"
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(f"wrote {out}")


if __name__ == "__main__":
    sys.exit(main())
